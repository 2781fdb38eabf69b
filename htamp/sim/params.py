"""Constants derived from the robot and simulation configs, shared by every backend.

Both simulators (PyBullet and the batched torch dynamics) read a :class:`QuadParams`,
so they cannot disagree on a number. The model (docs/architecture.md section 3): rotor ``i``
turning at ``w_i`` rpm pushes ``kf w_i^2`` along body z at its arm position and twists the
body by ``rotor_spin[i] * km * w_i^2`` about body z.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property
from typing import Any

import numpy as np

from htamp.config.robot import RobotConfig
from htamp.config.sim import AirframeConfig, SimConfig
from htamp.sim.aero import AeroParams
from htamp.sim.body import principal_inertia, rotor_positions


def lag_weight(tau: Any, dt: float) -> Any:
    """Weight of a physics step of ``dt`` in a first-order rotor lag of time constant
    ``tau`` (s): ``1 - exp(-dt / tau)``, the exact discretisation; 1 (no lag) where tau is
    0. ``tau`` a float, or a torch tensor of time constants (elementwise)."""
    if isinstance(tau, int | float):
        return 1.0 - math.exp(-dt / tau) if tau > 0 else 1.0
    return (1.0 - (-dt / tau.clamp(min=1e-12)).exp()).where(tau > 0, 1.0)


def hover_rpm(mass: float, kf: float, gravity: float, num_rotors: int = 4) -> float:
    """Rotor speed at which ``num_rotors`` equal rotors carry ``mass``: sqrt(m g / (n kf))."""
    return math.sqrt(mass * gravity / (num_rotors * kf))


@dataclass(frozen=True)
class QuadParams:
    """Every number the dynamics need, derived once. Arrays are float64 numpy."""

    mass: float
    """Robot mass without payload (kg)."""
    inertia: np.ndarray
    """(3,) principal moments about the centre of mass, body axes (kg m^2)."""
    kf: float
    """Thrust coefficient (N / rpm^2)."""
    km: float
    """Reaction-torque coefficient (N m / rpm^2)."""
    gravity: float
    """g (m/s^2), acting along -z."""
    rotor_positions: np.ndarray
    """(R, 3) rotor positions, body frame (m)."""
    rotor_spin: np.ndarray
    """(R,) sign of each rotor's yaw reaction torque."""
    mixer: np.ndarray
    """(R, 4): body wrench (thrust z, torque x, y, z) = rpm^2 @ mixer."""
    hover_rpm: float
    """Rotor speed that holds the robot's weight (rpm)."""
    action_range: float
    """rpm = hover_rpm * (1 + action_range * a)."""
    motor_alpha: float
    """Fraction of the gap to the commanded rpm closed per physics step (1 = no lag)."""
    drag: np.ndarray
    """(3,) linear drag per body axis (N s/m)."""
    physics_dt: float
    """Physics time step (s)."""
    substeps: int
    """Physics steps per control step."""
    aero: AeroParams
    """Ground effect, rotor drag and downwash: which are on, their constants."""
    airframe: AirframeConfig = field(default_factory=AirframeConfig)
    """How the flying airframe differs from this model (``sim.airframe``)."""

    @cached_property
    def physics_mixer(self) -> np.ndarray:
        """(R, 4) the mixer the rotors really have: :attr:`mixer` with the thrust columns
        times ``1 + airframe.thrust_error`` and the yaw column times ``1 +
        airframe.torque_error``. The simulators apply it; controllers, the action map and
        the hover speed keep the model's :attr:`mixer`."""
        thrust, torque = 1.0 + self.airframe.thrust_error, 1.0 + self.airframe.torque_error
        return self.mixer * np.array([thrust, thrust, thrust, torque])

    @property
    def physics_mass(self) -> float:
        """The mass the simulators fly: :attr:`mass` times ``1 + airframe.mass_error``."""
        return self.mass * (1.0 + self.airframe.mass_error)

    @cached_property
    def physics_inertia(self) -> np.ndarray:
        """(3,) the simulators' inertia: :attr:`inertia` times ``1 + airframe.inertia_error``."""
        return self.inertia * (1.0 + self.airframe.inertia_error)

    @cached_property
    def physics_mixer_rows(self) -> tuple[tuple[float, ...], ...]:
        """:attr:`physics_mixer`'s rows as Python floats (one tuple per rotor)."""
        return tuple(map(tuple, self.physics_mixer.tolist()))

    @property
    def num_rotors(self) -> int:
        """Number of rotors R (the action dimension)."""
        return len(self.rotor_spin)

    @cached_property
    def linear_drag(self) -> np.ndarray | None:
        """(3,) ``drag`` when any of it is non-zero, else None (no drag force)."""
        return self.drag if bool((self.drag != 0).any()) else None

    @cached_property
    def loads_follow_state(self) -> bool:
        """Whether the loads depend on the state (drag, an aerodynamic effect), so that
        the backends recompute them every physics step."""
        return self.linear_drag is not None or self.aero.any

    @property
    def control_dt(self) -> float:
        """Control period (s)."""
        return self.physics_dt * self.substeps

    @property
    def min_rpm(self) -> float:
        """Rotor speed at action -1."""
        return self.hover_rpm * (1.0 - self.action_range)

    @property
    def max_rpm(self) -> float:
        """Rotor speed at action +1."""
        return self.hover_rpm * (1.0 + self.action_range)

    @classmethod
    def from_config(cls, robot: RobotConfig, sim: SimConfig) -> QuadParams:
        """Derive the parameters (the configs validate themselves on construction)."""
        n = len(robot.rotor_spin)
        positions = rotor_positions(robot)
        spin = np.asarray(robot.rotor_spin, dtype=float)
        mixer = np.stack(
            [
                np.full(n, robot.kf),
                robot.kf * positions[:, 1],
                -robot.kf * positions[:, 0],
                robot.km * spin,
            ],
            1,
        )
        action_range = (
            math.sqrt(robot.thrust_to_weight) - 1.0
            if robot.action_range is None
            else robot.action_range
        )
        if not 0 < action_range <= 1:
            raise ValueError(
                f"robot.thrust_to_weight {robot.thrust_to_weight} gives an action "
                f"range {action_range:.3f} outside (0, 1]; set robot.action_range"
            )
        dt = 1.0 / sim.physics_hz
        tau = robot.motor_time_constant
        return cls(
            mass=robot.mass,
            inertia=principal_inertia(robot),
            kf=robot.kf,
            km=robot.km,
            gravity=sim.gravity,
            rotor_positions=positions,
            rotor_spin=spin,
            mixer=mixer,
            hover_rpm=hover_rpm(robot.mass, robot.kf, sim.gravity, n),
            action_range=action_range,
            motor_alpha=lag_weight(tau, dt),
            drag=np.asarray(robot.drag, dtype=float),
            physics_dt=dt,
            substeps=sim.physics_hz // sim.control_hz,
            aero=AeroParams.from_config(robot, sim),
            airframe=sim.airframe,
        )

    def action_to_rpm(self, action: Any) -> Any:
        """Map actions in [-1, 1] (clipped) to rpm: numpy arrays, torch tensors, or a list
        of floats (one robot's command, mapped in Python floats)."""
        h, k = self.hover_rpm, self.action_range
        if isinstance(action, list):
            return [h * (1.0 + k * (-1.0 if a < -1.0 else 1.0 if a > 1.0 else a)) for a in action]
        return h * (1.0 + k * action.clip(-1.0, 1.0))

    def rpm_to_action(self, rpm: Any) -> Any:
        """Inverse of :meth:`action_to_rpm` (no clipping)."""
        return (rpm / self.hover_rpm - 1.0) / self.action_range
