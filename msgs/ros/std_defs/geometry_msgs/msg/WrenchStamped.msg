# A wrench with reference coordinate frame and timestamp

std_msgs/Header header
Wrench wrench
