std_msgs/Header header
string map_id
uint32 version
bool replace
int32 reference_id
LandmarkType[] landmark_types
Landmark[] landmarks
