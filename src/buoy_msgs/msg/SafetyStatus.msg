# State of the safety supervisor, published at a steady rate and on every change.
std_msgs/Header header
bool armed                # a mission is past its self-test: any cause latches an abort
bool latched              # an abort is latched: the supervisor commands the emergency ascent
string cause              # the latched cause (e.g. over_depth, leak, heartbeat_lost), or empty
string reason             # the latched cause with its numbers, or empty
string[] active           # every cause that holds now
