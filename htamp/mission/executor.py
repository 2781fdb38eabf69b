"""The hierarchical loop of paper figure 7 in PyBullet.

Per task-level step: read the task state from the world -> the task policy picks a joint
action -> each robot's action becomes a primitive (:mod:`htamp.mission.waypoints`) -> the
primitives move reference points -> the controller turns them into rotor commands ->
``Warehouse.step``. With ``sim.airframe``'s latency, battery sag or noise on, they act
between the controller and the robots as in the motion task (:class:`AirframeChain`):
the controller sees the noisy estimate, its commands reach the motors late and sagging;
the world, the safety checks and the primitives read the true state. The step ends when every primitive is done, or at
``safety.step_time_limit_s`` (a robot still busy has failed its action). Collisions are
checked every control step; with ``safety.response=retreat`` both robots abort and fly
back to where the step began, so a colliding robot's action has no effect, as in the task
model. Then the world is read again: the four flags and the new state go to the policy.
A mission ends when every object is home, at ``mission.time_limit_s`` simulated seconds,
or on the first crash; no exception escapes :meth:`MissionExecutor.run`.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from htamp.config.mission import CollisionResponse, MissionConfig
from htamp.envs.airframe import AirframeChain
from htamp.envs.array_kit import ArrayKit
from htamp.mission.controllers import Controller
from htamp.mission.primitives import Primitive, PrimitiveRunner
from htamp.mission.safety import SafetyMonitor, step_flags
from htamp.mission.waypoints import PrimitivePlanner, StepView
from htamp.mission.world import abstract_state, read_placements, reset_world
from htamp.plan.evaluation import FlagPolicy
from htamp.plan.mmdp import TaskMMDP, TaskState, pack_flags
from htamp.plan.transition_table import TransitionTable
from htamp.sim.backend import QuadState
from htamp.sim.rotations import columns, components
from htamp.sim.warehouse import Warehouse, robot_start_positions

FrameHook = Callable[[float], None]
"""Called after every control step with the mission's simulated time (s), e.g. to record video."""


@dataclass
class StepRecord:
    """One task-level step as it happened."""

    index: int
    """Step number, from 0."""
    t_start: float
    """Simulated time at its start (s)."""
    t_end: float
    """Simulated time at its end (s)."""
    actions: list[str]
    """Each robot's task action name."""
    flags: np.ndarray
    """(n, 4) bool flags (isCollision, isPicked, isDropped, isFinished) read from the world."""
    collisions: list[tuple[int, int]] = field(default_factory=list)
    """Robot pairs that collided this step."""
    collision_times: list[float] = field(default_factory=list)
    """Simulated time of each collision in ``collisions`` (s)."""
    pick_failures: list[int] = field(default_factory=list)
    """Robots whose attempted pick did not end with the object in hand."""
    invalid: list[int] = field(default_factory=list)
    """Robots whose action could not be attempted (nothing to pick, nothing held, no slot)."""
    timed_out: list[int] = field(default_factory=list)
    """Robots still busy at the step time limit (their action failed)."""
    state: TaskState | None = None
    """Task state read from the world after the step."""


@dataclass
class MissionResult:
    """Outcome of one mission."""

    success: bool
    """Every object ended on its goal table."""
    reason: str
    """Why it ended: ``all objects home``, ``time limit``, or the failure."""
    steps: int
    """Task-level steps taken."""
    collisions: int
    """Colliding robot pairs, summed over steps."""
    pick_failures: int
    """Attempted picks that did not catch the object."""
    timed_out: int
    """Robot actions still busy at the step time limit (they failed), summed over steps."""
    invalid: int
    """Robot actions that could not be attempted, summed over steps."""
    sim_time_s: float
    """Simulated time (s)."""
    wall_s: float
    """Wall-clock time (s)."""
    timeline: list[StepRecord] = field(default_factory=list)
    """Every step."""


