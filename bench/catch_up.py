"""How fast a controller catches up with the 4 m/s target from the at-rest start.

The tracking evaluation starts the robot at rest on a target that already moves, and its
RMSE window opens after the transient (``motion.eval``). This flies the 8 reported and the
24 held-out start angles together on the torch backend and prints, for the geometric
controller (``mission.geometric``) and each policy file, the median distance to the target
at a few times after the start, the median and worst RMSE over the window, and how many
starts are still more than 1 m behind when the window opens.

    .venv/bin/python bench/catch_up.py                                  # the shipped policy
    .venv/bin/python bench/catch_up.py outputs/runs/*/*/motion/policy.pt
    .venv/bin/python bench/catch_up.py seed0=runs/a/policy.pt seed1=runs/b/policy.pt
    .venv/bin/python bench/catch_up.py --set motion.env.track.speed=3.0 <policy.pt>
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
from table import composed, print_table

from htamp.learn.policy import load_policy
from htamp.mission.geometric import GeometricController
from htamp.motion.evaluate import ControllerSpec, circle_phases, evaluate_track
from htamp.motion.pretrained import PACKAGED_POLICY
from htamp.sim.params import QuadParams

TIMES_S = (0.25, 0.5, 1.0, 2.0)


def row(name: str, controller, motion, robot, sim) -> list:
    """One controller's catch-up figures (see the module docstring)."""
    ev = motion.eval
    phases = [a for o in (0.0, 0.25, 0.5, 0.75) for a in circle_phases(ev.track_phases, o)]
    result = evaluate_track(controller, motion.env, robot, sim, ev, phases=phases, backend="torch")
    dt = QuadParams.from_config(robot, sim).control_dt
    dist = np.linalg.norm(result.positions - result.targets, axis=-1)  # (T + 1, N)
    at = [float(np.median(dist[min(round(t / dt), len(dist) - 1)])) for t in TIMES_S]
    opened = dist[result.window[0]]
    rmse = np.asarray(result.rmse_m)
    return [
        name,
        *(f"{d:.3f}" for d in at),
        f"{opened.max():.2f}",
        int((opened > 1.0).sum()),
        f"{np.median(rmse):.3f}",
        f"{rmse.max():.3f}",
    ]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "policies", nargs="*", help="policy files, or LABEL=FILE (default: the shipped one)"
    )
    parser.add_argument("--set", action="append", default=[], help="an htamp override")
    opts = parser.parse_args()
    motion, robot, sim, mission = composed(opts.set)
    params = QuadParams.from_config(robot, sim)
    geometric = ControllerSpec(
        lambda n: GeometricController(params, mission.geometric, n), "geometric"
    )
    rows = [row("geometric", geometric, motion, robot, sim)]
    for arg in opts.policies or [f"shipped policy={PACKAGED_POLICY}"]:
        name, _, path = arg.rpartition("=") if not Path(arg).is_file() else ("", "", arg)
        rows.append(row(name or path, load_policy(path), motion, robot, sim))
    print(f"32 starts at {motion.env.track.speed:g} m/s, median distance to the target (m):")
    print_table(
        [
            "controller",
            *(f"{t:g} s" for t in TIMES_S),
            "worst at window",
            "> 1 m at window",
            "median RMSE",
            "worst RMSE",
        ],
        rows,
    )


if __name__ == "__main__":
    main()
