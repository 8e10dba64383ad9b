# What became of one perturbation: applied or rejected, and why. Published on
# `perturbation_events` by whoever handled it (the simulator for the world, the runner for
# `node_kill`). stamp: simulation time it was applied (or rejected).
std_msgs/Header header
Perturbation perturbation
bool accepted
string message
# "robot_sim" or "runner".
string handled_by
