# One decision of the adaptation manager to adapt, on `adaptations`. stamp: simulation time of
# the decision; observed_at: simulation time of the observation that triggered it.
std_msgs/Header header
builtin_interfaces/Time observed_at
# component_offline | localization_lost | dark_ahead | obstacle | low_battery |
# instruction_failed | deadline_miss | executor_restarted | initial
string trigger
string detail
# none | arch-only | coadapt
string mode
string old_configuration
string new_configuration
string[] old_path
string[] new_path
# The planner's status: ok | no_solution | error.
string plan_status
string plan_id
# Wall-clock seconds the planner call took.
float64 planning_time_s
