"""The contract between the motion environments and a quadrotor simulator.

Two simulators implement it: :class:`htamp.sim.pybullet_quad.PyBulletQuads` (numpy
arrays, PyBullet physics) and :class:`htamp.sim.dynamics.TorchQuads` (torch tensors,
the same equations batched). Shapes: N robots, R rotors.
"""

from __future__ import annotations

from typing import Any, NamedTuple, Protocol

from htamp.sim.params import QuadParams


class QuadState(NamedTuple):
    """Kinematic state of N robots, world frame (numpy arrays or torch tensors)."""

    pos: Any
    """(N, 3) centre-of-mass positions (m)."""
    quat: Any
    """(N, 4) orientations, (x, y, z, w)."""
    vel: Any
    """(N, 3) linear velocities (m/s)."""
    angvel: Any
    """(N, 3) angular velocities, world frame (rad/s)."""
    rpm: Any
    """(N, R) current rotor speeds (rpm)."""


class QuadBackend(Protocol):
    """N quadrotors advanced one control step at a time."""

    params: QuadParams
    """The constants both backends share."""
    num_robots: int
    """N."""
    differentiable: bool
    """Whether steps replace the state tensors for autograd (only the torch backend can)."""

    def reset(self, ids: Any, pos: Any, quat: Any, vel: Any, angvel: Any) -> None:
        """Place robots ``ids`` (index array) at the given state (rows match ``ids``);
        their rotors are set to hover speed."""

    def step(self, rpm_cmd: Any) -> None:
        """Hold the (N, R) rotor command for one control step (``params.substeps``
        physics steps)."""

    def cut_graph(self) -> None:
        """Detach the state from any autograd history (only the torch backend keeps one)."""

    def state(self) -> QuadState:
        """The current state (arrays may be views: copy before mutating)."""

    def state_rows(self) -> list[tuple]:
        """Each robot's (pos, quat, vel, angvel), as tuples of Python floats (one robot's
        step runs on floats, cheaper than one-row arrays)."""

    def state_dict(self) -> dict:
        """Everything that evolves, as torch tensors (copies), for checkpoints."""

    def load_state_dict(self, state: dict) -> None:
        """Restore :meth:`state_dict` (same N)."""
