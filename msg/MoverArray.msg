# Ground truth of every moving obstacle at one simulation tick (world_node's movers/ground_truth).

std_msgs/Header header
Mover[] movers
