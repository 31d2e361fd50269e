std_msgs/Header header
string component
string state
uint64 request_id
string result
string message
