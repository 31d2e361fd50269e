std_msgs/Header header
uint64 frame_sequence
LandmarkObservation[] landmarks
