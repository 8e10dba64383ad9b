# The executor's state, latched on `execution/status` (a restarted manager reads it).
string IDLE="idle"
string RUNNING="running"
string SUCCEEDED="succeeded"
string FAILED="failed"
string PREEMPTED="preempted"
string CANCELED="canceled"
std_msgs/Header header
string plan_id
string state
# The last vertex completed of plan_id's graph (0: none yet).
uint32 last_completed_vertex
# The last waypoint a completed MoveAbsH reached ("" when none).
string last_waypoint
string message
