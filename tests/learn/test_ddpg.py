"""DDPG / TD3: shapes, target updates, noise, and learning on a toy batched env."""

from __future__ import annotations

import pytest
import torch

from htamp.config.motion import MotionAlgo
from htamp.config.off_policy import NoiseKind, OffPolicyConfig, UpdateKind
from htamp.learn.actor_critic import ActorCritic
from htamp.learn.callback import StopWhen
from htamp.learn.noise import OUNoise
from htamp.learn.off_policy import make_noise, train_off_policy
from tests.learn.toy_vec_env import PointMassVecEnv, greedy_return


def _batch(b: int = 32, obs_dim: int = 12, act_dim: int = 4) -> dict[str, torch.Tensor]:
    return {
        "obs": torch.randn(b, obs_dim),
        "action": torch.rand(b, act_dim) * 2 - 1,
        "reward": torch.randn(b),
        "next_obs": torch.randn(b, obs_dim),
        "terminal": torch.zeros(b),
    }


def test_paper_networks_and_shapes() -> None:
    agent = ActorCritic(12, 4, [64, 64], [64, 64], OffPolicyConfig())
    linears = [m for m in agent.actor if isinstance(m, torch.nn.Linear)]
    assert [(m.in_features, m.out_features) for m in linears] == [(12, 64), (64, 64), (64, 4)]
    assert isinstance(agent.actor[-1], torch.nn.Tanh)
    critic = [m for m in agent.critics[0].net if isinstance(m, torch.nn.Linear)]
    assert [(m.in_features, m.out_features) for m in critic] == [(16, 64), (64, 64), (64, 1)]
    action = agent.act(torch.randn(7, 12) * 100)
    assert action.shape == (7, 4) and action.abs().max() <= 1.0
    assert len(agent.critics) == 1
    assert (
        len(ActorCritic(12, 4, [64, 64], [64, 64], OffPolicyConfig(), MotionAlgo.td3).critics) == 2
    )


def test_targets_move_by_tau_and_actor_delay() -> None:
    torch.manual_seed(0)
    cfg = OffPolicyConfig(tau=0.25, policy_delay=2)
    agent = ActorCritic(12, 4, [8], [8], cfg, MotionAlgo.td3)
    before = [p.clone() for p in agent.actor_target.parameters()]
    actor_before = [p.clone() for p in agent.actor.parameters()]
    info = agent.update(_batch())
    assert "actor_loss" not in info  # TD3 delays the actor
    assert all(
        torch.equal(a, b) for a, b in zip(agent.actor.parameters(), actor_before, strict=True)
    )
    info = agent.update(_batch())
    assert "actor_loss" in info
    # the target moved a fraction tau towards the freshly updated online weights
    for t, b, o in zip(
        agent.actor_target.parameters(), before, agent.actor.parameters(), strict=True
    ):
        assert torch.allclose(t, b + 0.25 * (o - b), atol=1e-6)


def test_policy_average_is_what_the_learner_hands_on() -> None:
    from htamp.learn.off_policy import OffPolicyLearner

    torch.manual_seed(0)
    cfg = OffPolicyConfig(policy_average=0.1)
    agent = ActorCritic(12, 4, [8], [8], cfg)
    start = [p.clone() for p in agent.actor.parameters()]
    average = start
    for _ in range(5):
        agent.update(_batch())
        online = [p.detach() for p in agent.actor.parameters()]
        average = [a + 0.1 * (o - a) for a, o in zip(average, online, strict=True)]
    for a, b in zip(agent.actor_average.parameters(), average, strict=True):
        assert torch.allclose(a, b, atol=1e-6)
    assert not torch.allclose(average[0], online[0])  # the average lags the online actor
    obs = torch.randn(5, 12)
    handed_on = OffPolicyLearner(agent).policy()(obs)
    assert torch.allclose(handed_on, agent.actor_average(obs))
    assert not torch.allclose(handed_on, agent.act(obs))
    # a checkpoint carries the average; one saved without it starts it from the actor
    other = ActorCritic(12, 4, [8], [8], cfg)
    other.load_state_dict(agent.state_dict())
    assert torch.equal(other.actor_average(obs), agent.actor_average(obs))
    other.load_state_dict({**agent.state_dict(), "actor_average": None})
    assert torch.equal(other.actor_average(obs), agent.act(obs))
    assert ActorCritic(12, 4, [8], [8], OffPolicyConfig(policy_average=0.0)).actor_average is None


