"""Physics throughput: control steps per second and peak memory, printed as a table.

Rows: bare PyBullet (one rigid body, four rotor forces and a yaw torque applied per
physics step, five physics steps and one state read per control step: what the engine
allows), the same with the one force and one torque that htamp applies (the same loads
in two calls: "one wrench"), the gymnasium env (PyBullet, one robot, one core; raw and
through ``gym.make``'s wrappers) and the rsl-rl VecEnv with each backend at N = 1, 64, 1024,
4096 (track task, so the moving-target code is included; zero actions, hovering, no
resets). With ``--effects``, rows of the raw gymnasium env and both VecEnv backends with
each aerodynamic effect of :mod:`htamp.sim.aero` on, and all three, give their cost,
and for the gymnasium env also as ratios from alternating blocks in one process. Each
row runs in a fresh process so its peak RSS is its own; "mem MB" is the peak RSS above
the process's footprint after imports (torch alone is ~300 MB).

    .venv/bin/python bench/bench_physics.py                # all rows
    .venv/bin/python bench/bench_physics.py --seconds 1 --threads 2
    .venv/bin/python bench/bench_physics.py --effects --sizes 1024

The last lines step bare PyBullet (both kinds) and the ``gym.make`` hover and track envs
in alternating blocks in one process and give each env's rate as a fraction of each bare
one.

Targets (DESIGN/issue): gymnasium env >= 8,000 steps/s and >= 0.5x bare PyBullet; torch backend >= 1,000,000
robot steps/s at N = 4096. Timings on a shared machine are noisy: run it idle. The
default of one torch thread is deliberate: with 2 threads on a 2-core machine that
another process keeps busy, every op's OpenMP barrier waits for the descheduled thread
and the torch rows drop ~100x (measured: 24k instead of 2.4M robot steps/s at N = 4096).
"""

from __future__ import annotations

import argparse
import functools
import multiprocessing as mp
import statistics
import time

from htamp.tracking.provenance import peak_rss_mb


def _timed(step, seconds: float, warmup: int = 5) -> tuple[int, float]:
    for _ in range(warmup):
        step()
    calls, start = 0, time.perf_counter()
    while (elapsed := time.perf_counter() - start) < seconds or calls < 3:
        step()
        calls += 1
    return calls, elapsed


def _bare_pybullet(wrench: bool = False):
    """Step function of bare PyBullet: what htamp's env does per control step, no more.

    Four rotor forces at the arms and a yaw torque per physics step (the reference the
    issue of the step's speed measures against), or with ``wrench`` the one force at the
    centre of mass and one torque that htamp applies (the same loads in two calls)."""
    from htamp.config.robot import RobotConfig
    from htamp.config.sim import SimConfig
    from htamp.sim.bullet import connect_direct, free_motion, p
    from htamp.sim.params import QuadParams

    sim = SimConfig()
    prm = QuadParams.from_config(RobotConfig(), sim)
    client = connect_direct(sim)
    body = p.createMultiBody(prm.mass, -1, -1, [0.0, 0.0, 1.5], physicsClientId=client)
    free_motion(client, body, prm.inertia.tolist())
    thrust = float(prm.kf * prm.hover_rpm**2)
    rotors = [tuple(map(float, r)) for r in prm.rotor_positions]
    if wrench:
        loads = [((0.0, 0.0, thrust * prm.num_rotors), (0.0, 0.0, 0.0))]
    else:
        loads = [((0.0, 0.0, thrust), r) for r in rotors]
    force, torque, link = p.applyExternalForce, p.applyExternalTorque, p.LINK_FRAME

    def step() -> None:
        for _ in range(prm.substeps):
            for f, at in loads:
                force(body, -1, f, at, link, client)
            torque(body, -1, (0.0, 0.0, 0.0), link, client)
            p.stepSimulation(physicsClientId=client)
        p.getBasePositionAndOrientation(body, client)
        p.getBaseVelocity(body, client)

    return step, lambda: p.disconnect(client)


def _zero_action_stepper(env, options: dict | None = None):
    """One control step of a gymnasium env with zero action, resetting it (with
    ``options``) when its episode ends."""
    import numpy as np

    env.reset(seed=0, options=options)
    action = np.zeros(4, dtype=np.float32)

    def step() -> None:
        _, _, terminated, truncated, _ = env.step(action)
        if terminated or truncated:
            env.reset(options=options)

    return step


def _hover_stepper(env):
    """:func:`_zero_action_stepper` of a hover env at rest on its target."""
    return _zero_action_stepper(env, {"position": [0.0, 0.0, 1.5], "target": [0.0, 0.0, 1.5]})


def _block_rate(step, block: int) -> float:
    """Control steps/s of ``block`` calls of ``step``."""
    start = time.perf_counter()
    for _ in range(block):
        step()
    return block / (time.perf_counter() - start)


