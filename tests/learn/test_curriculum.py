"""Curriculum promotion: threshold vs budget, metric direction, weights carried over."""

from __future__ import annotations

import dataclasses

import pytest
import torch

from htamp.config.curriculum import CurriculumConfig, CurriculumStage, PromotionMetric
from htamp.config.off_policy import OffPolicyConfig
from htamp.learn.actor_critic import ActorCritic
from htamp.learn.callback import CurriculumCallback
from htamp.learn.off_policy import OffPolicyLearner
from htamp.motion.curriculum import promoted, run_curriculum, stage_metric
from tests.learn.toy_vec_env import PointMassVecEnv


class Told(CurriculumCallback):
    """A curriculum callback handing metrics and stage ends to the functions given."""

    def __init__(self, on_metrics=None, on_stage_end=None) -> None:
        self.metrics, self.stage_end = on_metrics, on_stage_end

    def on_metrics(self, metrics, step) -> None:
        if self.metrics is not None:
            self.metrics(metrics, step)

    def on_stage_end(self, outcome) -> None:
        if self.stage_end is not None:
            self.stage_end(outcome)


def _learner() -> OffPolicyLearner:
    cfg = OffPolicyConfig(batch_size=32, learning_starts=256, updates_per_step=1)
    # The toy env has a 2-D state and one action; the policy file format does not care.
    return OffPolicyLearner(ActorCritic(2, 1, [8], [8], cfg))


def _stage(
    name: str, threshold: float, budget: int, metric: PromotionMetric | None = None
) -> CurriculumStage:
    env = "htamp/QuadHover-v0" if name == "hover" else "htamp/QuadTrack-v0"
    return CurriculumStage(name, env, threshold, budget, metric, check_every=12)


def test_metric_direction_and_defaults() -> None:
    assert stage_metric(_stage("hover", 0.9, 10)) is PromotionMetric.success_rate
    assert stage_metric(_stage("track", 0.15, 10)) is PromotionMetric.rmse_m
    assert (
        stage_metric(_stage("track", 0.9, 10, PromotionMetric.success_rate))
        is PromotionMetric.success_rate
    )
    assert promoted(PromotionMetric.success_rate, 0.95, 0.95) and not promoted(
        PromotionMetric.success_rate, 0.9, 0.95
    )
    assert promoted(PromotionMetric.rmse_m, 0.1, 0.15) and not promoted(
        PromotionMetric.rmse_m, 0.2, 0.15
    )
    assert not promoted(PromotionMetric.rmse_m, float("nan"), 0.15)


def test_threshold_then_budget_and_weights_carry_over() -> None:
    torch.manual_seed(0)
    learner = _learner()
    envs, scores, snapshots = [], {"hover": iter([0.5, 0.97]), "track": iter([0.5, 0.3])}, []

    def make_env(stage):
        envs.append(stage.name)
        return PointMassVecEnv(num_envs=16, horizon=10, seed=len(envs))

    def score(stage, policy):
        # hover passes at its second check; track never passes (RMSE 0.5, 0.3, then 1 m > 0.15 m)
        snapshots.append((stage.name, [p.clone() for p in policy.actor.parameters()]))
        return next(scores[stage.name], 1.0)

    stages = [_stage("hover", 0.95, 10_000), _stage("track", 0.15, 48)]
    logged: list[tuple[str, int]] = []
    out = run_curriculum(
        stages,
        learner,
        make_env,
        score,
        callback=Told(on_metrics=lambda m, step: logged.append((next(iter(m)), step))),
    )
    assert envs == ["hover", "track"]
    hover, track = out
    assert (hover.promoted_by, hover.passed, hover.score) == ("threshold", True, 0.97)
    assert [s for _, s in hover.checks] == [0.5, 0.97] and len(hover.train.episode_returns) < 10_000
    assert (track.promoted_by, track.passed) == ("budget", False)
    assert (
        len(track.train.episode_returns) >= 48 and track.score == 1.0
    )  # a final check at the budget
    assert [s for _, s in track.checks][:2] == [0.5, 0.3] and track.best_score == 0.3  # best kept
    # track starts from the weights hover ended with (its first check comes before its first
    # update: a fresh buffer is still filling), then trains them further
    hover_end = list(hover.policy.actor.parameters())
    first_track = next(p for name, p in snapshots if name == "track")
    assert all(torch.equal(a, b) for a, b in zip(first_track, hover_end, strict=True))
    assert not all(
        torch.equal(a, b) for a, b in zip(learner.agent.actor.parameters(), hover_end, strict=True)
    )
    assert track.policy.meta["episodes"] == track.checks[1][0]  # the snapshot of the best check
    assert learner.agent.updates == hover.train.updates + track.train.updates
    names = {name for name, _ in logged}
    assert names == {"hover/train/episode_return", "track/train/episode_return"}
    assert min(s for n, s in logged if n.startswith("track")) == 0  # each stage counts from 0


