"""Physics throughput: control steps per second and peak memory, printed as a table.

Rows: bare PyBullet (one rigid body, four rotor forces and a yaw torque applied per
physics step, five physics steps and one state read per control step: what the engine
allows), the gymnasium env (PyBullet, one robot, one core; raw and through
``gym.make``'s wrappers) and the rsl-rl VecEnv with each backend at N = 1, 64, 1024,
4096 (track task, so the moving-target code is included; zero actions, hovering, no
resets). With ``--effects``, rows of the raw gymnasium env and both VecEnv backends with
each aerodynamic effect of :mod:`htamp.sim.aero` on, and all three, give their cost. Each
row runs in a fresh process so its peak RSS is its own; "mem MB" is the peak RSS above
the process's footprint after imports (torch alone is ~300 MB).

    .venv/bin/python bench/bench_physics.py                # all rows
    .venv/bin/python bench/bench_physics.py --seconds 1 --threads 2
    .venv/bin/python bench/bench_physics.py --effects --sizes 1024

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


def _bare_pybullet():
    """Step function of bare PyBullet: what htamp's env does per control step, no more."""
    from htamp.config.robot import RobotConfig
    from htamp.config.sim import SimConfig
    from htamp.sim.bullet import connect_direct, free_motion, p
    from htamp.sim.params import QuadParams

    sim = SimConfig()
    prm = QuadParams.from_config(RobotConfig(), sim)
    client = connect_direct(sim)
    body = p.createMultiBody(prm.mass, -1, -1, [0.0, 0.0, 1.5], physicsClientId=client)
    free_motion(client, body, prm.inertia.tolist())
    thrust = (0.0, 0.0, float(prm.kf * prm.hover_rpm**2))
    rotors = [tuple(map(float, r)) for r in prm.rotor_positions]
    force, torque, link = p.applyExternalForce, p.applyExternalTorque, p.LINK_FRAME

    def step() -> None:
        for _ in range(prm.substeps):
            for r in rotors:
                force(body, -1, thrust, r, link, client)
            torque(body, -1, (0.0, 0.0, 0.0), link, client)
            p.stepSimulation(physicsClientId=client)
        p.getBasePositionAndOrientation(body, client)
        p.getBaseVelocity(body, client)

    return step, lambda: p.disconnect(client)


def _hover_stepper(env):
    """One control step of a gymnasium hover env at rest on its target (zero action),
    resetting it when its episode times out."""
    import numpy as np

    opts = {"position": [0.0, 0.0, 1.5], "target": [0.0, 0.0, 1.5]}
    env.reset(seed=0, options=opts)
    action = np.zeros(4, dtype=np.float32)

    def step() -> None:
        if env.step(action)[3]:
            env.reset(options=opts)

    return step


def _row(kind: str, n: int, seconds: float, threads: int, effects: str = "") -> dict:
    import gymnasium as gym
    import torch

    import htamp.envs  # noqa: F401
    from htamp.config.motion_env import MotionEnvConfig, MotionTask
    from htamp.config.sim import SimConfig
    from htamp.envs.motion import QuadHover
    from htamp.envs.vec_env import MotionVecEnv

    torch.set_num_threads(threads)
    base = _rss_mb()
    sim = SimConfig(**{e: True for e in effects.split("+") if e})
    if kind == "bare pybullet":
        step, close = _bare_pybullet()
        calls, elapsed = _timed(step, seconds)
        close()
        return _result(kind, n, calls, elapsed, base, effects)
    if kind.startswith("gymnasium"):
        env = (
            gym.make("htamp/QuadHover-v0", sim=sim)
            if kind == "gymnasium (gym.make)"
            else QuadHover(sim=sim)
        )
        step = _hover_stepper(env)
    else:
        env = MotionVecEnv(n, cfg=MotionEnvConfig(task=MotionTask.TRACK), sim=sim, backend=kind)
        action = torch.zeros(n, 4)

        def step() -> None:
            env.step(action)

    calls, elapsed = _timed(step, seconds)
    env.close()
    return _result(kind, n, calls, elapsed, base, effects)


