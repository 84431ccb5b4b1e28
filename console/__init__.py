"""The surgeon's master console: two Omega.7 haptic devices (the device model, omega7), the
scripted and keyboard hands (script), the node that samples them and renders the forces
(nodes.master_console) and its topics (topics). Used by the ESD teleop and the Delta's."""
