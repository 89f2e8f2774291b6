"""Typed configuration of the simulator, with its defaults written once here.

Each dataclass is one YAML section (``robot:``, ``laser:``) or the top level of
``sim:``; keys are the constructor's keyword arguments, and an unknown key is
an error naming the nearest valid key (see :func:`drl_nav.config.build_config`).
"""
from __future__ import annotations

from dataclasses import dataclass, field


@dataclass(frozen=True)
class RobotConfig:
    """A Pioneer 3-DX-like differential-drive base with a circular footprint."""

    radius: float = 0.25
    """Footprint radius, m (a P3-DX is about 0.45 m long and 0.38 m wide without bumpers)."""
    v_min: float = 0.0
    """Lowest linear velocity command, m/s (the paper's robot does not reverse)."""
    v_max: float = 1.0
    """Highest linear velocity command, m/s."""
    omega_max: float = 1.0
    """Highest absolute angular velocity command, rad/s."""
    accel_limits: bool = False
    """Limit accelerations (off by default: the paper's commands act at once)."""
    max_lin_accel: float = 1.5
    """Linear acceleration limit when ``accel_limits`` is on, m/s^2."""
    max_ang_accel: float = 3.0
    """Angular acceleration limit when ``accel_limits`` is on, rad/s^2."""

    def __post_init__(self) -> None:
        if self.radius <= 0:
            raise ValueError("radius must be positive")
        if self.v_max < self.v_min:
            raise ValueError("v_max must be >= v_min")


@dataclass(frozen=True)
class LaserConfig:
    """A 2D laser scanner at the centre of the base, looking forward."""

    fov_deg: float = 180.0
    """Field of view, degrees, centred on the heading."""
    beams: int = 180
    """Number of beams, spread evenly over the field of view (both ends included)."""
    range_min: float = 0.05
    """Shortest measurable range, m; closer returns read -inf (REP 117)."""
    range_max: float = 10.0
    """Longest measurable range, m (the paper's 10 m); no return reads +inf (REP 117)."""
    noise_std: float = 0.0
    """Standard deviation of additive Gaussian range noise, m."""
    dropout: float = 0.0
    """Probability that a beam returns nothing valid (NaN, REP 117)."""

    def __post_init__(self) -> None:
        if self.beams < 2:
            raise ValueError("beams must be at least 2")
        if not 0.0 < self.fov_deg <= 360.0:
            raise ValueError("fov_deg must be in (0, 360]")
        if not 0.0 <= self.dropout <= 1.0:
            raise ValueError("dropout must be in [0, 1]")
        if self.noise_std < 0.0:
            raise ValueError("noise_std must be >= 0")


@dataclass(frozen=True)
class SimConfig:
    """The simulator: timing, robot, laser and episode sampling."""

    sim_rate: float = 30.0
    """Simulation ticks per second of sim time, Hz (the paper's 30 Hz)."""
    control_period: float = 0.1
    """Sim time one agent action lasts, s (3 ticks at 30 Hz)."""
    spawn_margin: float = 0.1
    """Extra free space around start and goal beyond the footprint radius, m."""
    max_reset_tries: int = 1000
    """Draws of start, goal and boxes tried before a reset gives up."""
    robot: RobotConfig = field(default_factory=RobotConfig)
    """The base (the ``robot:`` section)."""
    laser: LaserConfig = field(default_factory=LaserConfig)
    """The scanner (the ``laser:`` section)."""

    @property
    def dt(self) -> float:
        """One tick, s."""
        return 1.0 / self.sim_rate

    @property
    def ticks_per_control(self) -> int:
        """Ticks per agent action."""
        return max(1, int(round(self.control_period * self.sim_rate)))
