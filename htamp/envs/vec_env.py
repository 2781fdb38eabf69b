"""The motion task for N robots at once as an rsl-rl ``VecEnv`` (rsl-rl-lib 5.x contract).

Two simulators behind one class: ``torch`` (the batched dynamics, :mod:`htamp.sim.dynamics`)
and ``pybullet`` (N robots in one DIRECT world, collisions off). Both run the same
:class:`~htamp.envs.motion_task.MotionTaskRunner`, hence the same observation, reward
and termination as the gymnasium envs.

Step semantics (as rsl-rl and Isaac Lab expect): robots whose episode ended are reset
inside :meth:`step`; the returned observations are those after the reset. Extras:

- ``time_outs`` (N,) float: 1 where the episode hit its time limit without a crash;
- ``final_observation`` (N, 12): the observation reached by this step, before resets
  (what an off-policy learner bootstraps from);
- ``terminated`` (N,) bool: crashed (flip or workspace exit) this step;
- ``log``: ``/motion/distance_m`` and ``/motion/crash_rate`` means.

Tensors live on ``device``; observations are float32 under the group ``"policy"``.
One PyBullet world rather than subprocesses: the pybullet backend spends its time in
per-robot PyBullet calls from Python; measured at N = 1024 on the shared 2-core machine,
two processes of 512 robots each, with no communication at all, reached only 1.3x one
process (53k vs 41k robot steps/s): too little to pay for the inter-process traffic and
lock-step synchronisation a real split needs. The torch backend is 20-100x faster at
N = 1024-4096; use it for throughput, with ``torch.set_num_threads(1)``
on a shared 2-core machine (two threads were ~100x slower under contention, see
``bench/bench_physics.py``).
"""

from __future__ import annotations

from typing import Any

import numpy as np
import torch
from rsl_rl.env import VecEnv
from tensordict import TensorDict

from htamp.config.motion_env import MotionEnvConfig
from htamp.config.robot import RobotConfig
from htamp.config.sim import SimConfig
from htamp.envs.array_kit import ArrayKit
from htamp.envs.motion_task import MotionTaskRunner
from htamp.sim.bullet import connect_direct, disconnect
from htamp.sim.dynamics import TorchQuads
from htamp.sim.params import QuadParams
from htamp.sim.pybullet_quad import PyBulletQuads

_DTYPES = {"float32": torch.float32, "float64": torch.float64}
BACKENDS = ("torch", "pybullet")
"""Simulators the VecEnv can run on (``motion.backend`` in the composed config)."""


