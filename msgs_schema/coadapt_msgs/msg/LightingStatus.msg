# The building's own light feed (what a building management system publishes): which lights
# are off, and the map edges they leave dark. Published by the simulated world, latched, on
# every change and once a second. stamp: simulation time.
std_msgs/Header header
string[] lights_off
Edge[] dark_edges
