"""One APG window, eager physics against ``motion.compile_physics=true``, in one process.

Builds the default curriculum's hover stage twice (the composed ``motion`` group with
``algo=apg``), once with the eager and once with the compiled torch step, flies two
windows of each (the compiled one pays its compile there), then alternates blocks of
three windows between them and prints each one's median seconds a window. One torch
thread, as the motion benches use.

    .venv/bin/python bench/bench_apg_window.py                  # 256 robots
    .venv/bin/python bench/bench_apg_window.py --robots 1024 --blocks 10
"""

from __future__ import annotations

import argparse
import statistics
import time

import torch
from bench_motion import default_setup
from table import with_overrides

from htamp.learn import apg
from htamp.motion.train import build_learner
from htamp.motion.training_env import make_training_env, stage_env_config


def main() -> None:
    """Parse arguments, time the windows, print the medians."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--robots", type=int, default=256)
    parser.add_argument("--blocks", type=int, default=6, help="blocks of 3 windows each")
    args = parser.parse_args()
    torch.set_num_threads(1)
    motion, robot, sim, _ = default_setup([])
    loops = {}
    for compiled in (False, True):
        m = with_overrides(
            motion,
            [
                "algo=apg",
                "progress=false",
                f"num_envs={args.robots}",
                f"compile_physics={compiled}",
            ],
        )
        env = make_training_env(m, stage_env_config(m.env, "htamp/QuadHover-v0"), robot, sim, 0)
        env.set_differentiable(True)
        loops[compiled] = apg._Loop(build_learner(m, 0), env, 0, None)
        start = time.perf_counter()
        loops[compiled].window()
        loops[compiled].window()
        label = "compiled" if compiled else "eager"
        print(f"{label}: first two windows {time.perf_counter() - start:.1f} s", flush=True)
    times: dict[bool, list[float]] = {False: [], True: []}
    for _ in range(args.blocks):
        for compiled, loop in loops.items():
            start = time.perf_counter()
            for _ in range(3):
                loop.window()
            times[compiled].append((time.perf_counter() - start) / 3)
    for compiled, values in times.items():
        label = "compiled" if compiled else "eager"
        print(
            f"{label}, {args.robots} robots: median {statistics.median(values):.3f} s a window "
            f"(blocks {min(values):.3f}-{max(values):.3f})"
        )


if __name__ == "__main__":
    main()
