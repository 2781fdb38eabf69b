"""n-step transitions from N parallel environments, for off-policy TD targets.

A transition of age k (k <= n steps before the bootstrap state) carries the discounted
reward sum ``R = r_t + gamma r_{t+1} + ... + gamma^(k-1) r_{t+k-1}``, the state
``s_{t+k}`` and the bootstrap factor ``discount = gamma^k``; the target is
``R + discount * (1 - terminal) * Q'(s_{t+k}, pi'(s_{t+k}))``. An episode's last
``< n`` steps are flushed with shorter sums when it ends (crash or time limit), so no
transition crosses a reset. With ``n = 1`` this is the ordinary one-step transition.
"""

from __future__ import annotations

import torch


class NStepAccumulator:
    """Per-environment windows of the last ``n`` steps; :meth:`push` returns what is due."""

    def __init__(
        self,
        n: int,
        gamma: float,
        num_envs: int,
        obs_dim: int,
        action_dim: int,
        device: str | torch.device = "cpu",
    ) -> None:
        """Empty windows for ``num_envs`` environments, on ``device``."""
        if n < 1:
            raise ValueError(f"n-step returns need n >= 1, got {n}")
        self.n = n
        """Longest sum."""
        self.gamma = gamma
        """Discount."""
        self._obs = torch.zeros(n, num_envs, obs_dim, device=device)
        self._action = torch.zeros(n, num_envs, action_dim, device=device)
        self._reward = torch.zeros(n, num_envs, device=device)
        # valid steps in each window
        self._count = torch.zeros(num_envs, dtype=torch.long, device=device)
        self._t = 0

    def push(
        self,
        obs: torch.Tensor,
        action: torch.Tensor,
        reward: torch.Tensor,
        next_obs: torch.Tensor,
        terminal: torch.Tensor,
        done: torch.Tensor,
    ) -> dict[str, torch.Tensor]:
        """Add one step of every environment; return the transitions now complete.

        Args:
            obs, action, reward: (N, obs_dim), (N, action_dim), (N,) of this step.
            next_obs: (N, obs_dim) the state the step reached (before any reset).
            terminal: (N,) bool, the episode truly ended (no bootstrap).
            done: (N,) bool, the episode ended for any reason (window flushed).

        Returns:
            ``obs``, ``action``, ``reward``, ``next_obs``, ``terminal`` (float) and
            ``discount``, each with a leading dimension of the transitions emitted.
        """
        n, slot = self.n, self._t % self.n
        self._obs[slot], self._action[slot], self._reward[slot] = obs, action, reward
        self._count = (self._count + 1).clamp(max=n)
        self._t += 1
        parts: dict[str, list[torch.Tensor]] = {
            k: [] for k in ("obs", "action", "reward", "next_obs", "terminal", "discount")
        }
        ret = torch.zeros_like(reward)
        for age in range(n):  # age 0 = this step; its return grows backwards in time
            s = (slot - age) % n
            ret = self._reward[s] + self.gamma * ret  # age 0: s is this step's slot, ret = reward
            due = (age < self._count) & (done | (age == n - 1))
            if not due.any():
                continue
            parts["obs"].append(self._obs[s][due])
            parts["action"].append(self._action[s][due])
            parts["reward"].append(ret[due])
            parts["next_obs"].append(next_obs[due])
            parts["terminal"].append(terminal[due].float())
            parts["discount"].append(
                torch.full((int(due.sum()),), self.gamma ** (age + 1), device=ret.device)
            )
        full = self._count == n
        self._count[full] = n - 1
        self._count[done] = 0
        return {k: torch.cat(v) for k, v in parts.items()} if parts["obs"] else {}

    def state_dict(self) -> dict:
        """The open windows, for checkpoints."""
        return {
            "obs": self._obs.clone(),
            "action": self._action.clone(),
            "reward": self._reward.clone(),
            "count": self._count.clone(),
            "t": self._t,
        }

    def load_state_dict(self, state: dict) -> None:
        """Restore :meth:`state_dict` (same n and sizes)."""
        self._obs.copy_(state["obs"])
        self._action.copy_(state["action"])
        self._reward.copy_(state["reward"])
        self._count.copy_(state["count"])
        self._t = int(state["t"])