class MotionVecEnv(VecEnv):
    """N independent quadrotors, each with its own target; an rsl-rl VecEnv."""

    def __init__(
        self,
        num_envs: int,
        cfg: MotionEnvConfig | None = None,
        robot: RobotConfig | None = None,
        sim: SimConfig | None = None,
        backend: Any = "torch",
        device: str = "cpu",
        seed: int = 0,
        compile_physics: bool = False,
    ) -> None:
        """Build N robots and reset them all.

        Args:
            num_envs: N.
            cfg: the motion MDP; ``cfg.task`` picks hover or track.
            robot: the quadrotor (default cf2x).
            sim: time steps; ``sim.torch_dtype`` for the torch backend.
            backend: ``"torch"`` or ``"pybullet"`` (or an Enum with that value).
            device: torch device of the returned tensors (and of the torch backend).
            seed: seeds start and target draws.
            compile_physics: the torch backend's step through ``torch.compile``.
        """
        if num_envs < 1:
            raise ValueError(f"num_envs must be >= 1, got {num_envs}")
        self.cfg = cfg or MotionEnvConfig()
        """The motion MDP config (rsl-rl logs it)."""
        robot, sim = robot or RobotConfig(), sim or SimConfig()
        self.backend = str(getattr(backend, "value", backend))
        """The simulator in use: "torch" or "pybullet"."""
        if self.backend not in BACKENDS:
            raise ValueError(f"backend must be one of {BACKENDS}, got {backend!r}")
        self.device = torch.device(device)
        """Device of every returned tensor."""
        self.num_envs = num_envs
        """N."""
        params = QuadParams.from_config(robot, sim)
        self.num_actions = params.num_rotors
        """R = 4 normalised rotor speeds in [-1, 1]."""
        self._client: int | None = None
        if self.backend == "torch":
            dtype = _DTYPES[sim.torch_dtype]
            quads: Any = TorchQuads(params, num_envs, self.device, dtype, compile=compile_physics)
            rng = torch.Generator(self.device).manual_seed(seed)
            kit = ArrayKit(rng, device=self.device, dtype=dtype)
        else:
            self._client = connect_direct(sim)
            quads = PyBulletQuads(params, robot, self._client, num_envs)
            kit = ArrayKit(np.random.default_rng(seed))
        self.quads = quads
        """The simulator (TorchQuads or PyBulletQuads)."""
        self.task = MotionTaskRunner(self.cfg, quads, kit)
        """Targets, sampling and the MDP terms."""
        self.max_episode_length = self.task.max_steps
        """Episode length in control steps."""
        self.differentiable = False
        """Whether :meth:`step` lets autograd through (:meth:`set_differentiable`)."""
        with torch.inference_mode():
            self.task.reset(self._ids(torch.arange(num_envs)))
            self._obs = self._tensor(self.task.observe())

    # rsl-rl may replace the buffer (``init_at_random_ep_len``): keep it the task's counter.
    @property
    def episode_length_buf(self) -> torch.Tensor:
        """(N,) control steps since each robot's last reset."""
        steps = self.task.steps
        return steps if isinstance(steps, torch.Tensor) else torch.from_numpy(steps)

    @episode_length_buf.setter
    def episode_length_buf(self, value: torch.Tensor) -> None:
        steps = self.task.steps
        if isinstance(steps, torch.Tensor):
            self.task.set_steps(value.to(steps.device))
        else:
            self.task.set_steps(value.cpu().numpy())

    def _tensor(self, x: Any, dtype: torch.dtype = torch.float32) -> torch.Tensor:
        if isinstance(x, np.ndarray):
            x = torch.from_numpy(x)
        return x.to(self.device, dtype)

    def _ids(self, ids: torch.Tensor) -> Any:
        return ids.cpu().numpy() if self._client is not None else ids.to(self.device)

    def get_observations(self) -> TensorDict:
        """Current observations: ``{"policy": (N, 12)}``."""
        return TensorDict({"policy": self._obs}, batch_size=[self.num_envs], device=self.device)

    def reset(self, options: dict[str, Any] | None = None) -> TensorDict:
        """Reset every robot (``options`` as in the gymnasium envs, rows per robot)."""
        with self._mode():
            self.task.reset(self._ids(torch.arange(self.num_envs)), options)
            self._obs = self._tensor(self.task.observe())
        return self.get_observations()

    def set_differentiable(self, on: bool = True) -> None:
        """Let gradients pass through :meth:`step` from the actions to the observations and
        rewards (torch backend: the differentiable simulator), or stop them again."""
        if on and self._client is not None:
            raise ValueError("a differentiable rollout needs motion.backend=torch")
        self.differentiable = self.quads.differentiable = on
        self.cut_graph()

    def _mode(self) -> Any:
        """Autograd on for a differentiable rollout, else inference mode (fast, no history;
        its tensors could never enter a graph later)."""
        return torch.enable_grad() if self.differentiable else torch.inference_mode()

    def cut_graph(self) -> None:
        """End the autograd history of everything carried to the next step."""
        self.task.cut_graph()
        self._obs = self._obs.detach().clone()

    def step(self, actions: torch.Tensor) -> tuple[TensorDict, torch.Tensor, torch.Tensor, dict]:
        """Apply (N, 4) actions for one control step; reset robots whose episode ended.
        Differentiable (:meth:`set_differentiable`): the observations, rewards and final
        observations carry the gradient of the actions and of the earlier steps."""
        with self._mode():
            a: Any = actions if self.differentiable else actions.detach()
            a = (
                a.cpu().numpy().astype(np.float64)
                if self._client is not None
                else a.to(self.quads.dtype)
            )
            obs, out, truncated = self.task.step(a)
            final_obs = self._tensor(obs)
            terminated = self._tensor(out.terminated, torch.bool)
            time_outs = self._tensor(truncated, torch.bool)
            dones = terminated | time_outs
            done_ids = dones.nonzero().squeeze(-1)
            self._obs = final_obs
            if len(done_ids):
                ids = self._ids(done_ids)
                self.task.reset(ids)
                self._obs = final_obs.clone()
                self._obs[done_ids] = self._tensor(self.task.observe(ids))
            extras = {
                "time_outs": time_outs.float(),
                "final_observation": final_obs,
                "terminated": terminated,
                "log": {
                    "/motion/distance_m": self._tensor(out.distance).mean(),
                    "/motion/crash_rate": terminated.float().mean(),
                },
            }
            return self.get_observations(), self._tensor(out.reward), dones.float(), extras

    def state_dict(self) -> dict:
        """The robots, their episodes and targets, the draw generator and the current
        observations, for checkpoints: a restored env continues the same trajectories."""
        return {
            "quads": self.quads.state_dict(),
            "task": self.task.state_dict(),
            "obs": self._obs.clone(),
        }

    def load_state_dict(self, state: dict) -> None:
        """Restore :meth:`state_dict` (an env built with the same arguments)."""
        self.quads.load_state_dict(state["quads"])
        self.task.load_state_dict(state["task"])
        self._obs = state["obs"].to(self.device).clone()

    def close(self) -> None:
        """Release the PyBullet client, if any."""
        if self._client is not None:
            disconnect(self._client)
            self._client = None
