# Private parameters of world_node (see `drl_nav.ros.world_node.WorldNodeConfig`).
# world, mode, real_time_factor, seed and log_episodes (arg verbose) come from launch arguments.
paused: false             # realtime: clock stopped until unpause_physics (env.launch: true with an agent)
watchdog_timeout: 0.5     # s of sim time without a command before the robot stops (realtime mode)
publish_clock: true
publish_tf: true
map_frame: map
odom_frame: odom
base_frame: base_link
laser_frame: laser
