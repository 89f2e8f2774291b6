# Summary of one finished episode, published once when it ends.

string OUTCOME_GOAL=goal
string OUTCOME_COLLISION=collision
string OUTCOME_TIMEOUT=timeout

std_msgs/Header header
uint32 episode
string outcome            # one of the OUTCOME_* constants
uint32 steps
float32 episode_return    # undiscounted sum of rewards
float32 path_length       # m, travelled by the robot
float64 sim_duration      # s of simulated time
geometry_msgs/Pose2D start  # m, m, rad in the map frame
geometry_msgs/Point goal    # m in the map frame (z unused)
bool terminated           # goal or collision: no bootstrap
bool truncated            # timeout: bootstrap
int64 seed                # seed the episode was reset with (-1: the world's own RNG stream)
