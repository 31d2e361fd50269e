std_msgs/Header header
uint64 request_id
string component_name
string transition
