"""Simulation settings: time steps, gravity, the warehouse world, suction, rendering."""

from __future__ import annotations

from dataclasses import dataclass, field


@dataclass
class AirframeConfig:
    """How the flying airframe differs from the model its controller knows (the robot
    config): each switch 0 leaves the model as it is, so the defaults fly the paper's
    ideal quadrotor. The mass, inertia, thrust and torque errors change the physics of
    both backends;
    the latency, the battery sag and the observation noise act between the controller and
    the robot in the motion task (training, the motion evaluations), identically for both,
    and in every mission flight (the missions and the uncertainty stage's).

    Noise magnitudes of a Crazyflie 2.1's state estimate with a motion-capture or
    Lighthouse system: the firmware's own standard deviations of an external pose
    (``extPosStdDev`` 0.01 m, ``extQuatStdDev`` 4.5e-3, crazyflie-firmware
    ``src/modules/src/crtp_localization_service.c``), the BMI088 gyroscope's noise
    density (0.014 deg/s/sqrt(Hz), about 0.005 rad/s over the estimator's 100 Hz), and a
    velocity noise of 0.02 m/s (htamp's assumption: the position noise as the
    estimator's velocity sees it). ``htamp/envs/airframe.py`` applies them.
    """

    mass_error: float = 0.0
    """Relative error of the mass: the robot weighs ``mass (1 + e)`` where the controller
    assumes ``mass`` (the hover speed stays the model's)."""
    inertia_error: float = 0.0
    """Relative error of every principal moment of inertia."""
    thrust_error: float = 0.0
    """Relative error of the thrust coefficient: the rotors give ``kf (1 + e)`` where the
    controller assumes ``kf`` (e.g. 0.1: 10 % more thrust than modelled)."""
    torque_error: float = 0.0
    """Relative error of the yaw reaction coefficient ``km``."""
    battery_sag_per_min: float = 0.0
    """Fraction of the commanded thrust lost per minute since the robot's episode began
    (a discharging battery: the motors fall short of the commanded speed)."""
    latency_steps: int = 0
    """Control steps between an observation and the command computed from it reaching
    the motors (the commands before the first are hover)."""
    position_noise_m: float = 0.0
    """Standard deviation of the observed position's noise, per axis (m)."""
    velocity_noise_ms: float = 0.0
    """Standard deviation of the observed velocity's noise, per axis (m/s)."""
    attitude_noise_rad: float = 0.0
    """Standard deviation of the observed roll, pitch and yaw's noise (rad)."""
    rate_noise_rads: float = 0.0
    """Standard deviation of the observed body rates' noise, per axis (rad/s)."""

    @property
    def noisy(self) -> bool:
        """Whether any observation noise is on."""
        return any(
            v > 0
            for v in (
                self.position_noise_m,
                self.velocity_noise_ms,
                self.attitude_noise_rad,
                self.rate_noise_rads,
            )
        )

    @property
    def between(self) -> bool:
        """Whether anything acts between the controller and the robot (latency, sag, noise)."""
        return self.latency_steps > 0 or self.battery_sag_per_min > 0 or self.noisy

    def __post_init__(self) -> None:
        """Check ranges, naming the key."""
        for name in ("mass_error", "inertia_error", "thrust_error", "torque_error"):
            if not -1.0 < getattr(self, name) < 10.0:
                raise ValueError(
                    f"sim.airframe.{name} must be in (-1, 10), got {getattr(self, name)}"
                )
        for name in (
            "battery_sag_per_min",
            "latency_steps",
            "position_noise_m",
            "velocity_noise_ms",
            "attitude_noise_rad",
            "rate_noise_rads",
        ):
            if getattr(self, name) < 0:
                raise ValueError(f"sim.airframe.{name} must be >= 0, got {getattr(self, name)}")


