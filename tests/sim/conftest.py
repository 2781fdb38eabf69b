"""Fixtures for the simulator tests: cf2x parameters and both backends behind one API."""

from __future__ import annotations

from collections.abc import Callable, Iterator

import numpy as np
import pytest
import torch

from htamp.config.robot import RobotConfig
from htamp.config.sim import SimConfig
from htamp.sim.bullet import connect_direct, disconnect
from htamp.sim.dynamics import TorchQuads
from htamp.sim.params import QuadParams
from htamp.sim.pybullet_quad import PyBulletQuads


class NumpyQuad:
    """``n`` robots (default one) of either backend with numpy in and out, float64;
    ``world`` (``surfaces``, ``shared_airspace``) goes to the backend."""

    def __init__(
        self, backend: str, robot: RobotConfig, sim: SimConfig, n: int = 1, **world
    ) -> None:
        self.params = QuadParams.from_config(robot, sim)
        self.n = n
        self.client = None
        if backend == "pybullet":
            self.client = connect_direct(sim)
            self.sim = PyBulletQuads(self.params, robot, self.client, n, **world)
        else:
            self.sim = TorchQuads(self.params, n, dtype=torch.float64, **world)

    def _in(self, x: np.ndarray):
        x = np.broadcast_to(np.asarray(x, dtype=float), (self.n, np.shape(x)[-1])).copy()
        return x if self.client is not None else torch.as_tensor(x)

    def reset(self, pos, quat=(0, 0, 0, 1), vel=(0, 0, 0), angvel=(0, 0, 0)) -> None:
        """Place every robot (rows per robot, or one row for all)."""
        ids = np.arange(self.n) if self.client is not None else torch.arange(self.n)
        self.sim.reset(ids, self._in(pos), self._in(quat), self._in(vel), self._in(angvel))

    def step_action(self, action) -> None:
        self.sim.step(self.params.action_to_rpm(self._in(action)))

    def step_rpm(self, rpm) -> None:
        self.sim.step(self._in(rpm))

    def state(self) -> dict[str, np.ndarray]:
        """The first robot's state."""
        return {k: v[0] for k, v in self.states().items()}

    def states(self) -> dict[str, np.ndarray]:
        """Every robot's state, rows per robot."""
        s = self.sim.state()
        return {k: np.asarray(v, dtype=float).copy() for k, v in s._asdict().items()}

    def close(self) -> None:
        if self.client is not None:
            disconnect(self.client)


@pytest.fixture(params=["pybullet", "torch"])
def make_quad(request) -> Iterator[Callable[..., NumpyQuad]]:
    """Factory of one-robot simulators of the parametrised backend."""
    made: list[NumpyQuad] = []

    def _make(
        robot: RobotConfig | None = None, sim: SimConfig | None = None, n: int = 1, **world
    ) -> NumpyQuad:
        quad = NumpyQuad(request.param, robot or RobotConfig(), sim or SimConfig(), n, **world)
        made.append(quad)
        return quad

    yield _make
    for quad in made:
        quad.close()
