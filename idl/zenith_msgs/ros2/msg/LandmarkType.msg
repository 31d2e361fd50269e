string name
float64 pitch_m
float64 dot_diameter_m
bool mirrored