def test_terminal_transitions_do_not_bootstrap() -> None:
    agent = ActorCritic(3, 1, [8], [8], OffPolicyConfig(gamma=0.9))
    batch = _batch(16, 3, 1)
    batch["terminal"] = torch.ones(16)
    assert torch.allclose(agent._target(batch), batch["reward"])
    batch["terminal"] = torch.zeros(16)
    assert not torch.allclose(agent._target(batch), batch["reward"])


def test_ou_noise_is_correlated_and_resets() -> None:
    gen = torch.Generator().manual_seed(0)
    noise = OUNoise(2000, 1, sigma=0.2, theta=0.15, generator=gen)
    for _ in range(200):
        x = noise.sample()
    y = noise.sample()
    corr = torch.corrcoef(torch.stack([x[:, 0], y[:, 0]]))[0, 1]
    assert corr > 0.8
    stationary = 0.2 / (2 * 0.15 - 0.15**2) ** 0.5
    assert abs(float(y.std()) - stationary) < 0.05 * stationary
    done = torch.zeros(2000, dtype=torch.bool)
    done[:10] = True
    noise.reset(done)
    assert noise.state[:10].abs().max() == 0 and noise.state[10:].abs().max() > 0
    assert isinstance(
        make_noise(OffPolicyConfig(noise=NoiseKind.gaussian), 4, 2, gen).sample(), torch.Tensor
    )


def test_checkpoint_round_trip() -> None:
    agent = ActorCritic(12, 4, [16], [16], OffPolicyConfig(), MotionAlgo.td3)
    agent.update(_batch())
    other = ActorCritic(12, 4, [16], [16], OffPolicyConfig(), MotionAlgo.td3)
    other.load_state_dict(agent.state_dict())
    obs = torch.randn(5, 12)
    assert torch.equal(agent.act(obs), other.act(obs)) and other.updates == agent.updates


@pytest.mark.slow
@pytest.mark.parametrize("algo", [MotionAlgo.ddpg, MotionAlgo.td3])
def test_learns_the_toy_task(algo: MotionAlgo) -> None:
    torch.manual_seed(0)
    env = PointMassVecEnv(num_envs=64, horizon=50, seed=0)
    cfg = OffPolicyConfig(
        batch_size=256,
        learning_starts=2000,
        buffer_size=50_000,
        actor_lr=3e-3,
        critic_lr=3e-3,
        tau=0.02,
        noise_sigma=0.2,
    )
    agent = ActorCritic(2, 1, [32, 32], [32, 32], cfg, algo)
    before = greedy_return(PointMassVecEnv(256, 50, seed=1), agent.act)
    logged = []
    result = train_off_policy(
        env,
        agent,
        cfg,
        max_episodes=1500,
        callback=StopWhen(lambda _: False, lambda m, s: logged.append(s)),
    )
    after = greedy_return(PointMassVecEnv(256, 50, seed=1), agent.act)
    assert len(result.episode_returns) >= 1500 and logged[:3] == [0, 1, 2]
    assert result.updates > 0 and result.stopped_by == "budget"
    # a policy that drives to the target and stays earns > 25 of the 50 available
    print(f"{algo.value}: greedy return {before:.1f} -> {after:.1f} in {result.wall_s:.1f} s")
    assert after > 25.0 and after > before + 10.0, (before, after)


