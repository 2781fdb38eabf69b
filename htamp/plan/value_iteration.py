"""Exact value iteration on the enumerated task MMDP: V*, Q* and an optimal policy."""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from htamp.plan.transition_table import TransitionTable

#: Q-values this close to the best count as ties; ties go to the lowest joint action.
TIE_TOLERANCE = 1e-9


@dataclass
class ValueIterationResult:
    """The solution of the discounted task MMDP."""

    values: np.ndarray
    """(S,) V*; 0 in terminal states."""
    q_values: np.ndarray
    """(S, A) Q*."""
    policy: np.ndarray
    """(S,) an optimal joint action per state (lowest index among ties)."""
    iterations: int
    """Bellman sweeps done."""
    residual: float
    """Largest value change of the last sweep."""
    seconds: float
    """Wall time of the sweeps."""

    def start_value(self, table: TransitionTable) -> float:
        """V*(s0), the optimum from the scenario's start state."""
        return float(self.values[table.initial])


def greedy(q_values: np.ndarray) -> np.ndarray:
    """(S,) argmax of each row, ties (within :data:`TIE_TOLERANCE`) to the lowest index."""
    best = q_values.max(1, keepdims=True)
    return np.argmax(q_values >= best - TIE_TOLERANCE * np.maximum(1.0, np.abs(best)), axis=1)


def value_iteration(
    table: TransitionTable, gamma: float, tolerance: float = 1e-8, max_iterations: int = 100_000
) -> ValueIterationResult:
    """Iterate the Bellman optimality operator until no value moves more than ``tolerance``.

    Raises:
        RuntimeError: no convergence within ``max_iterations`` sweeps.
    """
    t0 = time.perf_counter()
    reward = table.expected_reward.ravel()
    discounted = (gamma * table.continuation_matrix()).tocsr()
    values = np.zeros(table.n_states)
    residual, sweeps = np.inf, 0
    while residual > tolerance and sweeps < max_iterations:
        new = (reward + discounted @ values).reshape(table.n_states, table.n_actions).max(1)
        residual = float(np.abs(new - values).max())
        values, sweeps = new, sweeps + 1
    if residual > tolerance:
        raise RuntimeError(
            f"value iteration did not converge in {max_iterations} sweeps "
            f"(last change {residual:.3g}); raise task.vi_max_iterations or task.vi_tolerance"
        )
    q = (reward + discounted @ values).reshape(table.n_states, table.n_actions)
    return ValueIterationResult(values, q, greedy(q), sweeps, residual, time.perf_counter() - t0)
