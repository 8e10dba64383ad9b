# One observation of the running system by a probe, on `observations`. stamp: simulation time
# of what was observed (not of when it was published).
string COMPONENT="component"        # subject: node name; state: unconfigured|inactive|active|finalized|offline
string SENSOR="sensor"              # subject: lidar|kinect|camera; state: ok|silent|error; value: rate in Hz
string BATTERY="battery"            # state: ok|low; value: charge in mWh
string LOCALIZATION="localization"  # subject: node publishing pose; state: ok|degraded|lost; value: position std (m)
string LIGHTING="lighting"          # state: changed|unchanged; items: dark edges as "a|b"
string COLLISION="collision"        # subject: what was hit; state: harmful|harmless; value: speed m/s
string PROGRESS="progress"          # subject: waypoint reached; state: reached|stalled; value: distance to it (m)
std_msgs/Header header
# The probe node that made it, e.g. "liveness_probe".
string probe
string kind
string subject
string state
float64 value
string[] items
string detail
