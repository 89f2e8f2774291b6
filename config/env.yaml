# Private parameters of gazebo_env (see `drl_nav.ros.env_core.GazeboEnvConfig`).
# world, first_seed, episode_seeds, env/max_steps and log_episodes (arg verbose) come from env.launch arguments.
auto_reset: true            # call reset_world to start each episode (false on a real robot)
max_episodes: 0             # stop resetting after this many finished episodes; 0 = never
wait_for_agent: false       # hold the first reset until r1/agent_ready (test.launch, train.launch: true)
wait_for_subscribers: []    # with wait_for_agent: nodes (a recorder) to see connected first
subscriber_timeout: 15.0    # wall s to wait for them
use_contact: true           # pair the contact topic into each step (false: no contact sensor)
sync_tolerance: 0.0         # s; 0 = scan and odom stamps must be equal (the simulator)
# control_period (s of stamp time between two states, default 0.1; 0 = every scan) comes from the shared
# robot_limits parameter (launch arg control_period), as v_max and omega_max do.
control_period_slack: 0.005 # s; a scan is due from control_period minus this on
max_odom_jump: 1.0          # m between two steps; more restarts the episode; 0 = no check
reset_timeout: 5.0          # wall s to wait for a reset's first observation, then reset again (same seed)
map_frame: map
warn_period: 5.0            # wall s between repeats of one warning
viz_period: 0.2             # wall s between path / text marker updates (only while subscribed)
text_marker: true
# drl_nav.env.EnvConfig overrides go under env/, e.g.
# env: {laser_collision_range: 0.3, goal_tolerance: 0.1}