def test_a_stage_whose_every_check_fails_hands_on_its_predecessors_policy() -> None:
    torch.manual_seed(0)
    learner = _learner()

    def make_env(stage):
        return PointMassVecEnv(num_envs=16, horizon=10, seed=1)

    def score(stage, policy):  # hover passes at once; every track check is inf (floor lost)
        return 0.97 if stage.name == "hover" else float("inf")

    stages = [_stage("hover", 0.95, 10_000), _stage("track", 0.15, 48)]
    hover, track = run_curriculum(stages, learner, make_env, score)
    assert len(track.checks) >= 2 and all(s == float("inf") for _, s in track.checks)
    assert track.best_score == float("inf") and not track.passed
    assert track.policy is hover.policy  # not the first failed check's snapshot
    assert not all(  # the learner itself trained on
        torch.equal(a, b)
        for a, b in zip(
            learner.agent.actor.parameters(), hover.policy.actor.parameters(), strict=True
        )
    )


def test_budgets_replace_stage_budgets_by_name() -> None:
    cfg = CurriculumConfig(
        [_stage("hover", 0.95, 1000), _stage("track", 0.15, 1100)], {"hover": 5, "other": 9}
    )
    assert [s.max_episodes for s in cfg.resolved_stages()] == [5, 1100]
    with pytest.raises(ValueError, match="unique"):
        CurriculumConfig([_stage("hover", 0.9, 1), _stage("hover", 0.9, 1)])


class _Kill(Exception):
    """Stands in for the process dying: raised by the checkpointer after some saves."""


class _MemoryCheckpointer:
    """Keeps every saved state (deep-copied through torch's own serialisation)."""

    def __init__(self, kill_after: int | None = None) -> None:
        self.states: list[dict] = []
        self.kill_after = kill_after

    def due(self) -> bool:
        return True

    def save(self, state: dict) -> None:
        import io

        buf = io.BytesIO()
        torch.save(state, buf)
        buf.seek(0)
        self.states.append(torch.load(buf, weights_only=True))  # what a resume file holds
        if self.kill_after is not None and len(self.states) >= self.kill_after:
            raise _Kill


def test_resume_continues_the_stage_it_was_killed_in() -> None:
    stages = [_stage("hover", 0.95, 48), _stage("track", 0.15, 96)]
    scores = {"hover": 0.97, "track": 1.0}  # hover passes at its first check; track never

    def make_env(stage):
        return PointMassVecEnv(num_envs=16, horizon=10, seed=3)

    def run(learner, checkpointer, resume=None):
        return run_curriculum(
            stages,
            learner,
            make_env,
            lambda stage, policy: scores[stage.name],
            checkpointer=checkpointer,
            resume=resume,
        )

    torch.manual_seed(0)
    killed = _MemoryCheckpointer(kill_after=40)
    with pytest.raises(_Kill):
        run(_learner(), killed)
    saved = killed.states[-1]
    assert len(saved["completed"]) == 1 and saved["current"] is not None  # died inside track
    done_before = len(saved["current"]["loop"]["result"]["episode_returns"])
    assert 0 < done_before < 96

    learner = _learner()  # a fresh process: other initial weights
    resumed = _MemoryCheckpointer()
    hover, track = run(learner, resumed, resume=saved)
    assert hover.checks == [tuple(c) for c in saved["completed"][0]["checks"]]  # not retrained
    returns = track.train.episode_returns
    assert returns[:done_before] == saved["current"]["loop"]["result"]["episode_returns"]
    assert 96 <= len(returns) < 96 + 16  # the budget counts the episodes before the kill
    assert track.train.updates > saved["current"]["loop"]["result"]["updates"]
    # the learner, its optimisers' counters and the replay buffer came back: the first step
    # after the resume makes one more update (no refill of an empty buffer first)
    assert resumed.states[0]["learner"]["updates"] == saved["learner"]["updates"] + 1
    assert resumed.states[0]["current"]["loop"]["buffer"]["size"] > 256
    assert resumed.states[-1]["current"] is None and len(resumed.states[-1]["completed"]) == 2


