"""Hyperparameters of the agents and of the training loop, written once, with their defaults.

``AgentConfig`` is everything the learner and its replay buffer need; ``TrainerConfig`` is the schedule of a
training run (epochs, evaluation, seeds).  Both are built from YAML sections with
:func:`drl_nav.config.build_config`, which rejects unknown keys.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Optional, Sequence, Tuple

from drl_nav.config import require_ints
from drl_nav.env.shaping import TrainingReward

AGENT_NAMES: Tuple[str, ...] = ("td3", "gru_td3", "gru_attention_td3")
"""The three compared agents; they differ only in the history encoder."""


@dataclass(frozen=True)
class AgentConfig:
    """TD3 hyperparameters shared by all three agents (actions are in [-1, 1]^2 inside the agent)."""

    agent: str = "td3"
    """Which encoder to plug in: 'td3' (current state only), 'gru_td3' or 'gru_attention_td3'."""
    history_length: int = 8
    """L: number of states (the current one included) the recurrent encoders see; 'td3' always uses 1."""
    hidden_sizes: Tuple[int, ...] = (128, 128)
    """Fully connected head: width of the current-state path, then of the layers after the memory is joined."""
    gru_hidden: int = 64
    """Hidden units of the GRU memory path (recurrent agents)."""
    attention_size: int = 64
    """Width of the additive attention scorer, score_t = v . tanh(W h_t + b) (gru_attention_td3)."""
    share_critic_encoder: bool = True
    """Both Q heads read one history summary (one GRU); False gives each twin critic its own GRU (slower)."""
    share_actor_encoder: bool = True
    """The actor reads the critic's history summary, detached (DrQ/SAC-AE style: the memory path learns from the
    TD loss only); False gives the actor its own GRU trained by the actor loss (LSTM-TD3 style, slower)."""
    navigation_features: bool = True
    """The networks read each state through :func:`drl_nav.agents.td3.navigation_features`: the sectors and the
    goal distance log-spread, x -> 1 + log(max(x, 0.01)) / log(100), and the goal angle as sin and cos.  The
    paper's state squeezes what decides collisions and arrival into a sliver of [0, 1] (obstacles at 0.25 m
    and 0.5 m differ by 0.025, a goal 10 degrees off by 0.03); False: the networks read the state as it is."""
    actor_lr: float = 1e-3
    """Adam learning rate of the actor (TD3 paper: 1e-3)."""
    critic_lr: float = 1e-3
    """Adam learning rate of the twin critic (TD3 paper: 1e-3)."""
    gamma: float = 0.99
    """Discount factor."""
    tau: float = 0.005
    """Soft (Polyak) target update rate."""
    policy_noise: float = 0.2
    """Std of the Gaussian target-policy smoothing noise, in normalised action units."""
    noise_clip: float = 0.5
    """Target-policy smoothing noise is clipped to [-noise_clip, noise_clip]."""
    policy_delay: int = 2
    """Actor and target networks are updated once every policy_delay critic updates."""
    batch_size: int = 64
    """Transitions (windows) per gradient update."""
    buffer_size: int = 200_000
    """Replay capacity in transitions (a ring: the oldest are overwritten)."""
    start_steps: int = 2000
    """Env steps with uniform random actions before the policy acts; updates start after them."""
    expl_noise_start: float = 0.2
    """Std of the Gaussian exploration noise added to the policy's actions at the first policy step."""
    expl_noise_end: float = 0.05
    """Std of the Gaussian exploration noise after the linear decay, in normalised action units."""
    expl_noise_decay_steps: int = 100_000
    """Env steps over which the exploration std falls linearly from expl_noise_start to expl_noise_end."""
    actor_preactivation_penalty: float = 0.0
    """lambda of the actor-loss term lambda * mean(u^2), u the actor's output before the tanh; 0 = off (sfujim/TD3).
    It keeps the actor out of the tanh's flat tails (what it did to success: docs/recipe.md)."""
    train_every: int = 1
    """Run the updates every train_every env steps."""
    updates_per_train: int = 1
    """Gradient updates each time training runs (updates per env step = updates_per_train / train_every)."""

    def __post_init__(self) -> None:
        if self.agent not in AGENT_NAMES:
            raise ValueError("agent must be one of %s, got '%s'" % (", ".join(AGENT_NAMES), self.agent))
        if self.history_length < 1 or not self.hidden_sizes or min(self.hidden_sizes) < 1:
            raise ValueError("history_length and hidden_sizes must be positive")
        if self.policy_delay < 1 or self.train_every < 1 or self.updates_per_train < 0:
            raise ValueError("policy_delay and train_every must be >= 1, updates_per_train >= 0")
        # A value out of range would fail only once training reaches it (a negative noise std after start_steps)
        # or train nonsense without a word (no batch, a discount above 1): refused here, naming the field.
        require_ints(self, (("gru_hidden", 1), ("attention_size", 1), ("batch_size", 1), ("buffer_size", 1),
                            ("start_steps", 0), ("expl_noise_decay_steps", 0)))
        require_range(self, (("actor_lr", 0.0, None, False), ("critic_lr", 0.0, None, False),
                             ("gamma", 0.0, 1.0, True), ("tau", 0.0, 1.0, False), ("policy_noise", 0.0, None, True),
                             ("noise_clip", 0.0, None, True), ("expl_noise_start", 0.0, None, True),
                             ("expl_noise_end", 0.0, None, True), ("actor_preactivation_penalty", 0.0, None, True)))

    def exploration_std(self, env_steps: int) -> float:
        """Exploration noise std after ``env_steps`` env steps (linear decay, then constant)."""
        fraction = max(0, env_steps - self.start_steps) / max(1, self.expl_noise_decay_steps)
        if fraction >= 1.0:
            return self.expl_noise_end
        return self.expl_noise_start + fraction * (self.expl_noise_end - self.expl_noise_start)


