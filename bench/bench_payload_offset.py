"""Hover with an object gripped off-centre: success and final error against the offset.

A mission's suction grip catches an object where it touches, often a centimetre or two
from the body centre; the object's weight then twists the robot (5 g at 2 cm: about
1 mN m, a fifth of the cf2x's roll authority near hover). This flies each policy's
hover (the composed hover stage's starts, torch backend, 256 episodes) carrying a 5 g
payload held at each distance from the body centre, in a direction drawn per robot
(``motion.randomize.payload_offset_m`` at a single value), and prints success and final
error per distance.

    .venv/bin/python bench/bench_payload_offset.py                       # the shipped policy
    .venv/bin/python bench/bench_payload_offset.py --policy a.pt b.pt --offsets 0 0.01 0.02 0.03
"""

from __future__ import annotations

import argparse
import dataclasses
from pathlib import Path

import torch
from table import composed_config, motion_groups, print_table

from htamp.config.motion import RandomizationConfig
from htamp.learn.policy import load_policy
from htamp.motion.evaluate import evaluate_hovers
from htamp.motion.pretrained import PACKAGED_POLICY
from htamp.motion.training_env import stage_env_config


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--policy", nargs="+", default=[str(PACKAGED_POLICY)])
    parser.add_argument("--offsets", type=float, nargs="+", default=[0.0, 0.01, 0.02, 0.03])
    parser.add_argument("--payload", type=float, default=0.005, help="payload mass (kg)")
    parser.add_argument("--episodes", type=int, default=256)
    parser.add_argument("--seed", type=int, default=7)
    args = parser.parse_args()
    torch.set_num_threads(1)
    motion, robot, sim, _ = motion_groups(composed_config([]))
    env = stage_env_config(motion.env, "htamp/QuadHover-v0")
    rows = []
    for path in args.policy:
        policy = load_policy(path)
        row: list[object] = [Path(path).name]
        for offset in args.offsets:
            draws = RandomizationConfig(payload_kg=[0.0, 0.0], payload_offset_m=[offset, offset])
            result = evaluate_hovers(
                policy,
                dataclasses.replace(env, observation=policy.observation),
                robot,
                sim,
                motion.eval,
                [args.payload],
                episodes=args.episodes,
                backend="torch",
                seed=args.seed,
                randomize=draws,
            )[0]
            row.append(f"{result.success_rate:.2f} ({result.final_error_m:.3f} m)")
        rows.append(row)
    print_table(["policy", *(f"{1000 * o:g} mm" for o in args.offsets)], rows)


if __name__ == "__main__":
    main()
