std_msgs/Header header
uint32 version
int32 reference_id
LandmarkType[] landmark_types
Landmark[] landmarks
