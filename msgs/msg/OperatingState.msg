# CRTK operating state of a device node (mirrors crtk_msgs/OperatingState).
# Published latched on <device>/operating_state.
string DISABLED=DISABLED
string ENABLED=ENABLED
string PAUSED=PAUSED
string FAULT=FAULT

std_msgs/Header header
string state        # one of the constants above
bool is_homed
bool is_busy
string reason       # why the last transition happened (empty when commanded)
