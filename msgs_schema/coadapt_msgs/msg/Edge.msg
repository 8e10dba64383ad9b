# An edge of the building's waypoint graph, by its two waypoint names (order does not matter).
string a
string b