class MissionExecutor:
    """Runs missions of one warehouse with one controller shared by all robots."""

    def __init__(
        self, w: Warehouse, controller: Controller, cfg: MissionConfig, mmdp: TaskMMDP
    ) -> None:
        """Executor of ``w``; ``mmdp`` names the actions and the goals of the task level."""
        self.w = w
        self.controller = controller
        self.cfg = cfg
        self.mmdp = mmdp
        self.monitor = SafetyMonitor(w, cfg.safety)
        """Collision and crash checks."""
        self.planner = PrimitivePlanner(w, cfg)
        """Task action -> primitive."""
        self.dt = w.params.control_dt
        """Control period (s)."""
        self.time = 0.0
        """Simulated time of the current mission (s)."""
        self.refs = w.state().pos.copy()
        """(n, 3) each robot's current reference point (m)."""
        self.on_frame: FrameHook | None = None
        """Optional hook run after every control step."""
        self.chain: AirframeChain | None = None
        """What acts between the controller and the robots (``sim.airframe``), or None."""
        self._flown = np.zeros(len(w.scenario.robots), dtype=np.int64)
        self._new_chain(np.random.default_rng(0))

    def _new_chain(self, rng: np.random.Generator) -> None:
        """The latency queue at hover, the flight clock at 0, the noise drawn from ``rng``."""
        if self.w.params.airframe.between:
            self.chain = AirframeChain(self.w.params, ArrayKit(rng), len(self._flown))
        self._flown[:] = 0

    def reset(self, rng: np.random.Generator | None = None) -> None:
        """A fresh mission: objects back in their slots, robots at their starts (jittered by ``rng``)."""
        starts = robot_start_positions(self.w.scenario, self.w.world.start_altitude)
        if rng is not None and self.cfg.start_jitter > 0:
            starts = starts + rng.uniform(
                -self.cfg.start_jitter, self.cfg.start_jitter, starts.shape
            )
        reset_world(self.w, starts)
        self.controller.reset()
        self._new_chain(rng if rng is not None else np.random.default_rng(0))
        self.refs = starts.copy()
        self.time = 0.0

    def task_state(self) -> TaskState:
        """The task state read from the world (raises LostObjectError for a fallen object)."""
        return abstract_state(self.w, read_placements(self.w, self.cfg.rest_tolerance))

    # ------------------------------------------------------------------ one step
    def plan(self, actions: Sequence[int]) -> list[Primitive]:
        """Primitives of a joint action's robot actions, one per robot in index order.

        Picks, drops and waits are planned first, in robot index order (the task model's
        rule for who gets which object or slot), then moves, so that a robot flying to a
        table arrives over an object or slot nobody is working on this step; the robots
        flying to one table are planned together (:meth:`PrimitivePlanner.arrivals`).
        """
        names = self.mmdp.robot_action_names()
        view = StepView(read_placements(self.w, self.cfg.rest_tolerance), self.refs.copy())
        out: dict[int, Primitive] = {}
        order = sorted(range(len(actions)), key=lambda i: (names[actions[i]].startswith("move"), i))
        flying: dict[int, list[int]] = {}  # destination table -> robots flying there
        for i in order:
            a = actions[i]
            name, ref = names[a], self.refs[i]
            if name == "pick":
                out[i] = self.planner.pick(i, ref, view)
            elif name == "drop":
                out[i] = self.planner.drop(i, ref, view)
            elif name == "wait":
                out[i] = self.planner.hold("wait")
            else:  # "move" (two tables), "move_<table>" (more; docs/architecture.md section 5)
                here = self.planner.robot_table(i)
                dest = (1 - here) if self.mmdp.n_moves == 1 else int(a)
                if dest == here:
                    out[i] = self.planner.move(i, ref, dest, view)
                else:
                    flying.setdefault(dest, []).append(i)
        for dest, robots in flying.items():
            ends = self.planner.arrivals(robots, self.refs, dest, view)
            for i in robots:
                out[i] = self.planner.move(i, self.refs[i], dest, view, ends[i])
        return [out[i] for i in range(len(actions))]

    def fly(
        self, primitives: Sequence[Primitive], deadline_s: float
    ) -> tuple[list[PrimitiveRunner], list[tuple[int, int]], list[float], list[int]]:
        """Fly primitives concurrently until all are done or the step's time runs out.

        Returns:
            The runners as they ended, the colliding pairs (in order of first contact), the
            times of those collisions and the robots still busy when time ran out.

        Raises:
            RobotCrash: a robot crashed.
        """
        w, fl = self.w, self.cfg.flight
        runners = [
            PrimitiveRunner(prim, self.refs[i], fl, self.dt) for i, prim in enumerate(primitives)
        ]
        homes = self.refs.copy()
        limit = self.time + self.cfg.safety.step_time_limit_s
        collided: list[tuple[int, int]] = []
        when: list[float] = []
        retreat = CollisionResponse(self.cfg.safety.response) is CollisionResponse.retreat
        while not all(r.done for r in runners) and self.time < min(limit, deadline_s):
            state = w.state()
            for i, r in enumerate(runners):
                r.tick(i, state.pos[i], state.vel[i], w.suction)
            refs = np.stack([r.ref for r in runners])
            vels = np.stack([r.ref_vel for r in runners])
            self._control(state, refs, vels)
            self.time += self.dt
            for pair in self.monitor.check(self.time):
                if pair in collided:
                    continue
                collided.append(pair)
                when.append(self.time)
                if retreat:
                    for i in pair:
                        aborted = runners[i]
                        runners[i] = PrimitiveRunner(
                            self.planner.retreat(aborted.ref, homes[i]), aborted.ref, fl, self.dt
                        )
            if self.on_frame is not None:
                self.on_frame(self.time)
        self.refs = np.stack([r.ref for r in runners])
        return runners, collided, when, [i for i, r in enumerate(runners) if not r.done]

    def _control(self, state: QuadState, refs: np.ndarray, vels: np.ndarray) -> None:
        """One control step of the controller on the state it sees, through the chain."""
        w, chain = self.w, self.chain
        if chain is None:
            w.step(self.controller.act(state, refs, vels))
            return
        seen = chain.observed([components(x) for x in state[:4]])
        pos, quat, vel, angvel = (columns(*parts) for parts in seen)
        actions = self.controller.act(QuadState(pos, quat, vel, angvel, state.rpm), refs, vels)
        self._flown += 1
        w.step_rpm(chain.command(w.params.action_to_rpm(np.asarray(actions, float)), self._flown))

    def joint_step(
        self, actions: Sequence[int], index: int = 0, deadline_s: float = np.inf
    ) -> StepRecord:
        """Execute one joint action (robot action indices) and read what it did."""
        before = self.task_state()
        t0 = self.time
        primitives = self.plan(actions)
        _, collided, when, busy = self.fly(primitives, deadline_s)
        after = self.task_state()
        hit = {i for pair in collided for i in pair}
        terminal = bool(self.mmdp.is_terminal(self.mmdp.batch([after]))[0])
        picks = [i for i, prim in enumerate(primitives) if prim.action == "pick" and prim.valid]
        return StepRecord(
            index=index,
            t_start=t0,
            t_end=self.time,
            actions=[prim.action for prim in primitives],
            flags=step_flags(before, after, hit, terminal),
            collisions=collided,
            collision_times=when,
            pick_failures=[i for i in picks if after.hold[i] < 0 and i not in hit],
            invalid=[i for i, prim in enumerate(primitives) if not prim.valid],
            timed_out=busy,
            state=after,
        )

    # ------------------------------------------------------------------ missions
    def run(
        self,
        policy: FlagPolicy,
        table: TransitionTable,
        rng: np.random.Generator | None = None,
        max_steps: int | None = None,
    ) -> MissionResult:
        """Fly one mission with the task policy ``policy`` (state index, packed flags -> joint action).

        Never raises (except KeyboardInterrupt): a crash, a fallen object, a state the
        task model cannot represent or any other error ends the mission as failed, with
        the reason.
        """
        wall0 = time.perf_counter()
        timeline: list[StepRecord] = []
        reason, success = "time limit", False
        try:
            self.reset(rng)
            state, flags = self.task_state(), 0
            while max_steps is None or len(timeline) < max_steps:
                if self.mmdp.is_terminal(self.mmdp.batch([state]))[0]:
                    reason, success = "all objects home", True
                    break
                if self.time >= self.cfg.time_limit_s:
                    break
                try:
                    index = int(table.index_of(self.mmdp.batch([state]))[0])
                except KeyError:
                    reason = f"the world reached a state the task model does not contain: {state}"
                    break
                joint = int(np.asarray(policy(np.array([index]), np.array([flags])))[0])
                step = self.joint_step(
                    self.mmdp.joint_actions[joint], len(timeline), self.cfg.time_limit_s
                )
                timeline.append(step)
                assert step.state is not None  # joint_step reads the state after the step
                state, flags = step.state, int(pack_flags(step.flags))
            else:
                reason = f"step limit ({max_steps})"
        except Exception as err:  # noqa: BLE001 -- the contract: a mission never raises
            reason = f"{type(err).__name__}: {err}"
        return MissionResult(
            success=success,
            reason=reason,
            steps=len(timeline),
            collisions=sum(len(s.collisions) for s in timeline),
            pick_failures=sum(len(s.pick_failures) for s in timeline),
            timed_out=sum(len(s.timed_out) for s in timeline),
            invalid=sum(len(s.invalid) for s in timeline),
            sim_time_s=self.time,
            wall_s=time.perf_counter() - wall0,
            timeline=timeline,
        )
