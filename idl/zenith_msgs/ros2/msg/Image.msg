std_msgs/Header header
uint64 sequence_number
int64 device_time_ns
uint32 width
uint32 height
uint8 bits_per_pixel
uint8[] data