def _result(kind: str, n: int, calls: int, elapsed: float, base: float, effects: str) -> dict:
    return {
        "kind": kind + (f" + {effects.replace('_', ' ')}" if effects else ""),
        "n": n,
        "steps_per_s": calls / elapsed,
        "robot_steps_per_s": calls * n / elapsed,
        "mem_mb": _rss_mb() - base,
        "calls": calls,
    }


def _same_process_ratio(seconds: float, rounds: int = 6) -> tuple[float, float, float]:
    """Bare PyBullet and ``gym.make("htamp/QuadHover-v0")`` stepped in turns in one
    process, ``rounds`` times each: the best rate of each (control steps/s) and their
    ratio, so that both see the same machine load."""
    import gymnasium as gym

    import htamp.envs  # noqa: F401

    bare, close = _bare_pybullet()
    env = gym.make("htamp/QuadHover-v0")
    env_step = _hover_stepper(env)
    best = {"bare": 0.0, "env": 0.0}
    for _ in range(rounds):
        for name, step in (("bare", bare), ("env", env_step)):
            calls, elapsed = _timed(step, seconds / rounds)
            best[name] = max(best[name], calls / elapsed)
    env.close()
    close()
    return best["bare"], best["env"], best["env"] / best["bare"]


def _run_isolated(kind: str, n: int, seconds: float, threads: int, effects: str) -> dict:
    with mp.get_context("spawn").Pool(1) as pool:
        return pool.apply(_row, (kind, n, seconds, threads, effects))


def main() -> None:
    """Run the rows and print the table."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=2.0, help="timed duration per row")
    ap.add_argument("--threads", type=int, default=1, help="torch intra-op threads")
    ap.add_argument("--sizes", type=int, nargs="+", default=[1, 64, 1024, 4096])
    ap.add_argument(
        "--pybullet-max", type=int, default=4096, help="skip pybullet-backend rows above this N"
    )
    ap.add_argument(
        "--effects", action="store_true", help="add rows with the aerodynamic effects on"
    )
    args = ap.parse_args()
    rows = [("bare pybullet", 1, ""), ("gymnasium (raw)", 1, ""), ("gymnasium (gym.make)", 1, "")]
    rows += [("torch", n, "") for n in args.sizes]
    rows += [("pybullet", n, "") for n in args.sizes if n <= args.pybullet_max]
    if args.effects:
        each = ["ground_effect", "rotor_drag", "downwash", "ground_effect+rotor_drag+downwash"]
        rows += [("gymnasium (raw)", 1, e) for e in each]
        rows += [(k, n, e) for k in ("torch", "pybullet") for n in args.sizes for e in each]
        rows = [r for r in rows if r[0] != "pybullet" or r[1] <= args.pybullet_max]
    print(f"{'env / backend':<50}{'N':>6}{'env steps/s':>14}{'robot steps/s':>16}{'mem MB':>9}")
    for kind, n, effects in rows:
        r = _run_isolated(kind, n, args.seconds, args.threads, effects)
        print(
            f"{r['kind']:<50}{r['n']:>6}{r['steps_per_s']:>14,.0f}"
            f"{r['robot_steps_per_s']:>16,.0f}{r['mem_mb']:>9.1f}",
            flush=True,
        )
    with mp.get_context("spawn").Pool(1) as pool:
        bare, env, ratio = pool.apply(_same_process_ratio, (2 * args.seconds,))
    print(
        f"same process, in turns: bare PyBullet {bare:,.0f}, gym.make env {env:,.0f} "
        f"control steps/s: the env at {ratio:.2f}x"
    )
    skipped = [n for n in args.sizes if n > args.pybullet_max]
    if skipped:
        print(f"pybullet backend skipped at N = {skipped} (--pybullet-max {args.pybullet_max})")


if __name__ == "__main__":
    main()
