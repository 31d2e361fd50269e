uint16 id
string type
float64 center_u
float64 center_v
float64 yaw_image
float64 pitch_px
DotObservation[] dots
