"""DDPG and analytic policy gradients on the real hover environment (torch backend): a
real improvement in seconds."""

from __future__ import annotations

import dataclasses

import pytest
import torch

from htamp.config.motion import MotionConfig, paper_motion
from htamp.config.motion_env import HoverConfig
from htamp.config.robot import RobotConfig
from htamp.config.sim import SimConfig
from htamp.envs.vec_env import MotionVecEnv
from htamp.learn.actor_critic import ActorCritic
from htamp.learn.callback import StopWhen
from htamp.learn.off_policy import train_off_policy
from htamp.motion.evaluate import evaluate_hover
from htamp.motion.training_env import make_training_env, stage_env_config


def _survival(agent: ActorCritic, env_cfg) -> float:
    """Mean fraction of a 5 s episode the deterministic policy flies before a crash."""
    env = MotionVecEnv(256, env_cfg, backend="torch", seed=9)
    obs = env.get_observations()["policy"]
    alive, life = torch.ones(256, dtype=torch.bool), torch.zeros(256)
    for _ in range(env.max_episode_length):
        out, _, _, extras = env.step(agent.act(obs))
        alive &= ~extras["terminated"]
        life += alive
        obs = out["policy"]
    return float(life.mean()) / env.max_episode_length


def _setup(num_envs: int, **hover) -> tuple[MotionConfig, object, ActorCritic]:
    torch.manual_seed(0)
    motion = paper_motion(num_envs=num_envs)
    motion.off_policy = dataclasses.replace(motion.off_policy, n_step=3, learning_starts=5000)
    env_cfg = stage_env_config(motion.env, "htamp/QuadHover-v0")
    env_cfg = dataclasses.replace(env_cfg, hover=HoverConfig(**hover))
    agent = ActorCritic(
        12,
        4,
        motion.actor_hidden,
        motion.critic_hidden,
        motion.off_policy,
        motion.algo,
        motion.obs_scale,
        motion.obs_clip,
    )
    return motion, env_cfg, agent


@pytest.mark.slow
def test_ddpg_learns_to_stay_airborne_from_tilted_starts() -> None:
    # Starts tilted up to 30 deg: the untrained (near-hover) actor slides out of the
    # workspace within a second; a few thousand updates teach it to level off first. The
    # same seed takes other paths on other CPUs' float kernels: 4000 episodes (2552
    # updates) reached 0.46 on an AVX2 machine, 5000 (5136 updates) 0.66.
    motion, env_cfg, agent = _setup(256, start_margin=1.2, target_margin=1.2, start_tilt_deg=30.0)
    before = _survival(agent, env_cfg)
    env = make_training_env(motion, env_cfg, RobotConfig(), SimConfig(), seed=0)
    result = train_off_policy(env, agent, motion.off_policy, max_episodes=5000, seed=0)
    after = _survival(agent, env_cfg)
    print(
        f"survival {before:.2f} -> {after:.2f} in {result.wall_s:.1f} s, {result.updates} updates"
    )
    assert before < 0.3 and after > before + 0.3, (before, after)


@pytest.mark.slow
def test_apg_learns_to_stay_airborne_in_a_few_windows() -> None:
    # Analytic policy gradients through the differentiable simulator: the near-hover
    # actor slides out of the workspace from 30 deg starts; 30 back-propagated windows
    # of 64 robots teach it to level off and close on the target.
    from htamp.config.motion import MotionAlgo
    from htamp.motion.train import build_learner

    motion = paper_motion(algo=MotionAlgo.apg, num_envs=64, actor_hidden=[32, 32])
    env_cfg = stage_env_config(motion.env, "htamp/QuadHover-v0")
    env_cfg = dataclasses.replace(env_cfg, hover=HoverConfig(start_tilt_deg=30.0))
    learner = build_learner(motion, seed=0)

    def quick(policy) -> tuple[float, float]:
        res = evaluate_hover(
            policy, env_cfg, RobotConfig(), SimConfig(), motion.eval, backend="torch", episodes=128
        )
        return res.final_error_m, res.crash_rate

    before = quick(learner.policy())
    env = make_training_env(motion, env_cfg, RobotConfig(), SimConfig(), seed=0)
    windows = {"n": 0}

    def thirty(_episodes: int) -> bool:
        windows["n"] += 1
        return windows["n"] >= 30

    result = learner.train(
        env, max_episodes=10**6, callback=StopWhen(thirty), check_every=motion.apg.horizon
    )
    after = quick(learner.policy())
    print(f"final error, crash rate {before} -> {after} in {result.wall_s:.1f} s")
    assert result.updates == 30 and result.stopped_by == "threshold"
    # seed 0 here: 2.17 -> 1.67 m final error, every robot crashing -> 65 %
    assert after[0] < 0.9 * before[0] and after[1] < before[1] - 0.2, (before, after)


def test_apg_back_propagates_with_every_airframe_switch_and_draw_on() -> None:
    # Episodes of 5 control steps end inside every 16-step window, so robots are re-drawn
    # (lag, latency, aerodynamic scale, payload) while a window's graph holds the old
    # values, and the latency queue carries commands from one window into the next.
    from htamp.config.motion import MotionAlgo
    from htamp.config.sim import AirframeConfig
    from htamp.motion.train import build_learner
    from tests.helpers import EVERY_RANGE

    randomize = dataclasses.replace(EVERY_RANGE, payload_kg=[0.0, 0.006], aero_scale=[0.5, 1.5])
    motion = paper_motion(
        algo=MotionAlgo.apg, num_envs=16, actor_hidden=[16, 16], randomize=randomize
    )
    motion = dataclasses.replace(motion, apg=dataclasses.replace(motion.apg, horizon=16))
    airframe = AirframeConfig(battery_sag_per_min=0.1, position_noise_m=0.005)
    sim = SimConfig(rotor_drag=True, downwash=True, airframe=airframe)
    env_cfg = stage_env_config(motion.env, "htamp/QuadHover-v0")
    env_cfg = dataclasses.replace(env_cfg, hover=HoverConfig(episode_s=5 / 48))
    learner = build_learner(motion, seed=0)
    before = [p.detach().clone() for p in learner.actor.parameters()]
    env = make_training_env(motion, env_cfg, RobotConfig(), sim, seed=0)
    windows = {"n": 0}

    def three(_episodes: int) -> bool:
        windows["n"] += 1
        return windows["n"] >= 3

    result = learner.train(env, max_episodes=10**6, callback=StopWhen(three), check_every=16)
    after = list(learner.actor.parameters())
    assert result.updates == 3 and len(result.episode_returns) >= 3 * 16 * 3
    assert all(torch.isfinite(p).all() for p in after)
    assert any(not torch.equal(a, b) for a, b in zip(after, before, strict=True))