@dataclass(frozen=True)
class TrainerConfig:
    """Schedule of one in-process training run."""

    epochs: int = 100
    """Number of epochs; each is steps_per_epoch env steps followed by an evaluation."""
    steps_per_epoch: int = 5000
    """K: env steps per epoch.  An episode still running at the end of an epoch is stored as truncated."""
    eval_episodes: int = 10
    """Noise-free evaluation episodes after every epoch; their mean return is R_epoch."""
    seed: int = 0
    """Seed of the networks, the replay sampling, the exploration noise and the training env resets."""
    eval_seed: int = 1_000_000
    """Evaluation episode i of every epoch resets the eval env with seed eval_seed + i."""
    select_episodes: int = 50
    """Further noise-free training-world episodes after every epoch, on their own seeds, that choose best.pt
    (success rate, then mean return); R_epoch's ten are too few to rank late epochs.  0: choose on the R_epoch
    episodes."""
    select_seed: int = 2_000_000
    """Selection episode i of every epoch resets the eval env with seed select_seed + i."""
    torch_threads: int = 1
    """torch.set_num_threads for the run (small networks: 1 thread avoids synchronisation overhead)."""
    flush_denormal: bool = True
    """Flush denormal floats to zero during the run (:mod:`drl_nav.agents.cpu`): trained networks then update
    faster on x86 CPUs; results change only below 1.2e-38."""
    progress: bool = True
    """Progress on stderr: a one-line bar redrawn on a terminal, plain lines in a file or CI log."""
    progress_shaping: float = 10.0
    """k of the training-only progress term k * (d - gamma * d') (d: goal distance, m); 0 = off.
    Every reported return (R_epoch, R_ep) is the paper's reward (see :mod:`drl_nav.env.shaping`)."""
    progress_gamma: Optional[float] = 1.0
    """gamma of the progress term: None = the agent's discount (potential-based, policy-invariant); 1.0 = a plain
    progress reward k * (d - d'), which makes approaching the goal pay."""
    running_reward_scale: float = 0.5
    """Training-only factor on the running term v - |omega| of non-terminal steps; 1 = the paper's reward.
    Halving it halves what a collision-free wander until the timeout is worth."""
    progress_distance: str = "path"
    """How the progress term measures d: 'path' (the shortest collision-free route on the episode's map, so a
    detour round a wall is progress; in-process training only) or 'euclidean' (straight line; training over
    ROS always uses it, NavState carries no map).  Training-only: the agents never see the map."""
    step_penalty: float = 0.0
    """Training-only cost of every non-terminal step (standing still in front of an obstacle is then not free)."""
    proximity_penalty: float = 2.0
    """c of the training-only obstacle term -c * max(0, 1 - r_min / proximity_range) (r_min: nearest sector, m;
    0 = off)."""
    proximity_range: float = 0.5
    """Range below which the obstacle term starts, m from the laser (0.25 m beyond the footprint).  The 1 m doors
    and channels of test3 leave 0.5 m on each side: only their exact centre line is free of it."""
    turn_change_penalty: float = 0.0
    """c_w of the training-only turn-change term -c_w * |omega' - omega| (omega measured, rad/s); 0 = off."""
    mover_penalty: float = 0.0
    """c_m of the training-only mover term -c_m * (1 - t / mover_horizon): t is the time at which the first mover
    to pass within mover_clearance of the footprint, robot and movers going on at their present velocities, does so
    (:mod:`drl_nav.env.mover_threat`); 0 = off.  It reads the movers from the simulator (in-process training
    only); the agents never see it."""
    mover_horizon: float = 2.0
    """How far ahead the mover term looks, s."""
    mover_clearance: float = 0.3
    """Gap from the footprint within which a mover counts for the mover term, m (a box counts as the disc round
    it)."""
    noise_free_episodes: float = 0.0
    """Share of training episodes (after ``start_steps``) that the policy plays without exploration noise, each
    episode drawn from the exploration generator: the replay then holds what the deterministic policy does,
    e.g. where it stops for good (0 = every episode explores)."""
    stall_steps: int = 0
    """Training-only: a training episode in which the robot has stood still for this many consecutive steps
    ends there, terminated, with reward -stall_penalty (0 = off; in-process training).  A deterministic policy
    that stops in a static scene never moves on, and a timeout bootstraps, so the critic otherwise unlearns
    standing still only slowly."""
    stall_penalty: float = 20.0
    """Reward of the step that ends a stalled training episode (``stall_steps``), negated."""
    save_replay: bool = True
    """Store the replay buffer in checkpoints/last.pt so that --resume continues exactly."""
    init_from: str = ""
    """Warm start: the checkpoint, model folder or shipped model name whose networks (actor, twin critic and their
    target copies) start the run, with ``{agent}`` standing for the agent's name ('{agent}': the shipped paper
    model of each agent).  The optimizers, counters and replay buffer start empty; the history length may
    differ (the encoders' weights do not depend on it).  '': random initial weights."""
    async_evaluation: bool = False
    """Play each epoch's evaluation and selection episodes in a worker process, on a snapshot of the epoch's
    learner, while the next epoch trains (in-process training; same rows and best.pt, log.csv one epoch late)."""

    def __post_init__(self) -> None:
        require_ints(self, (("epochs", 1), ("steps_per_epoch", 1), ("eval_episodes", 1), ("select_episodes", 0),
                            ("torch_threads", 1), ("seed", 0), ("eval_seed", 0), ("select_seed", 0),
                            ("stall_steps", 0)))
        require_range(self, (("proximity_range", 0.0, None, False), ("mover_penalty", 0.0, None, True),
                             ("mover_horizon", 0.0, None, False), ("mover_clearance", 0.0, None, True)))
        if not 0.0 <= self.noise_free_episodes <= 1.0:
            raise ValueError("noise_free_episodes must be in [0, 1], got %r" % self.noise_free_episodes)
        if self.progress_distance not in ("path", "euclidean"):
            raise ValueError("progress_distance must be 'path' or 'euclidean', got '%s'" % self.progress_distance)

    def training_reward(self, agent_gamma: float, n_sectors: int = 20, sector_range_scale: float = 10.0,
                        path_available: bool = True, omega_max: float = 1.0) -> TrainingReward:
        """The :class:`drl_nav.env.shaping.TrainingReward` of this schedule (gamma None: the agent's)."""
        gamma = agent_gamma if self.progress_gamma is None else float(self.progress_gamma)
        return TrainingReward(progress=self.progress_shaping, progress_gamma=gamma,
                              running_scale=self.running_reward_scale, step_penalty=self.step_penalty,
                              proximity=self.proximity_penalty, proximity_range=self.proximity_range,
                              turn_change=self.turn_change_penalty, omega_max=omega_max,
                              stall_steps=self.stall_steps, stall_penalty=self.stall_penalty,
                              mover=self.mover_penalty, mover_horizon=self.mover_horizon,
                              mover_clearance=self.mover_clearance, n_sectors=n_sectors,
                              sector_range_scale=sector_range_scale,
                              path_distance=self.progress_distance == "path" and path_available)


def require_range(config: Any, bounds: Sequence[Tuple[str, float, Optional[float], bool]]) -> None:
    """Raise ``ValueError`` unless each named field is a finite number above its lower bound (or equal to it,
    where the fourth item is True) and not above its upper bound (None: no upper bound)."""
    for name, low, high, low_inclusive in bounds:
        value = getattr(config, name)
        number = float(value) if isinstance(value, (int, float)) and not isinstance(value, bool) else float("nan")
        above = number >= low if low_inclusive else number > low
        if not (above and (high is None or number <= high)):
            interval = "%s%g, %s" % ("[" if low_inclusive else "(", low, "inf)" if high is None else "%g]" % high)
            raise ValueError("%s must be in %s, got %r" % (name, interval, value))
