# The adaptation manager's view of the mission, latched on `mission/status`.
string STARTING="starting"
string EXECUTING="executing"
string ADAPTING="adapting"
string REACHED="reached"
string FAILED="failed"
std_msgs/Header header
string state
string start
string target
string configuration
string[] path
string last_waypoint
string plan_id
string message
