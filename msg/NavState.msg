# One environment step as the agent sees it: the state vector built from scan, odometry and goal,
# the reward of the transition that led here, and how the episode stands.
#
# terminated: the episode ended in a terminal state (goal reached or collision); the value target
#             does not bootstrap.
# truncated:  the episode was cut off by the step limit (timeout); the value target bootstraps.

string OUTCOME_RUNNING=running
string OUTCOME_GOAL=goal
string OUTCOME_COLLISION=collision
string OUTCOME_TIMEOUT=timeout

std_msgs/Header header
uint32 episode
uint32 step             # steps taken in this episode so far (0 right after a reset)
float32[24] state       # normalised state vector, layout as in drl_nav.env
float32 reward
bool terminated
bool truncated
string outcome          # one of the OUTCOME_* constants
float32 distance_to_goal  # m
