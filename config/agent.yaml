# Private parameters of agent_node (see `drl_nav.ros.agent_node.AgentNodeConfig`).
# mode, agent, model, episodes and log_episodes (arg verbose) in test mode, or seed, epochs and out in train
# mode, come from launch arguments.
max_speed: 1.0  # m/s; safety cap on the commanded linear speed (1.0 = the env's v_max: no cap in simulation)
# drl_nav.env.EnvConfig overrides go under env/ and must equal gazebo_env's, e.g.
# env: {v_max: 0.5}