def test_should_stop_ends_training_early() -> None:
    env = PointMassVecEnv(num_envs=16, horizon=10, seed=0)
    cfg = OffPolicyConfig(learning_starts=100, batch_size=32)
    agent = ActorCritic(2, 1, [8], [8], cfg)
    result = train_off_policy(
        env,
        agent,
        cfg,
        max_episodes=10_000,
        callback=StopWhen(lambda eps: eps >= 64),
        check_every=5,
    )  # batched steps: 16 robots x 5 steps = 8 episodes
    assert result.stopped_by == "threshold" and 64 <= len(result.episode_returns) <= 80


def _same_run(algo: MotionAlgo, update: UpdateKind, **cfg_overrides: float) -> None:
    """An eager learner and one computing its updates as ``update``, from the same weights
    fed the same 30 batches (n-step discounts and terminals among them): the weights stay
    within float round-off, and the updates did move them."""

    def make(kind: UpdateKind) -> ActorCritic:
        cfg = OffPolicyConfig(update=kind, **cfg_overrides)  # type: ignore[arg-type]
        return ActorCritic(12, 4, [32, 32], [32, 32], cfg, algo, [0.5] * 12, 1.0)

    torch.manual_seed(0)
    eager, other = make(UpdateKind.eager), make(update)
    other.load_state_dict(eager.state_dict())
    start = [p.clone() for p in eager.actor.parameters()]
    batches = [
        {**_batch(), "terminal": (torch.rand(32) < 0.2).float(), "discount": torch.rand(32)}
        for _ in range(30)
    ]
    losses, first_grads = {}, {}
    for learner in (eager, other):
        torch.manual_seed(1)  # TD3's smoothing noise: the same draws
        delay = learner.policy_delay  # the first update that steps the actor too
        losses[id(learner)] = [learner.update(batch) for batch in batches[:delay]]
        nets = (learner.actor, learner.critics)
        first_grads[id(learner)] = [p.grad.clone() for net in nets for p in net.parameters()]
        losses[id(learner)] += [learner.update(batch) for batch in batches[delay:]]
    # the gradients themselves (Adam's step hardly depends on their scale)
    for a, b in zip(first_grads[id(eager)], first_grads[id(other)], strict=True):
        assert torch.allclose(a, b, atol=1e-6, rtol=1e-4)
    pairs = [
        *zip(eager.actor.parameters(), other.actor.parameters(), strict=True),
        *zip(eager.critics.parameters(), other.critics.parameters(), strict=True),
        *zip(eager.actor_target.parameters(), other.actor_target.parameters(), strict=True),
    ]
    assert all(torch.allclose(a, b, atol=1e-5, rtol=1e-4) for a, b in pairs)
    for mine, theirs in zip(losses[id(eager)], losses[id(other)], strict=True):
        assert mine.keys() == theirs.keys()
        assert all(abs(mine[k] - theirs[k]) <= 1e-4 * (1 + abs(mine[k])) for k in mine)
    moved = max(
        float((a - b).detach().abs().max())
        for a, b in zip(start, eager.actor.parameters(), strict=False)
    )
    assert moved > 1e-3  # the updates did change the weights
    assert (
        other.actor_opt.state_dict()["state"][0]["step"]
        == eager.actor_opt.state_dict()["state"][0]["step"]
    )


@pytest.mark.parametrize("algo", [MotionAlgo.ddpg, MotionAlgo.td3])
@pytest.mark.parametrize("clip", [0.0, 0.05])
def test_the_update_by_hand_gives_the_eager_results(algo: MotionAlgo, clip: float) -> None:
    # motion.off_policy.update=fused: no autograd, Adam's kernel called directly; with a
    # gradient clip small enough to act on every step, and without one.
    _same_run(algo, UpdateKind.fused, max_grad_norm=clip)


@pytest.mark.slow
@pytest.mark.parametrize("algo", [MotionAlgo.ddpg, MotionAlgo.td3])
def test_the_compiled_update_gives_the_eager_results(algo: MotionAlgo) -> None:
    # motion.off_policy.update=compiled: torch.compile fuses the losses (TD3's smoothing
    # noise is drawn eagerly, so both draw the same numbers).
    _same_run(algo, UpdateKind.compiled)
