"""Seconds an APG window costs, for variants of the motion settings side by side in one process.

Builds the default curriculum's hover stage once per variant (the composed ``motion=apg``
group, then the variant's ``MotionConfig`` overrides, space-separated), flies
two windows of each (a compiled variant pays its compile there), then alternates blocks
of three windows between them and prints each one's median seconds a window and where
its time goes: the environment's steps, the actor's backward and Adam step, the value's
targets and its regression. One torch thread, as the motion benches use.

    .venv/bin/python bench/bench_apg_window.py                  # eager against compiled physics
    .venv/bin/python bench/bench_apg_window.py --robots 1024 --blocks 10
    .venv/bin/python bench/bench_apg_window.py --robots 1024 \\
        "critic_hidden=[128,128]" "critic_hidden=[64,64]" "actor_hidden=[64,64] critic_hidden=[64,64]"
"""

from __future__ import annotations

import argparse
import statistics
import time
from collections import defaultdict

import torch
from bench_motion import default_setup
from table import with_overrides

from htamp.learn import apg
from htamp.motion.train import build_learner
from htamp.motion.training_env import make_training_env, stage_env_config

PARTS = ("env steps", "actor backward", "value targets", "value regression")


def hover_loop(motion, robot, sim, overrides: list[str], seed: int = 0) -> apg._Loop:
    """APG's window loop on the hover stage's differentiable env, with ``motion`` and its
    ``MotionConfig`` dot-list ``overrides`` (a fresh learner: ``loop.learner``)."""
    m = with_overrides(motion, ["progress=false", *overrides])
    env = make_training_env(m, stage_env_config(m.env, "htamp/QuadHover-v0"), robot, sim, seed)
    env.set_differentiable(True)
    return apg._Loop(build_learner(m, seed), env, seed, None)


def _timed_loop(motion, robot, sim, robots: int, overrides: list[str], parts: dict) -> apg._Loop:
    """A window loop of the variant whose parts add their seconds to ``parts``."""
    loop = hover_loop(motion, robot, sim, [f"num_envs={robots}", *overrides])
    env, learner = loop.env, loop.learner

    def timed(part: str, fn):
        def run(*args):
            start = time.perf_counter()
            out = fn(*args)
            parts[part] += time.perf_counter() - start
            return out

        return run

    env.step = timed("env steps", env.step)
    learner.actor_step = timed("actor backward", learner.actor_step)
    loop._targets = timed("value targets", loop._targets)
    learner.value_steps = timed("value regression", learner.value_steps)
    return loop


def main() -> None:
    """Parse arguments, time the windows, print the medians."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--robots", type=int, default=256)
    parser.add_argument("--blocks", type=int, default=6, help="blocks of 3 windows each")
    parser.add_argument(
        "variants",
        nargs="*",
        default=["compile_physics=false", "compile_physics=true"],
        help="MotionConfig overrides of each variant, space-separated in one argument",
    )
    args = parser.parse_args()
    torch.set_num_threads(1)
    motion, robot, sim, _ = default_setup(["motion=apg"])
    parts = {v: defaultdict(float) for v in args.variants}
    loops = {}
    for variant in args.variants:
        loops[variant] = _timed_loop(
            motion, robot, sim, args.robots, variant.split(), parts[variant]
        )
        start = time.perf_counter()
        loops[variant].window()
        loops[variant].window()
        print(f"{variant}: first two windows {time.perf_counter() - start:.1f} s", flush=True)
        parts[variant].clear()
    times: dict[str, list[float]] = {v: [] for v in args.variants}
    for _ in range(args.blocks):
        for variant, loop in loops.items():
            start = time.perf_counter()
            for _ in range(3):
                loop.window()
            times[variant].append((time.perf_counter() - start) / 3)
    windows = 3 * args.blocks
    for variant, values in times.items():
        split = ", ".join(f"{p} {parts[variant][p] / windows:.3f}" for p in PARTS)
        robots = loops[variant].env.num_envs
        print(
            f"{variant}, {robots} robots: median {statistics.median(values):.3f} s a window "
            f"(blocks {min(values):.3f}-{max(values):.3f}; {split})"
        )


if __name__ == "__main__":
    main()
