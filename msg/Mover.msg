# One moving obstacle of the simulator (drl_nav.sim.movers), in the frame of the MoverArray's header.

string SHAPE_DISC=disc
string SHAPE_BOX=box

uint32 id                      # stable within an episode
string shape                   # SHAPE_DISC or SHAPE_BOX (boxes stay axis-aligned)
string motion                  # bounce, patrol or random_walk
geometry_msgs/Pose2D pose      # centre, m; theta = direction of motion, rad
geometry_msgs/Vector3 velocity # m/s in the map frame (z = 0)
float64 size_x                 # m: a box's side along x, a disc's diameter
float64 size_y                 # m: a box's side along y, a disc's diameter
