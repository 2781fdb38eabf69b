"""Typed configs of the task level: the DQN, the task MMDP and its uncertainty.

These dataclasses are the schema of the ``task`` and ``uncertainty`` config groups
(registered in Hydra's ConfigStore by :mod:`htamp.config.store`), so they only use
OmegaConf-friendly field types. Library code takes instances of them; the CLI turns a
composed ``DictConfig`` into one with ``OmegaConf.to_object``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import Enum

from htamp.config.checks import require


class LossKind(str, Enum):
    """TD loss of the DQN."""

    huber = "huber"
    mse = "mse"


class QHead(str, Enum):
    """How the DQN's outputs make the Q-value of a joint action."""

    joint = "joint"
    """One output per joint action (the paper): n robots with A actions each need A^n."""
    factored = "factored"
    """One head of A outputs per robot, Q(s, a) = sum_i Q_i(s, a_i) (value decomposition,
    Sunehag et al. 2018): n * A outputs, greedy per robot; it cannot price a pair of
    actions apart from its parts (a collision risk is learnt as each robot's share)."""


@dataclass
class DQNConfig:
    """The paper's DQN (section IV-C): three ReLU layers of 16, one Q-value per joint action.

    Defaults are tuned so that the greedy policy reaches V* on both paper settings with
    and without uncertainty in seconds on a 2-core CPU (see ``bench/bench_task.py``).
    """

    hidden_sizes: list[int] = field(default_factory=lambda: [16, 16, 16])
    """Widths of the hidden ReLU layers (paper: 16, 16, 16)."""
    learning_rate: float = 2e-3
    """Adam step size at the start."""
    learning_rate_end: float = 1e-4
    """Adam step size at the end; it falls linearly over the run (steadies the final greedy policy)."""
    gamma: float = 0.99
    """Discount of the TD target; must equal ``task.gamma`` for the comparison with V*."""
    batch_size: int = 256
    """Transitions per gradient step."""
    buffer_size: int = 50_000
    """Replay capacity in transitions (oldest overwritten first)."""
    learning_starts: int = 2_000
    """Environment steps collected before the first gradient step."""
    target_update_period: int = 200
    """Gradient steps between target-network updates."""
    tau: float = 1.0
    """Target update weight: 1 copies the online network, < 1 is a Polyak average."""
    epsilon_start: float = 1.0
    """Exploration rate at the first step."""
    epsilon_end: float = 0.05
    """Exploration rate after the decay."""
    epsilon_decay_steps: int = 50_000
    """Environment steps over which epsilon falls linearly from start to end."""
    guided_exploration: float = 0.0
    """Share of the exploratory actions taken from the heuristic planner
    (:mod:`htamp.plan.heuristic`) instead of uniformly at random (0: the paper's epsilon-greedy)."""
    checks: int = 0
    """Held-out simulated checks of the greedy network over the second half of the run
    (``eval_episodes // 4`` episodes each, their own seed); the best one is kept. 0: the
    final network."""
    scale_to_model: bool = True
    """Derive the budget, exploration, width and target period from the model's size
    (:func:`htamp.plan.size.dqn_for_model`); the values here are then those of the
    paper's size (2 robots, 2 tables, 6 objects), which keeps them as they are."""
    double_dqn: bool = True
    """Select the next action with the online network and value it with the target (Double DQN)."""
    loss: LossKind = LossKind.huber
    """TD loss: Huber (smooth L1) or mean squared error."""
    head: QHead = QHead.joint
    """Output layer: one Q-value per joint action, or one head per robot summed."""
    total_env_steps: int = 150_000
    """Environment transitions collected in all, over all parallel envs."""
    num_envs: int = 32
    """Environments stepped in parallel."""
    train_frequency: int = 1
    """Vector steps between training phases."""
    gradient_steps: int = 4
    """Gradient steps per training phase."""
    reward_scale: float = 0.01
    """Rewards are multiplied by this before learning (Q in scaled units; greedy policy unchanged)."""
    max_grad_norm: float = 0.0
    """Gradient-norm clip per step; <= 0 disables it (off: scaled TD errors never reached 10, and it costs time)."""
    log_interval: int = 2_000
    """Environment steps between two reports of the mean episode return."""
    device: str = "cpu"
    """Torch device of the networks and the replay buffer."""

    def __post_init__(self) -> None:
        require(
            "task.dqn",
            self,
            ">= 1",
            "batch_size",
            "buffer_size",
            "target_update_period",
            "total_env_steps",
            "num_envs",
            "train_frequency",
            "log_interval",
        )
        if not self.hidden_sizes or min(self.hidden_sizes) < 1:
            raise ValueError(
                f"task.dqn.hidden_sizes must be a non-empty list of positive widths, got {self.hidden_sizes}"
            )
        require("task.dqn", self, "in (0, 1]", "tau")
        require("task.dqn", self, "in [0, 1)", "gamma")
        for name in ("epsilon_start", "epsilon_end", "guided_exploration"):
            _check_probability(f"task.dqn.{name}", getattr(self, name))


@dataclass
class TaskRewardConfig:
    """The shared reward of the task MMDP (docs/architecture.md section 5); defaults are the
    normative values."""

    step: float = -1.0
    """Every step."""
    delivery: float = 10.0
    """Each object dropped on its goal table."""
    collision: float = -20.0
    """Each colliding pair of robots."""
    invalid: float = -2.0
    """Each invalid robot action (pick with nothing to pick, drop with nothing held or no slot)."""
    finish: float = 100.0
    """The step that puts every object on its goal table (terminal)."""


