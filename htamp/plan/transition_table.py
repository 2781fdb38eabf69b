"""The enumerated task MMDP: every reachable state and the full outcome table.

:func:`build_table` explores the states reachable from the scenario's start state
breadth first, resolving every (state, joint action, random outcome) with
:meth:`TaskMMDP.resolve` in large numpy batches, and stores the merged outcomes in a
CSR layout: the outcomes of (state ``s``, joint action ``a``) are the records
``pair_start[s*A + a] : pair_start[s*A + a + 1]``. Value iteration, exact evaluation
and the vectorised environment all read this one table.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp
from tqdm import tqdm

from htamp.plan.mmdp import StateBatch, TaskMMDP, pack_flags

#: Rows (state, joint action) resolved per numpy batch while building; bounds memory.
_CHUNK_ROWS = 4096


@dataclass
class TransitionTable:
    """All reachable states of a :class:`TaskMMDP` and their outcome distributions.

    Terminal states keep one self-loop per joint action (reward 0, ``done``) so every
    (state, action) pair has at least one record.
    """

    mmdp: TaskMMDP
    """The model it enumerates."""
    codes: np.ndarray
    """(S,) sorted state codes; a state's index is its position here."""
    initial: int
    """Index of the scenario's start state."""
    terminal: np.ndarray
    """(S,) bool, the state has every object home."""
    pair_start: np.ndarray
    """(S*A + 1,) CSR offsets of each (state, action) pair's records."""
    next_state: np.ndarray
    """(E,) next state index of each record."""
    prob: np.ndarray
    """(E,) record probability."""
    reward: np.ndarray
    """(E,) shared reward."""
    flags: np.ndarray
    """(E,) per-robot flags packed as bits ``4*robot + flag`` (see :data:`FLAG_NAMES`)."""
    done: np.ndarray
    """(E,) the record ends the episode (next state terminal)."""
    _cum: np.ndarray = field(repr=False, default=None)  # type: ignore[arg-type]  # set in __post_init__

    def __post_init__(self) -> None:
        # A global cumulative distribution: pair p's records span (p, p + 1], so one
        # searchsorted call samples any batch of pairs.
        pair_of = np.repeat(np.arange(len(self.pair_start) - 1), np.diff(self.pair_start))
        seg_cum = np.cumsum(self.prob)
        seg_cum -= np.repeat(
            seg_cum[self.pair_start[:-1]] - self.prob[self.pair_start[:-1]],
            np.diff(self.pair_start),
        )
        self._cum = pair_of + seg_cum
        self._cum[self.pair_start[1:] - 1] = np.arange(
            1, len(self.pair_start)
        )  # exact segment ends

    @property
    def n_states(self) -> int:
        """Reachable states (terminal ones included)."""
        return len(self.codes)

    @property
    def n_actions(self) -> int:
        """Joint actions."""
        return self.mmdp.n_joint_actions

    @property
    def expected_reward(self) -> np.ndarray:
        """(S, A) expected one-step reward."""
        pair_of = np.repeat(np.arange(len(self.pair_start) - 1), np.diff(self.pair_start))
        sums = np.bincount(
            pair_of, weights=self.prob * self.reward, minlength=len(self.pair_start) - 1
        )
        return sums.reshape(self.n_states, self.n_actions)

    def continuation_matrix(self) -> sp.csr_matrix:
        """(S*A, S) probabilities of the non-terminal successors (episode goes on)."""
        pair_of = np.repeat(np.arange(len(self.pair_start) - 1), np.diff(self.pair_start))
        keep = ~self.done
        return sp.csr_matrix(
            (self.prob[keep], (pair_of[keep], self.next_state[keep])),
            shape=(self.n_states * self.n_actions, self.n_states),
        )

    def index_of(self, batch: StateBatch) -> np.ndarray:
        """(B,) table indices of the given states; raises KeyError for unreachable ones."""
        codes = self.mmdp.encode(batch)
        idx = np.searchsorted(self.codes, codes).clip(0, self.n_states - 1)
        if not (self.codes[idx] == codes).all():
            raise KeyError("state not reachable from the scenario's start state")
        return idx

    def states(self, index: np.ndarray | None = None) -> StateBatch:
        """The states with the given indices (all by default)."""
        return self.mmdp.decode(self.codes if index is None else self.codes[index])

    def sample(self, state: np.ndarray, action: np.ndarray, uniform: np.ndarray) -> np.ndarray:
        """Record indices drawn for each (state, action), given uniforms in [0, 1)."""
        pair = np.asarray(state) * self.n_actions + np.asarray(action)
        rec = np.searchsorted(self._cum, pair + uniform, side="right")
        return np.clip(rec, self.pair_start[pair], self.pair_start[pair + 1] - 1)


