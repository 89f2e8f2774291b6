trainer: {progress_shaping: 10.0, progress_gamma: 1.0, running_reward_scale: 0.5}