class TaskModelKind(str, Enum):
    """How the task stage reads the MMDP."""

    auto = "auto"
    exact = "exact"
    sampled = "sampled"


@dataclass
class TaskConfig:
    """Task planning (paper section V-C): the MMDP, its exact solution and the DQN."""

    dqn: DQNConfig = field(default_factory=DQNConfig)
    """The learner."""
    rewards: TaskRewardConfig = field(default_factory=TaskRewardConfig)
    """Reward terms of the MMDP."""
    horizon: int = 60
    """Steps after which training and evaluation episodes are truncated."""
    gamma: float = 0.99
    """Discount of the MMDP (value iteration, exact evaluation, logged returns)."""
    eval_episodes: int = 1000
    """Simulated greedy episodes for ``task/dqn/success_rate``."""
    observe_flags: bool = True
    """Append the paper's per-robot flags of the last step to the DQN's observation."""
    vi_tolerance: float = 1e-8
    """Value iteration stops when no state value changes by more than this."""
    vi_max_iterations: int = 100_000
    """Value iteration gives up (with an error) after this many sweeps."""
    max_states: int = 5_000_000
    """Largest task model enumerated: the scenario's bound on reachable states
    (:func:`htamp.plan.size.model_size`) is checked against it before any work, and the
    enumeration stops when more states than this are reached."""
    model: TaskModelKind = TaskModelKind.auto
    """``exact``: enumerate the model (V*, exact evaluation; refused above ``max_states``);
    ``sampled``: train and evaluate on the sampled simulator, against the heuristic
    planner, without enumerating; ``auto``: exact when the state bound is at most
    ``max_states``, else sampled."""

    def __post_init__(self) -> None:
        require("task", self, ">= 1", "horizon", "eval_episodes", "max_states")
        require("task", self, "in [0, 1)", "gamma")
        require("task", self, "positive", "vi_tolerance")


class UncertaintyKind(str, Enum):
    """Where the task-level success probabilities come from."""

    none = "none"
    fixed = "fixed"
    measured = "measured"


@dataclass(frozen=True)
class TransitionProbabilities:
    """Effective probabilities used by the task MMDP."""

    p_pick: float
    """A valid pick succeeds."""
    p_drop: float
    """A valid drop succeeds."""
    p_move: float
    """A move to another table succeeds."""
    p_collision: float
    """A pair of robots at risk (head-on move, pick/drop at one table) collides."""

    def __post_init__(self) -> None:
        for name in ("p_pick", "p_drop", "p_move", "p_collision"):
            _check_probability(f"uncertainty.{name}", getattr(self, name))


class MeasuredUncertaintyUnavailable(NotImplementedError):
    """``uncertainty=measured`` was asked for without PyBullet estimates."""


@dataclass
class UncertaintyConfig:
    """Task-level success probabilities (docs/architecture.md section 5, ``uncertainty`` group)."""

    kind: UncertaintyKind = UncertaintyKind.none
    """``none``: all succeed, no collisions; ``fixed``: the fields below; ``measured``: PyBullet estimates."""
    p_pick: float = 0.9
    """Success probability of a valid pick (``fixed``)."""
    p_drop: float = 0.95
    """Success probability of a valid drop (``fixed``)."""
    p_move: float = 0.95
    """Success probability of a move to another table (``fixed``)."""
    p_collision: float = 0.3
    """Collision probability of a pair of robots at risk (``fixed``)."""

    def __post_init__(self) -> None:
        for name in ("p_pick", "p_drop", "p_move", "p_collision"):
            _check_probability(f"uncertainty.{name}", getattr(self, name))

    def effective(self, measured: TransitionProbabilities | None = None) -> TransitionProbabilities:
        """The probabilities the MMDP uses for this ``kind``.

        Args:
            measured: estimates from flying the motion policy in PyBullet; only read
                (and then required) when ``kind`` is ``measured``.

        Raises:
            MeasuredUncertaintyUnavailable: ``kind`` is ``measured`` and no estimate was given.
            ValueError: a probability lies outside [0, 1].
        """
        kind = UncertaintyKind(self.kind)
        if kind is UncertaintyKind.none:
            return CERTAIN
        if kind is UncertaintyKind.fixed:
            return TransitionProbabilities(self.p_pick, self.p_drop, self.p_move, self.p_collision)
        if measured is None:
            raise MeasuredUncertaintyUnavailable(
                "uncertainty=measured needs PyBullet estimates of the pick, drop, move and "
                "collision probabilities (the uncertainty stage measures them before the task "
                "stage); pass them as `measured=`"
            )
        return measured


def _check_probability(name: str, value: float) -> None:
    """Raise a ValueError naming ``name`` unless ``value`` is a probability."""
    if isinstance(value, bool) or not isinstance(value, int | float) or not 0.0 <= value <= 1.0:
        raise ValueError(f"{name} must be a probability in [0, 1], got {value!r}")


CERTAIN = TransitionProbabilities(1.0, 1.0, 1.0, 0.0)
"""Every action succeeds and nothing collides (``uncertainty=none``)."""