def build_table(
    mmdp: TaskMMDP, max_states: int = 5_000_000, progress: bool = False
) -> TransitionTable:
    """Enumerate the states reachable from the start state and all their outcomes, layer
    by layer (breadth first); ``progress`` shows the states found and the layer's pairs.

    Raises:
        ValueError: more than ``max_states`` states are reachable.
    """
    start = mmdp.encode(mmdp.batch([mmdp.initial_state]))
    seen = start.copy()
    frontier = start
    parts: list[tuple[np.ndarray, ...]] = []
    bar = tqdm(desc="task states", unit=" states", disable=not progress, dynamic_ncols=True)
    bar.update(len(seen))
    layer = 0
    while len(frontier):
        layer_start = len(parts)
        batch = mmdp.decode(frontier)
        frontier = frontier[~mmdp.is_terminal(batch)]  # terminal states are absorbing
        parts.extend(_outcomes(mmdp, frontier, bar, layer))
        reached = [p[2] for p in parts[layer_start:]]
        new = np.setdiff1d(np.concatenate(reached), seen) if reached else seen[:0]
        seen = np.union1d(seen, new)
        bar.update(len(new))
        layer += 1
        if len(seen) > max_states:
            bar.close()
            raise ValueError(
                f"more than {max_states:,} task states are reachable (task.max_states); "
                "shrink the scenario or raise task.max_states"
            )
        frontier = new
    bar.close()
    return _assemble(mmdp, np.sort(seen), start, parts)


def _outcomes(
    mmdp: TaskMMDP, frontier: np.ndarray, bar: tqdm, layer: int
) -> list[tuple[np.ndarray, ...]]:
    """Every outcome of every joint action in the (non-terminal) ``frontier`` states, in
    chunks: (source code, action, next code, probability, reward, packed flags, terminal)."""
    n_act = mmdp.n_joint_actions
    total = len(frontier) * n_act
    parts: list[tuple[np.ndarray, ...]] = []
    for lo in range(0, total, _CHUNK_ROWS):
        bar.set_postfix_str(f"layer {layer}: {lo:,}/{total:,} state-action pairs")
        pairs = np.arange(lo, min(lo + _CHUNK_ROWS, total))
        src = frontier[pairs // n_act]
        act = mmdp.joint_actions[pairs % n_act]
        rows = mmdp.decode(src)
        row, collide, success, prob = mmdp.realizations(rows, act)
        res = mmdp.resolve(StateBatch(*(a[row] for a in rows)), act[row], collide, success)
        parts.append(
            (
                src[row],
                pairs[row] % n_act,
                mmdp.encode(res.states),
                prob,
                res.reward,
                pack_flags(res.flags),
                res.terminal,
            )
        )
    return parts


def _assemble(
    mmdp: TaskMMDP, codes: np.ndarray, start: np.ndarray, parts: list[tuple[np.ndarray, ...]]
) -> TransitionTable:
    """The table of the sorted state ``codes`` from the outcome ``parts``: terminal states
    loop on themselves, and outcomes that agree on everything but the random bits that
    produced them are merged (their probabilities summed)."""
    n_act = mmdp.n_joint_actions
    terminal = mmdp.is_terminal(mmdp.decode(codes))
    term_idx = np.nonzero(terminal)[0]
    empty = (np.zeros(0, dtype=np.int64),) * 7  # a start state that is already terminal
    cols = [np.concatenate(c) for c in zip(*parts, strict=True)] if parts else empty
    src = np.searchsorted(codes, cols[0]).astype(np.int64)
    nxt = np.searchsorted(codes, cols[2]).astype(np.int64)
    loops = np.repeat(term_idx, n_act)
    act = np.concatenate([cols[1], np.tile(np.arange(n_act), len(term_idx))]).astype(np.int64)
    src, nxt = np.concatenate([src, loops]), np.concatenate([nxt, loops])
    prob = np.concatenate([cols[3], np.ones(len(loops))])
    reward = np.concatenate([cols[4], np.zeros(len(loops))])
    flags = np.concatenate([cols[5], np.zeros(len(loops))]).astype(np.int64)
    pair = src * n_act + act
    order = np.lexsort((flags, reward, nxt, pair))
    pair, nxt, reward, flags, prob = (
        pair[order],
        nxt[order],
        reward[order],
        flags[order],
        prob[order],
    )
    head = np.ones(len(pair), dtype=bool)
    head[1:] = (
        (pair[1:] != pair[:-1])
        | (nxt[1:] != nxt[:-1])
        | (reward[1:] != reward[:-1])
        | (flags[1:] != flags[:-1])
    )
    starts = np.nonzero(head)[0]
    prob = np.add.reduceat(prob, starts)
    pair, nxt, reward, flags = pair[starts], nxt[starts], reward[starts], flags[starts]
    pair_start = np.searchsorted(pair, np.arange(len(codes) * n_act + 1))
    return TransitionTable(
        mmdp,
        codes,
        int(np.searchsorted(codes, start[0])),
        terminal,
        pair_start,
        nxt,
        prob,
        reward,
        flags,
        terminal[nxt],
    )
