"""Simulation settings: time steps, gravity, the warehouse world, suction, rendering."""

from __future__ import annotations

from dataclasses import dataclass, field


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
