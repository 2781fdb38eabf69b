"""The task MMDP of docs/architecture.md section 5: Markov state, joint actions, one-step rules.

State: per robot its table ``loc`` and what it holds ``hold`` (-1 for nothing, else a
colour index, colours in ``goals`` order); per table and colour the number of objects
there. Per robot, actions are ``move`` (two tables) or one ``move_<table>`` per table
(more than two), then ``pick``, ``drop``, ``wait``. A joint action is the tuple of robot
actions, flattened with robot 0 as the most significant digit.

Every rule lives in :meth:`TaskMMDP.resolve`, which maps a batch of (state, joint action,
random outcome bits) to the next state, reward and flags. The exact distribution
(:meth:`TaskMMDP.transition`, the enumerated table in :mod:`htamp.plan.transition_table`)
and every sampler are built on it, so no rule is written twice.
"""

from __future__ import annotations

from dataclasses import dataclass
from itertools import combinations
from typing import NamedTuple

import numpy as np

from htamp.config.scenario import Scenario
from htamp.config.task import TaskRewardConfig, TransitionProbabilities

#: Names of the paper's per-robot flags, in the order of the last axis of ``flags`` arrays.
FLAG_NAMES = ("isCollision", "isPicked", "isDropped", "isFinished")
_COLLISION, _PICKED, _DROPPED, _FINISHED = range(4)


def pack_flags(flags: np.ndarray) -> np.ndarray:
    """(..., n_robots, 4) bool flags -> (...,) int64 with bit ``4 * robot + flag`` set: the
    task tables', the DQN's and the mission's encoding."""
    flags = np.asarray(flags, dtype=bool)
    bits = flags.reshape(*flags.shape[:-2], -1).astype(np.int64)
    return (bits << np.arange(bits.shape[-1])).sum(-1)


def unpack_flags(packed: np.ndarray | int, n_robots: int) -> np.ndarray:
    """Inverse of :func:`pack_flags`: (...,) packed -> (..., n_robots, 4) bool."""
    bits = (np.asarray(packed)[..., None] >> np.arange(4 * n_robots)) & 1
    return bits.reshape(*bits.shape[:-1], n_robots, 4).astype(bool)


# Kinds of robot action; the index layout per robot is [moves..., pick, drop, wait].
_MOVE, _PICK, _DROP, _WAIT = range(4)


@dataclass(frozen=True)
class TaskState:
    """One Markov state, readable: ``hold`` is -1 (nothing) or a colour index."""

    loc: tuple[int, ...]
    """Table index of each robot."""
    hold: tuple[int, ...]
    """Held colour index of each robot, -1 for nothing."""
    counts: tuple[tuple[int, ...], ...]
    """``counts[table][colour]``: objects of that colour standing on that table."""


class StateBatch(NamedTuple):
    """B states as int64 arrays."""

    loc: np.ndarray
    """(B, n) table index per robot."""
    hold: np.ndarray
    """(B, n) held colour per robot, -1 for nothing."""
    counts: np.ndarray
    """(B, K, C) objects per table and colour."""


class StepResult(NamedTuple):
    """What one step did to a batch of B rows."""

    states: StateBatch
    """Next states."""
    reward: np.ndarray
    """(B,) shared reward."""
    terminal: np.ndarray
    """(B,) every object is on its goal table."""
    flags: np.ndarray
    """(B, n, 4) bool, columns :data:`FLAG_NAMES`."""
    collisions: np.ndarray
    """(B,) colliding pairs."""
    invalid: np.ndarray
    """(B,) invalid robot actions."""
    delivered: np.ndarray
    """(B,) objects delivered."""


class Outcome(NamedTuple):
    """One outcome of the exact one-step distribution."""

    prob: float
    """Its probability."""
    state: TaskState
    """Next state."""
    reward: float
    """Shared reward."""
    terminal: bool
    """The step put every object on its goal table."""
    flags: tuple[tuple[bool, bool, bool, bool], ...]
    """Per robot (isCollision, isPicked, isDropped, isFinished)."""


