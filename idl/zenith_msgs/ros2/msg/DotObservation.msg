uint8 cell
float64 u
float64 v
