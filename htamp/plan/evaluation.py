"""Exact evaluation of deterministic policies on the enumerated task MMDP.

A policy fixed, the MMDP becomes a Markov chain; its discounted value solves
``(I - gamma P) v = r`` and its expected steps to completion solve ``(I - P) t = 1`` on
the states that finish with probability 1 (``inf`` elsewhere). Markov policies
(one action per state) are evaluated on the state chain; policies that also read the
paper's flags of the last step, like the DQN, on the chain of (state, flags) pairs
reachable from the start.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from scipy.sparse.linalg import spsolve

from htamp.plan.transition_table import TransitionTable

#: ``act(state_index, packed_flags) -> joint_action``, each a (B,) int array.
FlagPolicy = Callable[[np.ndarray, np.ndarray], np.ndarray]


@dataclass
class PolicyEvaluation:
    """Exact performance of one policy from the scenario's start state."""

    value: float
    """Expected discounted return (infinite horizon, like V*)."""
    expected_steps: float
    """Expected steps until every object is home; ``inf`` if that may never happen."""
    success_probability: float
    """Probability that every object is eventually home."""
    chain_states: int
    """States of the Markov chain that was solved."""


def _records(table: TransitionTable, pairs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Flattened record indices of the given pairs and the position of their pair."""
    lo, hi = table.pair_start[pairs], table.pair_start[pairs + 1]
    owner = np.repeat(np.arange(len(pairs)), hi - lo)
    rec = np.arange(len(owner)) - np.repeat(np.cumsum(hi - lo) - (hi - lo), hi - lo) + lo[owner]
    return rec, owner


def _reach(matrix: sp.csr_matrix, seed: np.ndarray) -> np.ndarray:
    """States that reach ``seed`` along non-zero entries of ``matrix``."""
    hit = seed.copy()
    while True:
        grown = hit | ((matrix @ hit.astype(np.float64)) > 0)
        if (grown == hit).all():
            return hit
        hit = grown


def _solve(chain: sp.csr_matrix, reward: np.ndarray, gamma: float) -> np.ndarray:
    """Discounted values of a chain with per-state expected reward."""
    return np.atleast_1d(
        spsolve((sp.identity(chain.shape[0], format="csc") - gamma * chain).tocsc(), reward)
    )


def _steps(chain: sp.csr_matrix, cost: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Expected steps to absorption and absorption probability per chain state.

    ``cost`` is 1 for a live state and 0 for an absorbed one (which has no successors).
    Both systems are solved only where they are regular: the probability on the states
    that can reach an exit, the steps on those that cannot reach a trap.
    """
    exit_prob = np.where(cost == 0, 1.0, 1.0 - np.asarray(chain.sum(1)).ravel())
    can_finish = _reach(chain, exit_prob > 1e-12)
    sure = ~_reach(chain, ~can_finish)
    steps = np.full(chain.shape[0], np.inf)
    finish = np.zeros(chain.shape[0])
    for out, subset, rhs in ((steps, sure, cost), (finish, can_finish, exit_prob)):
        idx = np.nonzero(subset & (cost > 0))[0]
        out[cost == 0] = rhs[cost == 0] if out is finish else 0.0
        if len(idx):
            system = (sp.identity(len(idx), format="csc") - chain[idx][:, idx]).tocsc()
            out[idx] = np.atleast_1d(spsolve(system, rhs[idx]))
    return steps, finish


def _state_chain(table: TransitionTable, policy: np.ndarray) -> tuple[sp.csr_matrix, np.ndarray]:
    """(S, S) continuation matrix and (S,) expected reward of a Markov policy."""
    pairs = np.arange(table.n_states) * table.n_actions + np.asarray(policy)
    rec, owner = _records(table, pairs)
    reward = np.bincount(
        owner, weights=table.prob[rec] * table.reward[rec], minlength=table.n_states
    )
    keep = ~table.done[rec]
    chain = sp.csr_matrix(
        (table.prob[rec][keep], (owner[keep], table.next_state[rec][keep])),
        shape=(table.n_states, table.n_states),
    )
    return chain, reward


def evaluate_policy(table: TransitionTable, policy: np.ndarray, gamma: float) -> np.ndarray:
    """(S,) exact discounted value of a Markov policy in every state (0 in terminal ones)."""
    return _solve(*_state_chain(table, policy), gamma)


def expected_steps(table: TransitionTable, policy: np.ndarray) -> np.ndarray:
    """(S,) expected steps to completion of a Markov policy; ``inf`` where it may never finish."""
    chain, _ = _state_chain(table, policy)
    return _steps(chain, (~table.terminal).astype(np.float64))[0]


def evaluate_markov_policy(
    table: TransitionTable, policy: np.ndarray, gamma: float
) -> PolicyEvaluation:
    """:class:`PolicyEvaluation` of a Markov policy from the start state."""
    chain, reward = _state_chain(table, policy)
    steps, finish = _steps(chain, (~table.terminal).astype(np.float64))
    s0 = table.initial
    return PolicyEvaluation(
        float(_solve(chain, reward, gamma)[s0]), float(steps[s0]), float(finish[s0]), table.n_states
    )


def evaluate_flag_policy(table: TransitionTable, act: FlagPolicy, gamma: float) -> PolicyEvaluation:
    """Exact :class:`PolicyEvaluation` of a policy of (state, flags of the last step).

    The episode starts in the start state with all flags clear; the chain holds only the
    (state, flags) pairs the policy can reach.
    """
    if table.terminal[table.initial]:
        return PolicyEvaluation(0.0, 0.0, 1.0, 0)
    width = 1 << (4 * table.mmdp.n_robots)  # packed flags of one state
    seen = np.array([table.initial * width], dtype=np.int64)
    frontier, layers = seen, []
    while len(frontier):
        state, flags = frontier // width, frontier % width
        rec, owner = _records(table, state * table.n_actions + act(state, flags))
        nxt = table.next_state[rec] * width + table.flags[rec]
        layers.append((frontier, owner, rec, nxt))
        live = np.unique(nxt[~table.done[rec]])
        frontier = np.setdiff1d(live, seen)
        seen = np.union1d(seen, frontier)
    src_key = np.concatenate([f[o] for f, o, _, _ in layers])
    rec = np.concatenate([r for _, _, r, _ in layers])
    dst_key = np.concatenate([d for _, _, _, d in layers])
    src = np.searchsorted(seen, src_key)
    keep = ~table.done[rec]
    n = len(seen)
    chain = sp.csr_matrix(
        (table.prob[rec][keep], (src[keep], np.searchsorted(seen, dst_key[keep]))), shape=(n, n)
    )
    reward = np.bincount(src, weights=table.prob[rec] * table.reward[rec], minlength=n)
    steps, finish = _steps(chain, np.ones(n))
    start = int(np.searchsorted(seen, table.initial * width))
    return PolicyEvaluation(
        float(_solve(chain, reward, gamma)[start]), float(steps[start]), float(finish[start]), n
    )