def _equal(a, b) -> bool:
    """Nested dicts/lists of tensors and plain values, equal bit for bit (wall-clock times
    aside)."""
    if isinstance(a, dict):
        return a.keys() == b.keys() and all(_equal(a[k], b[k]) for k in a if k != "wall_s")
    if isinstance(a, list | tuple):
        return len(a) == len(b) and all(_equal(x, y) for x, y in zip(a, b, strict=True))
    if isinstance(a, torch.Tensor):
        return torch.equal(a, b)
    return a == b


def _off_policy_learner():
    from htamp.config.off_policy import NoiseKind

    cfg = OffPolicyConfig(
        batch_size=32, learning_starts=64, updates_per_step=1, noise=NoiseKind.ou, n_step=3
    )
    return OffPolicyLearner(ActorCritic(12, 4, [16], [16], cfg))


def _apg_learner():
    from htamp.config.learners import APGConfig
    from htamp.learn.apg import APGLearner

    cfg = APGConfig(horizon=4, critic_batch=16, noise_sigma=0.05)
    return APGLearner(cfg, 12, [16], [16], [1.0] * 12, 1.0)


@pytest.mark.slow
@pytest.mark.parametrize("make_learner", [_off_policy_learner, _apg_learner], ids=["ddpg", "apg"])
def test_resume_takes_the_steps_the_uninterrupted_run_takes(make_learner) -> None:
    """On the real batched env (torch physics, payloads redrawn, a rehearsal part and two
    target speeds, so three envs joined), DDPG with n-step windows and OU noise, and
    analytic policy gradients through the simulator: a run killed inside its second
    stage and resumed from its last checkpoint ends with the same weights, optimisers
    and episode returns as the run that was never killed."""
    import dataclasses

    from htamp.config.motion import MotionConfig
    from htamp.config.motion_env import MotionEnvConfig
    from htamp.config.robot import RobotConfig
    from htamp.config.sim import SimConfig
    from htamp.motion.training_env import make_training_env, stage_env_config

    motion, base = MotionConfig(num_envs=12), MotionEnvConfig()
    hover = _stage("hover", 2.0, 24)  # never promoted: every stage runs its budget
    track = dataclasses.replace(
        _stage("track", 0.0, 36), rehearsal=0.25, speeds=[1.0, 2.0], check_every=10
    )

    def make_env(stage):
        previous = stage_env_config(base, hover.env) if stage is track else None
        return make_training_env(
            motion,
            stage_env_config(base, stage.env),
            RobotConfig(),
            SimConfig(),
            5,
            rehearse=previous,
            rehearsal=stage.rehearsal,
            speeds=stage.speeds,
        )

    def run(checkpointer, resume=None, process_seed=0):
        torch.manual_seed(process_seed)  # a resumed process starts from other weights
        learner = make_learner()
        out = run_curriculum(
            [hover, track],
            learner,
            make_env,
            lambda stage, policy: 0.5,
            checkpointer=checkpointer,
            resume=resume,
        )
        return learner, out

    whole = _MemoryCheckpointer()
    learner, out = run(whole)
    in_track = [k for k, st in enumerate(whole.states) if st["completed"] and st["current"]]
    kill_at = in_track[len(in_track) // 2]  # well inside the track stage
    killed = _MemoryCheckpointer(kill_after=kill_at + 1)
    with pytest.raises(_Kill):
        run(killed)
    assert _equal(killed.states[-1], whole.states[kill_at])  # the file a kill leaves

    resumed_learner, resumed_out = run(_MemoryCheckpointer(), killed.states[-1], process_seed=7)
    assert _equal(resumed_learner.state_dict(), learner.state_dict())
    assert resumed_out[1].train.episode_returns == out[1].train.episode_returns
    assert resumed_out[1].train.updates == out[1].train.updates > 0
    assert resumed_out[1].checks == out[1].checks


@pytest.mark.parametrize("sigma", [0.0, 0.3])
def test_a_stage_noise_replaces_the_configs(sigma: float) -> None:
    from htamp.learn.off_policy import make_buffer

    cfg = OffPolicyConfig(learning_starts=10**6, noise_sigma=0.1)  # no updates: the actor stays
    learner = OffPolicyLearner(ActorCritic(2, 1, [8], [8], cfg))
    buffer = make_buffer(cfg, 2, 1)
    learner.train(
        PointMassVecEnv(16, 10, seed=0), max_episodes=32, buffer=buffer, noise_sigma=sigma
    )
    obs, action = buffer.storage["obs"][: len(buffer)], buffer.storage["action"][: len(buffer)]
    spread = float((action - learner.agent.act(obs).clamp(-1, 1)).std())
    assert spread == 0.0 if sigma == 0.0 else 0.2 < spread < 0.4


def test_a_stage_lr_scale_scales_its_learning_rates_only() -> None:
    """A stage's lr_scale holds for that stage's updates; the next stage has the config's."""
    from torch.nn.utils import parameters_to_vector as flat

    torch.manual_seed(0)
    learner = _learner()
    agent, cfg = learner.agent, learner.agent.cfg
    rates: dict[str, list[float]] = {}
    weights = [flat(agent.actor.parameters()).detach().clone()]

    def score(stage, policy):
        rates[stage.name] = [
            g["lr"] for g in (*agent.actor_opt.param_groups, *agent.critic_opt.param_groups)
        ]
        return 0.0

    slow = dataclasses.replace(
        _stage("slow", 0.99, 600, PromotionMetric.success_rate), lr_scale=1e-6
    )
    plain = _stage("plain", 0.99, 600, PromotionMetric.success_rate)
    out = run_curriculum(
        [slow, plain],
        learner,
        lambda stage: PointMassVecEnv(16, 10, seed=0),
        score,
        callback=Told(
            on_stage_end=lambda o: weights.append(flat(agent.actor.parameters()).detach().clone())
        ),
    )
    assert rates["slow"] == pytest.approx([cfg.actor_lr * 1e-6, cfg.critic_lr * 1e-6])
    assert rates["plain"] == [cfg.actor_lr, cfg.critic_lr]
    assert out[0].train.updates > 0 and out[1].train.updates > 0
    slow_moved = float((weights[1] - weights[0]).abs().sum())
    plain_moved = float((weights[2] - weights[1]).abs().sum())
    assert 0 < slow_moved < 1e-3 * plain_moved


@pytest.mark.parametrize(
    "algo, key, value, takers",
    [
        ("ppo", "noise_sigma", 0.01, "DDPG/TD3"),
        ("ppo", "lr_scale", 0.3, "DDPG/TD3/APG"),
        ("apg", "noise_sigma", 0.01, "DDPG/TD3"),
    ],
)
def test_stage_settings_an_algorithm_does_not_take_are_refused(
    algo: str, key: str, value: float, takers: str
) -> None:
    from htamp.config.motion import MotionConfig
    from htamp.config.robot import RobotConfig
    from htamp.config.sim import SimConfig
    from htamp.motion.train import train_curriculum

    motion = MotionConfig(algo=algo)
    stage = dataclasses.replace(_stage("fine", 0.99, 10), **{key: value})
    match = f"curriculum stage fine: {key} is a {takers} setting, not {algo}'s"
    with pytest.raises(ValueError, match=match):
        train_curriculum(
            motion, CurriculumConfig(stages=[stage]), motion.env, RobotConfig(), SimConfig()
        )


def test_an_apg_stage_lr_scale_sets_its_learning_rates_for_that_call() -> None:
    from htamp.config.learners import APGConfig
    from htamp.config.motion import MotionConfig
    from htamp.config.robot import RobotConfig
    from htamp.config.sim import SimConfig
    from htamp.learn.callback import StopWhen
    from htamp.motion.train import build_learner
    from htamp.motion.training_env import make_training_env, stage_env_config

    motion = MotionConfig(
        algo="apg", num_envs=4, actor_hidden=[8], critic_hidden=[8], apg=APGConfig(horizon=2)
    )
    learner = build_learner(motion, seed=0)
    hover = stage_env_config(motion.env, "htamp/QuadHover-v0")
    rates = []
    for scale in (0.1, None):  # a stage with lr_scale, then one without
        env = make_training_env(motion, hover, RobotConfig(), SimConfig(), seed=0)
        given = {} if scale is None else {"lr_scale": scale}
        stop = StopWhen(lambda _: True)  # asked after the first window
        learner.train(env, max_episodes=10**6, callback=stop, check_every=2, **given)
        opts = (learner.actor_opt, learner.value_opt)
        rates.append([g["lr"] for opt in opts for g in opt.param_groups])
    cfg = motion.apg
    assert rates[0] == pytest.approx([0.1 * cfg.actor_lr, 0.1 * cfg.critic_lr])
    assert rates[1] == [cfg.actor_lr, cfg.critic_lr] and learner.updates == 2
