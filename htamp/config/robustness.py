"""Typed config of the robustness stage (``stages=[robustness]``, key ``robustness``)."""

from __future__ import annotations

from dataclasses import dataclass, field

from htamp.config.checks import require

#: What ``robustness.controllers`` may list.
CONTROLLERS = ("policy", "pid", "geometric")


@dataclass
class RobustnessConfig:
    """How a controller degrades when the airframe is not the model (each perturbation
    alone at the sizes listed, then all drawn together), flown in PyBullet with the
    motion evaluation's protocol (``motion.eval``) at ``hover_episodes`` episodes."""

    controllers: list[str] = field(default_factory=lambda: list(CONTROLLERS))
    """Flown side by side: ``policy`` (the motion stage's or ``motion.pretrained``),
    ``pid`` (``mission.pid``), ``geometric`` (``mission.geometric``)."""
    mass_error: list[float] = field(default_factory=lambda: [-0.3, -0.2, -0.1, 0.1, 0.2, 0.3])
    """Relative mass errors (``sim.airframe.mass_error``), one evaluation each."""
    inertia_error: list[float] = field(default_factory=lambda: [-0.3, -0.2, -0.1, 0.1, 0.2, 0.3])
    """Relative inertia errors (``sim.airframe.inertia_error``)."""
    thrust_error: list[float] = field(default_factory=lambda: [-0.15, -0.1, -0.05, 0.05, 0.1, 0.15])
    """Relative thrust-coefficient errors (``sim.airframe.thrust_error``)."""
    motor_lag_s: list[float] = field(default_factory=lambda: [0.02, 0.05, 0.08])
    """Motor time constants (``robot.motor_time_constant``, s)."""
    latency_steps: list[int] = field(default_factory=lambda: [1, 2, 3])
    """Control latencies (``sim.airframe.latency_steps``)."""
    noise_scale: list[float] = field(default_factory=lambda: [1.0, 2.0, 3.0])
    """Multiples of a Crazyflie's state-estimate noise (:data:`CRAZYFLIE_NOISE`)."""
    draws: int = 8
    """Airframes drawn with every perturbation at once (the ``all`` case)."""
    all_mass_error: float = 0.2
    """``all``: mass and inertia errors drawn uniformly in +-this."""
    all_thrust_error: float = 0.1
    """``all``: thrust-coefficient error drawn uniformly in +-this."""
    all_motor_lag_s: float = 0.05
    """``all``: motor time constant drawn uniformly in [0, this] (s)."""
    all_latency_steps: int = 1
    """``all``: the control latency (steps)."""
    all_noise_scale: float = 1.0
    """``all``: the noise, a multiple of :data:`CRAZYFLIE_NOISE`."""
    hover_episodes: int = 50
    """Hover episodes of each evaluation (the motion evaluation's protocol otherwise)."""

    def __post_init__(self) -> None:
        """Check the settings, naming the key."""
        unknown = [c for c in self.controllers if c not in CONTROLLERS]
        if unknown or not self.controllers:
            raise ValueError(
                f"robustness.controllers must list some of {list(CONTROLLERS)}, got {self.controllers}"
            )
        require("robustness", self, ">= 1", "hover_episodes")
        require("robustness", self, ">= 0", "draws", "all_motor_lag_s", "all_latency_steps")
        for name in ("motor_lag_s", "latency_steps", "noise_scale"):
            if any(v < 0 for v in getattr(self, name)):
                raise ValueError(
                    f"robustness.{name} must hold values >= 0, got {getattr(self, name)}"
                )


#: A Crazyflie 2.1's state-estimate noise with a motion-capture or Lighthouse system, as
#: ``sim.airframe`` takes it (the sources: :class:`htamp.config.sim.AirframeConfig`).
CRAZYFLIE_NOISE = {
    "position_noise_m": 0.01,
    "velocity_noise_ms": 0.02,
    "attitude_noise_rad": 0.009,
    "rate_noise_rads": 0.005,
}
