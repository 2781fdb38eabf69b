"""Physics throughput: control steps per second and peak memory, printed as a table.

Rows: the gymnasium env (PyBullet, one robot, one core; raw and through ``gym.make``'s
wrappers) and the rsl-rl VecEnv with each backend at N = 1, 64, 1024, 4096 (track task,
so the moving-target code is included; zero actions, hovering, no resets). Each row runs
in a fresh process so its peak RSS is its own; "mem MB" is the peak RSS above the
process's footprint after imports (torch alone is ~300 MB).

    .venv/bin/python bench/bench_physics.py                # all rows
    .venv/bin/python bench/bench_physics.py --seconds 1 --threads 2

Targets (DESIGN/issue): gymnasium env >= 8,000 steps/s; torch backend >= 1,000,000
robot steps/s at N = 4096. Timings on a shared machine are noisy: run it idle. The
default of one torch thread is deliberate: with 2 threads on a 2-core machine that
another process keeps busy, every op's OpenMP barrier waits for the descheduled thread
and the torch rows drop ~100x (measured: 24k instead of 2.4M robot steps/s at N = 4096).
"""

from __future__ import annotations

import argparse
import multiprocessing as mp
import resource
import time


def _rss_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def _timed(step, seconds: float, warmup: int = 5) -> tuple[int, float]:
    for _ in range(warmup):
        step()
    calls, start = 0, time.perf_counter()
    while (elapsed := time.perf_counter() - start) < seconds or calls < 3:
        step()
        calls += 1
    return calls, elapsed


def _row(kind: str, n: int, seconds: float, threads: int) -> dict:
    import gymnasium as gym
    import numpy as np
    import torch

    import htamp.envs  # noqa: F401
    from htamp.config.motion_env import MotionEnvConfig, MotionTask
    from htamp.envs.motion import QuadHover
    from htamp.envs.vec_env import MotionVecEnv

    torch.set_num_threads(threads)
    base = _rss_mb()
    if kind.startswith("gymnasium"):
        env = gym.make("htamp/QuadHover-v0") if kind == "gymnasium (gym.make)" else QuadHover()
        opts = {"position": [0.0, 0.0, 1.5], "target": [0.0, 0.0, 1.5]}
        env.reset(seed=0, options=opts)
        action = np.zeros(4, dtype=np.float32)

        def step() -> None:
            if env.step(action)[3]:
                env.reset(options=opts)
    else:
        env = MotionVecEnv(n, cfg=MotionEnvConfig(task=MotionTask.TRACK), backend=kind)
        action = torch.zeros(n, 4)

        def step() -> None:
            env.step(action)

    calls, elapsed = _timed(step, seconds)
    env.close()
    return {
        "kind": kind,
        "n": n,
        "steps_per_s": calls / elapsed,
        "robot_steps_per_s": calls * n / elapsed,
        "mem_mb": _rss_mb() - base,
        "calls": calls,
    }


def _run_isolated(kind: str, n: int, seconds: float, threads: int) -> dict:
    with mp.get_context("spawn").Pool(1) as pool:
        return pool.apply(_row, (kind, n, seconds, threads))


def main() -> None:
    """Run the rows and print the table."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=2.0, help="timed duration per row")
    ap.add_argument("--threads", type=int, default=1, help="torch intra-op threads")
    ap.add_argument("--sizes", type=int, nargs="+", default=[1, 64, 1024, 4096])
    ap.add_argument(
        "--pybullet-max", type=int, default=4096, help="skip pybullet-backend rows above this N"
    )
    args = ap.parse_args()
    rows = [("gymnasium (raw)", 1), ("gymnasium (gym.make)", 1)]
    rows += [("torch", n) for n in args.sizes]
    rows += [("pybullet", n) for n in args.sizes if n <= args.pybullet_max]
    print(f"{'env / backend':<22}{'N':>6}{'env steps/s':>14}{'robot steps/s':>16}{'mem MB':>9}")
    for kind, n in rows:
        r = _run_isolated(kind, n, args.seconds, args.threads)
        print(
            f"{r['kind']:<22}{r['n']:>6}{r['steps_per_s']:>14,.0f}"
            f"{r['robot_steps_per_s']:>16,.0f}{r['mem_mb']:>9.1f}",
            flush=True,
        )
    skipped = [n for n in args.sizes if n > args.pybullet_max]
    if skipped:
        print(f"pybullet backend skipped at N = {skipped} (--pybullet-max {args.pybullet_max})")


if __name__ == "__main__":
    main()
