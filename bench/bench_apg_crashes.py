"""How APG's hover stage flies before it hovers: how episodes end after w windows of training.

Trains ``motion=apg``'s hover stage (the composed config, ``--robots`` robots, one torch
thread) window by window and, after each of ``--at`` windows, flies ``--fly`` fresh robots
of the same stage (another seed, no gradient, 240 control steps) with the actor of that
moment. Printed per checkpoint: the share of robots whose first episode ended early, how
(a flip past the stage's tilt limit, or leaving the workspace), its median control step,
and the median speed, tilt and absolute Euler rates (roll, pitch, yaw) of the state it
ended in. After the first window it also prints how far that one Adam step moved the
actor's output along the four rotor patterns (collective thrust, roll, pitch and yaw
torque: each pattern is the sign of the mixer's column), next to the untrained output.

    .venv/bin/python bench/bench_apg_crashes.py
    .venv/bin/python bench/bench_apg_crashes.py --seed 1 --at 0 1 10 50 100 150 off_policy.final_layer_init=0
"""

from __future__ import annotations

import argparse
import math

import torch
from bench_apg_window import hover_loop
from bench_motion import default_setup
from table import with_overrides

from htamp.motion.training_env import make_training_env, stage_env_config
from htamp.sim.params import QuadParams

STEPS = 240
"""Control steps each fresh robot flies (5 s at 48 Hz)."""
PATTERNS = ("collective", "roll", "pitch", "yaw")


def rotor_patterns(robot, sim) -> torch.Tensor:
    """(4, R) each wrench component's sign pattern over the rotors, unit mean per rotor."""
    mixer = torch.as_tensor(QuadParams.from_config(robot, sim).mixer, dtype=torch.float32)
    return mixer.sign().T / mixer.shape[0]


def endings(actor, motion, robot, sim, robots: int, seed: int) -> str:
    """How the first episodes of ``robots`` fresh robots flown by ``actor`` ended."""
    m = with_overrides(motion, ["progress=false", f"num_envs={robots}"])
    env = make_training_env(m, stage_env_config(m.env, "htamp/QuadHover-v0"), robot, sim, seed)
    limit = math.radians(m.env.termination.max_tilt_deg)
    obs = env.get_observations()["policy"]
    first = torch.full((robots,), -1)
    final = torch.zeros(robots, 12)
    with torch.no_grad():
        for t in range(STEPS):
            td, _, done, extras = env.step(actor(obs))
            new = done.bool() & ~extras["time_outs"].bool() & (first < 0)
            first[new] = t
            final[new] = extras["final_observation"][new, :12]
            obs = td["policy"]
    ended = first >= 0
    if not ended.any():
        return "no episode ended early"
    f = final[ended]  # error state: position, attitude, velocity, Euler rates (target: level)
    tilt = torch.arccos((f[:, 3].cos() * f[:, 4].cos()).clamp(-1, 1))
    flips = float((tilt >= limit - 1e-3).float().mean())
    rates = f[:, 9:12].abs().median(0).values.tolist()
    return (
        f"ended early {float(ended.float().mean()):.2f} (flips {flips:.2f}, exits {1 - flips:.2f}), "
        f"median step {int(first[ended].median())}, speed {float(f[:, 6:9].norm(dim=1).median()):.2f} m/s, "
        f"tilt {math.degrees(float(tilt.median())):.0f} deg, "
        f"|Euler rates| {rates[0]:.2f} / {rates[1]:.2f} / {rates[2]:.2f} rad/s"
    )


def main() -> None:
    """Parse arguments, train, fly at each checkpoint, print."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--robots", type=int, default=1024, help="training robots")
    parser.add_argument("--fly", type=int, default=512, help="fresh robots flown per checkpoint")
    parser.add_argument("--at", type=int, nargs="+", default=[0, 1, 3, 10, 30, 60, 100, 130, 160])
    parser.add_argument("overrides", nargs="*", help="MotionConfig dot-list, e.g. apg.horizon=32")
    args = parser.parse_args()
    torch.set_num_threads(1)
    motion, robot, sim, _ = default_setup(["motion=apg"])
    motion = with_overrides(motion, args.overrides)
    loop = hover_loop(motion, robot, sim, [f"num_envs={args.robots}"], args.seed)
    actor = loop.learner.actor
    probe = loop.env.get_observations()["policy"].detach().clone()
    patterns = rotor_patterns(robot, sim)
    with torch.no_grad():
        untrained = (actor(probe) @ patterns.T).mean(0).tolist()
    windows = 0
    for target in sorted(args.at):
        while windows < target:
            loop.window()
            windows += 1
            if windows == 1:
                with torch.no_grad():
                    after = (actor(probe) @ patterns.T).mean(0).tolist()
                steps = (
                    f"{p} {b:+.4f} -> shift {a - b:+.4f}"
                    for p, b, a in zip(PATTERNS, untrained, after, strict=True)
                )
                print("first step, mean output along " + ", ".join(steps), flush=True)
        line = endings(actor, motion, robot, sim, args.fly, args.seed + 777)
        print(f"after {windows:4d} windows: {line}", flush=True)


if __name__ == "__main__":
    main()