@dataclass
class SimConfig:
    """Integration rates and the physics constants shared by every backend."""

    physics_hz: int = 240
    """Physics integration rate (Hz); PyBullet's time step is 1 / physics_hz."""
    control_hz: int = 48
    """Rate at which actions are applied (Hz); must divide physics_hz. Each control step
    holds the rotor command for physics_hz / control_hz physics steps."""
    gravity: float = 9.81
    """Gravitational acceleration along -z (m/s^2)."""
    torch_dtype: str = "float32"
    """Float type of the torch backend: float32 (fast) or float64."""
    ground_effect: bool = False
    """Rotors near a surface below them (the floor, a table top) give more thrust
    (:mod:`htamp.sim.aero`; constants in ``robot.aero``)."""
    rotor_drag: bool = False
    """Drag proportional to the rotor speeds, opposing the body-frame velocity."""
    downwash: bool = False
    """A robot below another in one world is pushed down by its wake."""
    airframe: AirframeConfig = field(default_factory=AirframeConfig)
    """The real airframe's differences from the model (all off by default)."""

    def __post_init__(self) -> None:
        """Check the rates fit together, naming the field."""
        if self.physics_hz <= 0 or self.control_hz <= 0 or self.physics_hz % self.control_hz:
            raise ValueError(
                f"sim.physics_hz ({self.physics_hz}) must be a positive multiple of "
                f"sim.control_hz ({self.control_hz})"
            )
        if self.torch_dtype not in ("float32", "float64"):
            raise ValueError(
                f"sim.torch_dtype must be float32 or float64, got {self.torch_dtype!r}"
            )


@dataclass
class SuctionConfig:
    """The suction gripper at each robot's body centre."""

    max_distance: float = 0.01
    """An object is grabbed only if its surface is within this distance of the robot's
    collision shape (m)."""
    max_force: float = 1.0
    """Strongest force the suction constraint may exert on the payload (N)."""


@dataclass
class RenderConfig:
    """Headless RGB frames (PyBullet's TinyRenderer, no display needed)."""

    width: int = 320
    """Image width (px)."""
    height: int = 240
    """Image height (px)."""
    fov_deg: float = 60.0
    """Vertical field of view (deg)."""
    distance: float = 4.0
    """Camera distance from its target (m)."""
    yaw_deg: float = 30.0
    """Camera yaw about world z (deg)."""
    pitch_deg: float = -35.0
    """Camera pitch; negative looks down (deg)."""
    target: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.5])
    """Point the camera looks at (m)."""
    near: float = 0.05
    """Near clipping plane (m)."""
    far: float = 20.0
    """Far clipping plane (m)."""
    marker_radius: float = 0.03
    """Radius of the sphere drawn at a motion target (m)."""
    marker_color: list[float] = field(default_factory=lambda: [0.1, 0.8, 0.2, 0.8])
    """RGBA of the target sphere."""


@dataclass
class WorldConfig:
    """How a scenario becomes a PyBullet warehouse."""

    start_altitude: float = 0.3
    """Height of each robot's start above its table top (m); robots sharing a table are
    spread along its longer side."""
    floor_color: list[float] = field(default_factory=lambda: [0.75, 0.75, 0.72, 1.0])
    """RGBA of the floor."""
    table_color: list[float] = field(default_factory=lambda: [0.55, 0.40, 0.25, 1.0])
    """RGBA of the tables."""
    colors: dict[str, list[float]] = field(
        default_factory=lambda: {
            "red": [0.85, 0.1, 0.1, 1.0],
            "yellow": [0.95, 0.85, 0.1, 1.0],
            "green": [0.1, 0.7, 0.2, 1.0],
            "blue": [0.1, 0.3, 0.9, 1.0],
        }
    )
    """RGBA per object colour name; a colour not listed is drawn grey."""
    object_friction: float = 0.8
    """Lateral friction of objects and table tops."""
    suction: SuctionConfig = field(default_factory=SuctionConfig)
    """The grippers."""
