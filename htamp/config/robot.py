"""The quadrotor model: physical constants, actuation, airframe geometry.

:class:`RobotConfig` is the schema of the ``robot`` config group (``conf/robot/*.yaml``);
its defaults are the Crazyflie 2.x public parameters (docs/architecture.md section 3).
Derived values (hover rpm, rotor positions, the action -> rpm map) live in
:mod:`htamp.sim.params`.

Frames: body x forward, y left, z up (along the thrust). Rotor ``i`` sits at
``arm_length * (cos a_i, sin a_i, 0)`` with ``a_i = rotor_angles_deg[i]``; the default
angles put the rotors on the diagonals, i.e. the X configuration, numbered clockwise
seen from above starting front-right.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import Enum

from htamp.config.checks import require


class CollisionShape(Enum):
    """What PyBullet collides the robot with (the visual is always the airframe)."""

    DISC = "disc"
    """A flat cylinder of ``collision_radius`` and ``collision_height``, centred on the body:
    encloses the rotors, lets the belly reach an object for suction."""
    SPHERE = "sphere"
    """A sphere of ``collision_radius`` around the body centre (a safety bubble)."""
    AIRFRAME = "airframe"
    """The airframe parts themselves (hub box, arm cylinders, rotor discs)."""


@dataclass
class BodyConfig:
    """Airframe geometry: a central box, one arm cylinder per rotor, one disc per rotor.

    The parts give the visual mesh and, unless :attr:`RobotConfig.inertia` is set, the
    inertia: each part is a uniform solid of the given relative mass (trimesh mass
    properties), summed about the common centre of mass. Part masses are weights:
    they are scaled so that they add up to :attr:`RobotConfig.mass`.
    """

    hub_size: list[float] = field(default_factory=lambda: [0.03, 0.03, 0.02])
    """Extent (x, y, z) of the central box (m)."""
    hub_mass: float = 0.0152
    """Relative mass of the hub (battery, electronics). With the other defaults the computed
    inertia is (1.15, 1.15, 2.15)e-5 kg m^2, near the cf2x values."""
    arm_radius: float = 0.003
    """Radius of each arm cylinder, running from the body centre to a rotor (m)."""
    arm_mass: float = 0.0005
    """Relative mass of one arm."""
    rotor_radius: float = 0.023
    """Radius of each rotor disc (the propeller's swept area) (m)."""
    rotor_thickness: float = 0.003
    """Thickness of each rotor disc (m)."""
    rotor_height: float = 0.006
    """Height of the rotor discs' centres above the body centre (m)."""
    rotor_mass: float = 0.0025
    """Relative mass of one rotor (motor and propeller)."""
    disc_sections: int = 16
    """Number of facets approximating each cylinder in the mesh."""
    color: list[float] = field(default_factory=lambda: [0.15, 0.15, 0.15, 1.0])
    """RGBA colour of the airframe in renders."""


@dataclass
class AeroConfig:
    """Constants of the aerodynamic effects near surfaces and other robots
    (:mod:`htamp.sim.aero`); the ``sim.ground_effect``, ``sim.rotor_drag`` and
    ``sim.downwash`` switches turn them on. Defaults: the cf2x values of
    gym-pybullet-drones (Panerati et al. 2021, its ``cf2x.urdf``)."""

    prop_radius: float = 0.0231348
    """Propeller radius R (m)."""
    ground_effect_coeff: float = 11.36859
    """C of the per-rotor ground-effect thrust ``kf w^2 (1 + C (R / 4h)^2)``."""
    drag_coeff: list[float] = field(default_factory=lambda: [9.1785e-7, 9.1785e-7, 10.311e-7])
    """Rotor drag per body axis, ``F_b = -(sum_i w_i) drag_coeff * v_b`` with the rotor
    speeds w_i in rad/s (N s^2/m, Forster 2015's identification for the Crazyflie)."""
    downwash_coeffs: list[float] = field(default_factory=lambda: [2267.18, 0.16, -0.11])
    """(c1, c2, c3) of the empirical downwash ``c1 (R / 4 dz)^2 exp(-(dxy / b)^2 / 2)``,
    ``b = c2 dz + c3`` (N, 1, m)."""

    def __post_init__(self) -> None:
        """Sizes and signs, naming the key."""
        require("robot.aero", self, "positive", "prop_radius")
        require("robot.aero", self, ">= 0", "ground_effect_coeff")
        if len(self.drag_coeff) != 3 or min(self.drag_coeff) < 0:
            raise ValueError(
                f"robot.aero.drag_coeff must be 3 numbers >= 0 (body x, y, z), got {self.drag_coeff}"
            )
        if len(self.downwash_coeffs) != 3 or self.downwash_coeffs[0] < 0:
            raise ValueError(
                f"robot.aero.downwash_coeffs must be (c1 >= 0, c2, c3), got {self.downwash_coeffs}"
            )


@dataclass
class RobotConfig:
    """A quadrotor with four fixed-pitch rotors; defaults are the Crazyflie 2.x (cf2x)."""

    name: str = "cf2x"
    """Model name, for logs."""
    mass: float = 0.027
    """Total mass without payload (kg)."""
    arm_length: float = 0.0397
    """Distance from the body centre to each rotor axis (m)."""
    rotor_angles_deg: list[float] = field(default_factory=lambda: [-45.0, -135.0, 135.0, 45.0])
    """Direction of each arm in the body x-y plane, from +x counter-clockwise (deg).
    The default is the X configuration: front-right, back-right, back-left, front-left."""
    rotor_spin: list[float] = field(default_factory=lambda: [-1.0, 1.0, -1.0, 1.0])
    """Sign of each rotor's reaction (yaw) torque about body +z: +1 turns the body
    counter-clockwise seen from above (that rotor spins clockwise). Two of each."""
    inertia: list[float] | None = field(default_factory=lambda: [1.4e-5, 1.4e-5, 2.17e-5])
    """Principal moments (Ixx, Iyy, Izz) about the centre of mass (kg m^2). When set it
    wins; null computes them from :attr:`body` with trimesh's mass properties."""
    kf: float = 3.16e-10
    """Thrust coefficient: rotor thrust = kf * rpm^2 (N / rpm^2)."""
    km: float = 7.94e-12
    """Torque coefficient: rotor reaction torque = km * rpm^2 (N m / rpm^2)."""
    thrust_to_weight: float = 2.25
    """Maximum total thrust over weight; sets the top rotor speed
    ``hover_rpm * sqrt(thrust_to_weight)``."""
    action_range: float | None = None
    """Half-width of the action map ``rpm = hover_rpm * (1 + action_range * a)``, a in
    [-1, 1]. Null derives ``sqrt(thrust_to_weight) - 1`` (0.5 for cf2x), so that a = +1
    is full thrust and a = -1 a quarter of the weight."""
    motor_time_constant: float = 0.0
    """First-order lag of the rotor speed towards its command (s); 0 = instantaneous
    (default, as in the paper). The Crazyflie's motors are of the order of 0.03-0.05 s."""
    drag: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])
    """Linear drag per body axis: force = -drag * body-frame velocity (N s/m). Default
    off; about [0.005, 0.005, 0.006] is the size of a Crazyflie's rotor drag at hover."""
    collision_shape: CollisionShape = CollisionShape.DISC
    """Shape PyBullet collides the robot with."""
    collision_radius: float = 0.06
    """Radius of the disc or sphere collision shape (m)."""
    collision_height: float = 0.02
    """Height of the disc collision shape (m)."""
    body: BodyConfig = field(default_factory=BodyConfig)
    """Airframe geometry and mass distribution."""
    aero: AeroConfig = field(default_factory=AeroConfig)
    """Ground effect, rotor drag and downwash constants (used when ``sim`` turns them on)."""

    def __post_init__(self) -> None:
        """Reject values no quadrotor can have, naming the field."""
        require(
            "robot",
            self,
            "positive",
            "mass",
            "arm_length",
            "kf",
            "km",
            "thrust_to_weight",
            "collision_radius",
            "collision_height",
        )
        if not self.rotor_spin or len(self.rotor_angles_deg) != len(self.rotor_spin):
            raise ValueError(
                "robot.rotor_angles_deg and robot.rotor_spin must list the same rotors, "
                f"got {len(self.rotor_angles_deg)} and {len(self.rotor_spin)}"
            )
        if len(self.drag) != 3:
            raise ValueError(f"robot.drag must be 3 numbers (body x, y, z), got {self.drag}")
        if self.inertia is not None and (len(self.inertia) != 3 or min(self.inertia) <= 0):
            raise ValueError(
                f"robot.inertia must be 3 positive numbers or null, got {self.inertia}"
            )
        if self.action_range is not None and not 0 < self.action_range <= 1:
            raise ValueError(
                f"robot.action_range must be in (0, 1] or null, got {self.action_range}"
            )
        require("robot", self, ">= 0", "motor_time_constant")
