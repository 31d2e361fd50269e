# The robot pose on the map: planar pose, tilt, covariance over (x, y, yaw).
std_msgs/Header header
string child_frame_id
float64 x
float64 y
float64 yaw
float64 roll
float64 pitch
bool tilt_estimated
float64[9] covariance
uint16[] landmarks_used
uint16[] landmarks_rejected
float64 rms_px
uint32 map_version
