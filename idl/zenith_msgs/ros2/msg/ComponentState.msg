std_msgs/Header header
string component_name
string state
uint64 request_id
string result
string message
