# A stamped string (mirrors crtk_msgs/StringStamped); carries CRTK state commands
# ("enable", "disable", "pause", "resume") on <device>/state_command.
std_msgs/Header header
string string