def _row(kind: str, n: int, seconds: float, threads: int, effects: str = "") -> dict:
    import gymnasium as gym
    import torch

    import htamp.envs  # noqa: F401
    from htamp.config.motion_env import MotionEnvConfig, MotionTask
    from htamp.config.sim import SimConfig
    from htamp.envs.motion import QuadHover
    from htamp.envs.vec_env import MotionVecEnv

    torch.set_num_threads(threads)
    base = peak_rss_mb()
    sim = SimConfig(**{e: True for e in effects.split("+") if e})
    if kind.startswith("bare pybullet"):
        step, close = _bare_pybullet(wrench=kind.endswith("wrench"))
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
        "mem_mb": peak_rss_mb() - base,
        "calls": calls,
    }


def _same_process_ratio(seconds: float, block: int = 100) -> dict[str, list[float]]:
    """Bare PyBullet (both kinds, see :func:`_bare_pybullet`) and
    ``gym.make("htamp/QuadHover-v0")`` and ``gym.make("htamp/QuadTrack-v0")`` stepped in
    alternating blocks of ``block`` control steps (bare, env, bare) for about
    ``seconds``: every block's rate (control steps/s) and the ratio env / bare of every
    env block against the mean of the bare blocks on either side, so that each ratio
    compares the two under the same load (on a shared machine the load moves within
    seconds)."""
    import gymnasium as gym

    import htamp.envs  # noqa: F401

    bares = {name: _bare_pybullet(wrench=name == "wrench") for name in ("arms", "wrench")}
    made = [gym.make("htamp/QuadHover-v0"), gym.make("htamp/QuadTrack-v0")]
    envs = {"hover": _hover_stepper(made[0]), "track": _zero_action_stepper(made[1])}

    rate = functools.partial(_block_rate, block=block)

    out: dict[str, list[float]] = {}
    before = {name: rate(step) for name, (step, _) in bares.items()}
    end = time.perf_counter() + seconds
    while time.perf_counter() < end or len(out.get("track", [])) < 5:
        for env_name, env_step in envs.items():
            env_rate = rate(env_step)
            out.setdefault(env_name, []).append(env_rate)
            for name, (step, _) in bares.items():
                after = rate(step)
                out.setdefault(name, []).append(before[name])
                ratio = env_rate / ((before[name] + after) / 2)
                out.setdefault(f"{env_name} / {name}", []).append(ratio)
                before[name] = after
    for env in made:
        env.close()
    for _, close in bares.values():
        close()
    return out


def _effect_ratios(seconds: float, block: int = 50) -> dict[str, list[float]]:
    """The raw gymnasium hover env with each aerodynamic effect on (and all three) and
    with none, stepped in alternating blocks (none, effect, none) in one process for
    about ``seconds``: each effect's rate as a fraction of the rate without, one ratio
    per block."""
    from htamp.config.sim import SimConfig
    from htamp.envs.motion import QuadHover

    names = ["ground_effect", "rotor_drag", "downwash"]
    kinds: dict[str, dict[str, bool]] = {name: {name: True} for name in names}
    kinds["all three"] = dict.fromkeys(names, True)
    plain = _hover_stepper(QuadHover())
    steppers = {name: _hover_stepper(QuadHover(sim=SimConfig(**on))) for name, on in kinds.items()}

    rate = functools.partial(_block_rate, block=block)

    ratios: dict[str, list[float]] = {name: [] for name in kinds}
    before, end = rate(plain), time.perf_counter() + seconds
    while time.perf_counter() < end or len(ratios["all three"]) < 5:
        for name, step in steppers.items():
            with_effect, after = rate(step), rate(plain)
            ratios[name].append(with_effect / ((before + after) / 2))
            before = after
    return ratios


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
    rows = [("bare pybullet", 1, ""), ("bare pybullet, one wrench", 1, "")]
    rows += [("gymnasium (raw)", 1, ""), ("gymnasium (gym.make)", 1, "")]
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
        rates = pool.apply(_same_process_ratio, (5 * args.seconds,))
    med = statistics.median
    print(
        f"same process, alternating blocks, median control steps/s: gym.make hover env "
        f"{med(rates['hover']):,.0f}, track env {med(rates['track']):,.0f}; bare PyBullet "
        f"{med(rates['arms']):,.0f} (forces at the arms), {med(rates['wrench']):,.0f} (one wrench)"
    )
    for env_name in ("hover", "track"):
        for name, label in (("arms", "forces at the arms"), ("wrench", "one wrench")):
            q1, median, q3 = statistics.quantiles(rates[f"{env_name} / {name}"], n=4)
            print(
                f"  the {env_name} env at {median:.2f}x bare PyBullet, {label} "
                f"(IQR {q1:.2f}-{q3:.2f}, {len(rates[env_name])} blocks)"
            )
    if args.effects:
        with mp.get_context("spawn").Pool(1) as pool:
            effect = pool.apply(_effect_ratios, (20 * args.seconds,))
        print("gymnasium (raw), alternating blocks in one process: rate with / without")
        for name, ratios in effect.items():
            q1, median, q3 = statistics.quantiles(ratios, n=4)
            print(f"  {name.replace('_', ' '):<14}{median:.2f}x (IQR {q1:.2f}-{q3:.2f})")
    skipped = [n for n in args.sizes if n > args.pybullet_max]
    if skipped:
        print(f"pybullet backend skipped at N = {skipped} (--pybullet-max {args.pybullet_max})")


if __name__ == "__main__":
    main()
