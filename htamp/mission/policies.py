"""Where the mission's two policies come from: the task stage's DQN and the motion policy.

The task policy is a :data:`~htamp.plan.evaluation.FlagPolicy` (state index in the task
table, packed flags -> joint action), so the DQN and the exact optimum are interchangeable.
The motion policy is a :class:`~htamp.learn.policy.MotionPolicy`: its actor flies on the
error state it was trained on.
"""

from __future__ import annotations

from pathlib import Path

import torch

from htamp.config.mission import ControllerKind, MissionConfig
from htamp.config.scenario import Scenario
from htamp.config.task import TaskConfig
from htamp.envs.task_env import TaskObservation, make_table
from htamp.learn.dqn import QNetwork
from htamp.learn.policy import MotionPolicy
from htamp.mission.controllers import Controller, PidController, PolicyController
from htamp.plan.evaluation import FlagPolicy
from htamp.plan.transition_table import TransitionTable
from htamp.sim.params import QuadParams
from htamp.task.solve import network_policy


class MissingPolicyError(RuntimeError):
    """A policy the mission needs is not available; the message says how to get one."""


def task_table(scenario: Scenario, task: TaskConfig | None = None) -> TransitionTable:
    """The scenario's enumerated task model under ``task``'s rewards and state limit, for
    state indices and names.

    Failures only repeat states that success reaches too, so the table without uncertainty
    holds every state any uncertainty setting can reach.
    """
    return make_table(scenario, task)


def dqn_policy(weights: Path | str, table: TransitionTable) -> FlagPolicy:
    """The greedy policy of a ``task_dqn.pt`` written by the task stage.

    Raises:
        MissingPolicyError: no such file.
        ValueError: the network does not fit this scenario's task model.
    """
    path = Path(weights)
    if not path.is_file():
        raise MissingPolicyError(
            f"task DQN weights {path} not found; run the task stage first "
            "(e.g. stages=[task,mission])"
        )
    ckpt = torch.load(path, map_location="cpu", weights_only=True)
    task = ckpt["task"]
    encoder = TaskObservation(table, bool(task.get("observe_flags", True)))
    if ckpt["obs_dim"] != encoder.dim or ckpt["num_actions"] != table.n_actions:
        raise ValueError(
            f"{path}: the DQN takes {ckpt['obs_dim']} inputs and {ckpt['num_actions']} joint actions, "
            f"but scenario {table.mmdp.scenario.name!r} has {encoder.dim} and {table.n_actions}; "
            "train the task stage on this scenario"
        )
    widths = ckpt.get("hidden_sizes", task["dqn"]["hidden_sizes"])  # the trained widths
    q = QNetwork(ckpt["obs_dim"], ckpt["num_actions"], list(widths), ckpt.get("factors"))
    q.load_state_dict(ckpt["state_dict"])
    return network_policy(q.eval(), encoder)


def make_controller(
    cfg: MissionConfig, params: QuadParams, num_robots: int, motion: MotionPolicy | None = None
) -> Controller:
    """The controller ``cfg.controller`` names: the motion policy ``motion`` (its actor on
    the error state it was trained on), the PID or the geometric controller.

    Raises:
        MissingPolicyError: ``policy`` is named and ``motion`` is None.
    """
    kind = ControllerKind(cfg.controller)
    if kind is ControllerKind.pid:
        return PidController(params, cfg.pid, num_robots)
    if kind is ControllerKind.geometric:
        from htamp.mission.geometric import GeometricController

        return GeometricController(params, cfg.geometric, num_robots)
    if motion is None:
        raise MissingPolicyError(
            f"mission.controller={kind.value} needs a trained motion policy, and none is available: run "
            "the motion stage first (stages=[motion,task,mission]) or load one with "
            "motion.pretrained=..., or fly the PID baseline with mission.controller=pid"
        )
    if kind is ControllerKind.policy_h:
        from htamp.motion.header_actor import header_policy

        motion = header_policy(motion)
    return PolicyController(
        motion.actor,
        motion.observation,
        trim=cfg.trim,
        control_dt=params.control_dt,
        num_robots=num_robots,
    )