class TaskMMDP:
    """The exact task MMDP of one scenario (docs/architecture.md section 5)."""

    def __init__(
        self,
        scenario: Scenario,
        probs: TransitionProbabilities,
        rewards: TaskRewardConfig | None = None,
    ) -> None:
        self.scenario = scenario
        """The warehouse."""
        self.probs = probs
        """Success and collision probabilities."""
        self.rewards = rewards or TaskRewardConfig()
        """Reward terms."""
        self.n_robots = len(scenario.robots)
        """n."""
        self.n_tables = len(scenario.tables)
        """K."""
        self.n_colors = len(scenario.colors)
        """C."""
        self.capacity = np.array([t.slots for t in scenario.tables], dtype=np.int64)
        """(K,) slots per table."""
        self.goal = np.array([scenario.table_index(scenario.goals[c]) for c in scenario.colors])
        """(C,) goal table of each colour."""
        self.n_moves = 1 if self.n_tables == 2 else self.n_tables
        """Move actions per robot: one with two tables, else one per table."""
        self.n_robot_actions = self.n_moves + 3
        """Actions per robot (paper: 4)."""
        self.n_joint_actions = self.n_robot_actions**self.n_robots
        """Joint actions, the DQN's output size."""
        self.joint_actions = np.array(
            np.unravel_index(
                np.arange(self.n_joint_actions), (self.n_robot_actions,) * self.n_robots
            )
        ).T
        """(J, n) robot actions of each flat joint action."""
        self.pairs = list(combinations(range(self.n_robots), 2))
        """Robot pairs (i < j) that may collide, in the order of collision bits."""
        counts = np.zeros((self.n_tables, self.n_colors), dtype=np.int64)
        for obj in scenario.objects:
            counts[scenario.table_index(obj.table), scenario.colors.index(obj.color)] += 1
        self.totals = counts.sum(0)
        """(C,) objects of each colour."""
        self.initial_state = TaskState(
            loc=tuple(scenario.table_index(r.start_table) for r in scenario.robots),
            hold=(-1,) * self.n_robots,
            counts=tuple(map(tuple, counts.tolist())),
        )
        """The scenario's start state."""
        radices = [self.n_tables] * self.n_robots + [self.n_colors + 1] * self.n_robots
        radices += [int(m) + 1 for m in np.tile(self.totals, self.n_tables)]
        if np.prod([float(r) for r in radices]) >= 2.0**62:
            raise ValueError(
                f"scenario {scenario.name!r} has too many robots, tables or objects "
                "to encode a task state in 64 bits"
            )
        self._mult = np.cumprod([1] + radices[:-1]).astype(np.int64)
        self._radices = np.array(radices, dtype=np.int64)
        self._misplaced = self.goal[None, :] != np.arange(self.n_tables)[:, None]  # (K, C)

    # ------------------------------------------------------------------ naming
    def robot_action_names(self) -> list[str]:
        """Names of one robot's actions, in index order."""
        moves = ["move"] if self.n_tables == 2 else [f"move_{t.name}" for t in self.scenario.tables]
        return moves + ["pick", "drop", "wait"]

    def joint_index(self, actions: tuple[int, ...] | list[int]) -> int:
        """Flat index of a tuple of robot actions."""
        return int(np.ravel_multi_index(tuple(actions), (self.n_robot_actions,) * self.n_robots))

    def joint_name(self, index: int) -> str:
        """``quad_1: pick, quad_2: move`` for a flat joint action."""
        names = self.robot_action_names()
        return ", ".join(
            f"{r.name}: {names[a]}"
            for r, a in zip(self.scenario.robots, self.joint_actions[index], strict=True)
        )

    # ------------------------------------------------------------------ encoding
    def batch(self, states: list[TaskState]) -> StateBatch:
        """Stack readable states into a batch."""
        return StateBatch(
            np.array([s.loc for s in states], dtype=np.int64).reshape(len(states), self.n_robots),
            np.array([s.hold for s in states], dtype=np.int64).reshape(len(states), self.n_robots),
            np.array([s.counts for s in states], dtype=np.int64),
        )

    def state(self, batch: StateBatch, row: int = 0) -> TaskState:
        """Row ``row`` of a batch as a readable state."""
        return TaskState(
            tuple(batch.loc[row].tolist()),
            tuple(batch.hold[row].tolist()),
            tuple(map(tuple, batch.counts[row].tolist())),
        )

    def encode(self, batch: StateBatch) -> np.ndarray:
        """(B,) int64 codes, a mixed-radix number per state."""
        digits = np.concatenate(
            [batch.loc, batch.hold + 1, batch.counts.reshape(len(batch.loc), -1)], axis=1
        )
        return digits @ self._mult

    def decode(self, codes: np.ndarray) -> StateBatch:
        """Inverse of :meth:`encode`."""
        digits = (np.asarray(codes, dtype=np.int64)[:, None] // self._mult) % self._radices
        n = self.n_robots
        return StateBatch(
            digits[:, :n],
            digits[:, n : 2 * n] - 1,
            digits[:, 2 * n :].reshape(-1, self.n_tables, self.n_colors),
        )

    def is_terminal(self, batch: StateBatch) -> np.ndarray:
        """(B,) every object stands on its goal table (so nothing is held)."""
        home = batch.counts[:, self.goal, np.arange(self.n_colors)]
        return (home == self.totals).all(1)

    # ------------------------------------------------------------------ rules
    def _kinds(self, loc: np.ndarray, actions: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Kind of each robot action and its destination table (own table unless moving)."""
        kind = np.where(actions < self.n_moves, _MOVE, actions - self.n_moves + _PICK)
        dest = (1 - loc) if self.n_tables == 2 else actions
        target = np.where(kind == _MOVE, dest, loc)
        return kind, target

    def at_risk(self, batch: StateBatch, actions: np.ndarray) -> np.ndarray:
        """(B, P) pairs that collide with ``p_collision``: head-on moves, converging moves
        (to one table from two others), or both picking/dropping (any mix, valid or not)
        at one table."""
        loc = batch.loc
        kind, target = self._kinds(loc, actions)
        moving = target != loc
        manip = (kind == _PICK) | (kind == _DROP)
        risk = np.zeros((len(loc), len(self.pairs)), dtype=bool)
        for p, (i, j) in enumerate(self.pairs):
            both = moving[:, i] & moving[:, j]
            head_on = both & (target[:, i] == loc[:, j]) & (target[:, j] == loc[:, i])
            converging = both & (target[:, i] == target[:, j]) & (loc[:, i] != loc[:, j])
            same_table = manip[:, i] & manip[:, j] & (loc[:, i] == loc[:, j])
            risk[:, p] = head_on | converging | same_table
        return risk

    def success_probability(self, batch: StateBatch, actions: np.ndarray) -> np.ndarray:
        """(B, n) probability that each robot's action succeeds if attempted (1 for waits)."""
        kind, target = self._kinds(batch.loc, actions)
        p = np.ones(actions.shape)
        p[kind == _PICK] = self.probs.p_pick
        p[kind == _DROP] = self.probs.p_drop
        p[target != batch.loc] = self.probs.p_move
        return p

    def resolve(
        self, batch: StateBatch, actions: np.ndarray, collide: np.ndarray, success: np.ndarray
    ) -> StepResult:
        """Apply one step to B rows: collision -> pick -> drop -> move -> invalid.

        Args:
            batch: start states.
            actions: (B, n) robot action indices.
            collide: (B, P) drawn collision bit per pair; only pairs at risk can collide.
            success: (B, n) drawn success bit per robot, read if its action is attempted.
        """
        rows, n = actions.shape
        b = np.arange(rows)
        kind, target = self._kinds(batch.loc, actions)
        hold, counts = batch.hold.copy(), batch.counts.copy()
        hit = self.at_risk(batch, actions) & collide
        flags = np.zeros((rows, n, 4), dtype=bool)
        for p, (i, j) in enumerate(self.pairs):
            flags[:, i, _COLLISION] |= hit[:, p]
            flags[:, j, _COLLISION] |= hit[:, p]
        free = ~flags[:, :, _COLLISION]
        invalid = np.zeros(rows, dtype=np.int64)
        delivered = np.zeros(rows, dtype=np.int64)
        start_total = counts.sum(2)  # drop capacity counts the start of the step
        dropped_here = np.zeros_like(start_total)
        for i in range(n):  # picks in robot index order against the shrinking table
            t = batch.loc[:, i]
            avail = (counts[b, t] > 0) & self._misplaced[t]
            color = avail.argmax(1)
            doing = (kind[:, i] == _PICK) & free[:, i]
            valid = doing & (hold[:, i] < 0) & avail.any(1)
            invalid += doing & ~valid
            ok = valid & success[:, i]
            counts[b[ok], t[ok], color[ok]] -= 1
            hold[ok, i] = color[ok]
            flags[ok, i, _PICKED] = True
        for i in range(n):  # drops in robot index order, lower-index drops fill slots first
            t = batch.loc[:, i]
            doing = (kind[:, i] == _DROP) & free[:, i]
            valid = (
                doing
                & (hold[:, i] >= 0)
                & (start_total[b, t] + dropped_here[b, t] < self.capacity[t])
            )
            invalid += doing & ~valid
            ok = valid & success[:, i]
            color = hold[ok, i]
            counts[b[ok], t[ok], color] += 1
            dropped_here[b[ok], t[ok]] += 1
            delivered[ok] += self.goal[color] == t[ok]
            hold[ok, i] = -1
            flags[ok, i, _DROPPED] = True
        moved = (target != batch.loc) & free & success
        nxt = StateBatch(np.where(moved, target, batch.loc), hold, counts)
        terminal = self.is_terminal(nxt)
        flags[:, :, _FINISHED] = terminal[:, None]
        collisions = hit.sum(1)
        r = self.rewards
        reward = (
            r.step
            + r.delivery * delivered
            + r.collision * collisions
            + r.invalid * invalid
            + r.finish * terminal
        )
        return StepResult(
            nxt, reward.astype(np.float64), terminal, flags, collisions, invalid, delivered
        )

    # ------------------------------------------------------------------ distributions
    def realizations(
        self, batch: StateBatch, actions: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Every random outcome of each row with non-zero probability.

        Returns ``(row, collide, success, prob)``: for each realization the row it
        belongs to, its (·, P) collision bits, (·, n) success bits and its probability;
        the probabilities of one row sum to 1.
        """
        n_bits = len(self.pairs) + self.n_robots
        bits = ((np.arange(2**n_bits)[:, None] >> np.arange(n_bits)) & 1).astype(bool)  # (R, bits)
        p_one = np.concatenate(
            [
                self.at_risk(batch, actions) * self.probs.p_collision,
                self.success_probability(batch, actions),
            ],
            axis=1,
        )  # (B, bits)
        prob = np.where(bits[None], p_one[:, None, :], 1.0 - p_one[:, None, :]).prod(2)  # (B, R)
        row, real = np.nonzero(prob > 0.0)
        chosen = bits[real]
        return row, chosen[:, : len(self.pairs)], chosen[:, len(self.pairs) :], prob[row, real]

    def transition(self, state: TaskState, joint_action: int | tuple[int, ...]) -> list[Outcome]:
        """The exact distribution of one step, identical outcomes merged, likeliest first.

        A terminal state is absorbing: it stays put with reward 0.
        """
        index = (
            joint_action
            if isinstance(joint_action, int | np.integer)
            else self.joint_index(joint_action)
        )
        start = self.batch([state])
        if self.is_terminal(start)[0]:
            return [Outcome(1.0, state, 0.0, True, ((False,) * 4,) * self.n_robots)]
        row, collide, success, prob = self.realizations(start, self.joint_actions[[index]])
        rows = StateBatch(*(a[row] for a in start))
        res = self.resolve(rows, self.joint_actions[[index] * len(row)], collide, success)
        merged: dict[tuple, float] = {}
        for k in range(len(row)):
            key = (
                self.state(res.states, k),
                float(res.reward[k]),
                bool(res.terminal[k]),
                tuple(tuple(bool(f) for f in fl) for fl in res.flags[k]),
            )
            merged[key] = merged.get(key, 0.0) + float(prob[k])
        return sorted((Outcome(p, *key) for key, p in merged.items()), key=lambda o: -o.prob)
