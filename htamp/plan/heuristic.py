"""A hand-written task planner: the baseline a learned one must beat where V* is out of reach.

Each robot in index order, given what the robots before it chose this step:

- holding an object: drop it when standing at its goal table with a free slot, else fly
  to that table (or wait there while the table is full);
- empty-handed: pick when its table still has a misplaced object nobody else claimed
  this step, else fly to the table with the most unclaimed misplaced objects (each
  flying robot claims one, so idle robots spread out), else wait.

With a non-zero collision probability it also avoids the risks of docs/architecture.md
section 5: one pick or drop per table and step (a second robot there waits), no head-on
swap (a robot that would fly to the table another robot is leaving towards its own waits)
and no converging moves (a robot that would fly to a table another one flies to from
elsewhere waits).
With ``p_collision = 0`` waiting only costs steps, so it does not.

Vectorised over a batch of states (loops over robots only); :func:`heuristic_policy`
wraps it as a policy of the enumerated model for the exact comparison with V*.
"""

from __future__ import annotations

import numpy as np

from htamp.plan.evaluation import FlagPolicy
from htamp.plan.mmdp import StateBatch, TaskMMDP
from htamp.plan.transition_table import TransitionTable


def heuristic_actions(
    mmdp: TaskMMDP, batch: StateBatch, avoid_collisions: bool | None = None
) -> np.ndarray:
    """(B,) flat joint actions of the heuristic in B states.

    Args:
        mmdp: the model (tables, goals, capacities; ``probs.p_collision`` decides
            ``avoid_collisions`` when it is None).
        batch: the states.
        avoid_collisions: wait rather than risk a collision.
    """
    if avoid_collisions is None:
        avoid_collisions = mmdp.probs.p_collision > 0.0
    rows, n = batch.loc.shape
    b = np.arange(rows)
    pick, drop, wait = mmdp.n_moves, mmdp.n_moves + 1, mmdp.n_moves + 2
    unclaimed = batch.counts * mmdp._misplaced[None]  # (B, K, C) misplaced objects left to claim
    free = mmdp.capacity[None, :] - batch.counts.sum(2)  # (B, K) free slots
    busy = np.zeros((rows, mmdp.n_tables), dtype=bool)  # a pick or drop happens there this step
    src = np.full((rows, n), -1)  # table each earlier robot leaves (-1: stays)
    dst = np.full((rows, n), -1)
    actions = np.full((rows, n), wait)
    for i in range(n):
        loc, hold = batch.loc[:, i], batch.hold[:, i]
        holding = hold >= 0
        goal = mmdp.goal[hold.clip(0)]
        here = unclaimed[b, loc].sum(1) > 0
        blocked = busy[b, loc] if avoid_collisions else np.zeros(rows, dtype=bool)
        do_drop = holding & (goal == loc) & (free[b, loc] > 0) & ~blocked
        do_pick = ~holding & here & ~blocked
        spread = unclaimed.sum(2)  # (B, K)
        target = np.where(holding, goal, spread.argmax(1))
        do_move = (holding & (goal != loc)) | (~holding & ~here & (spread.max(1) > 0))
        if avoid_collisions:  # someone already flies from `target` to `loc`, or to `target`
            swap = ((src == target[:, None]) & (dst == loc[:, None])).any(1)
            converge = ((dst == target[:, None]) & (src != loc[:, None])).any(1)
            do_move &= ~(swap | converge)
        move = np.where(mmdp.n_tables == 2, 0, target)
        actions[:, i] = np.select([do_drop, do_pick, do_move], [drop, pick, move], wait)
        busy[b, loc] |= do_drop | do_pick
        free[b[do_drop], loc[do_drop]] -= 1
        picked = do_pick & here
        colour = (unclaimed[b, loc] > 0).argmax(1)  # the colour resolve picks first
        unclaimed[b[picked], loc[picked], colour[picked]] -= 1
        fetch = do_move & ~holding  # a robot flying to fetch claims one object there
        first = (unclaimed[b, target] > 0).argmax(1)
        unclaimed[b[fetch], target[fetch], first[fetch]] -= 1
        src[do_move, i], dst[do_move, i] = loc[do_move], target[do_move]
    flat = np.ravel_multi_index(tuple(actions.T), (mmdp.n_robot_actions,) * n)
    return np.asarray(flat, dtype=np.int64)


def heuristic_policy(table: TransitionTable) -> FlagPolicy:
    """The heuristic as a policy of the enumerated model (flags are not read)."""

    def act(state: np.ndarray, flags: np.ndarray) -> np.ndarray:
        return heuristic_actions(table.mmdp, table.states(np.asarray(state)))

    return act
