# Whether the robot body touches an obstacle, stamped so it can be paired with the scan and odometry
# of the same simulation step.

std_msgs/Header header
bool in_contact
