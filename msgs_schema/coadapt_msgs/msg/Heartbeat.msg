# A node's sign of life, sent on `heartbeat` every 0.1 s of wall time from a steady timer
# (so a paused or slow simulation never makes a live node look dead). A liveness monitor
# declares the node gone when no beat arrived for its timeout (1 s by default).
# node: the fully qualified node name, e.g. "/amcl".
string node
# A new random id every time the process starts: a restarted node is a new instance.
string instance_id
# The lifecycle state (lifecycle_msgs/State PRIMARY_STATE_* id and label) of a lifecycle node;
# 0 and "" for a node without a lifecycle.
uint8 state_id
string state_label
# True in the last beats of a clean stop: the node is going away on purpose.
bool dying
# Wall-clock time of the beat.
builtin_interfaces/Time wall_stamp
