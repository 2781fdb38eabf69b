"""Tune the geometric controller's loop frequencies, then report it beside the learned policy.

How the defaults of ``mission.geometric`` were chosen: a grid over the position and
attitude loops' natural frequencies and the position loop's damping ratio is flown on the torch backend at the
contract's 4 m/s circle from 24 start angles that lie between the 8 reported ones (as the
learned policy's promotion checks do), plus a 64-episode hover check; the pair with the
lowest tracking RMSE among those that hover >= 98 % wins (a robot that drops from a
tenth of its hovers misses picks; the learned policy and the PID hover >= 99 %). The winner and the learned
policy (``--policy``, default the shipped one) are then evaluated the reported way, in
PyBullet: tracking RMSE at 4 and 2 m/s (angle 0, the contract's robot, and 8 start
angles), hover success and final error over 100 episodes, with and without the 5 g
payload.

    .venv/bin/python tools/tune_geometric.py            # grid, then the comparison table
    .venv/bin/python tools/tune_geometric.py --no-grid  # the configured gains only
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
import time
from pathlib import Path

# The benchmarks' shared helpers (tables, the composed config) live in bench/table.py.
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "bench"))

from table import composed, print_table

from htamp.config.mission import GeometricConfig
from htamp.config.motion import MotionConfig
from htamp.config.robot import RobotConfig
from htamp.config.sim import SimConfig
from htamp.learn.policy import load_policy
from htamp.mission.geometric import GeometricController
from htamp.motion.evaluate import (
    ControllerSpec,
    circle_phases,
    evaluate_hover,
    evaluate_track,
)
from htamp.motion.pretrained import PACKAGED_POLICY
from htamp.sim.params import QuadParams

POS_FREQS = (3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 10.0)
ATT_FREQS = (20.0, 25.0, 30.0, 40.0)
DAMPINGS = (0.7, 0.9, 1.2)
HOVER_FLOOR = 0.98


def _spec(cfg: GeometricConfig, robot: RobotConfig, sim: SimConfig) -> ControllerSpec:
    params = QuadParams.from_config(robot, sim)
    return ControllerSpec(lambda n: GeometricController(params, cfg, n), "geometric")


def _at_speed(env, speed: float):
    return dataclasses.replace(env, track=dataclasses.replace(env.track, speed=speed))


def grid(motion: MotionConfig, robot: RobotConfig, sim: SimConfig) -> GeometricConfig:
    """The grid search of the module docstring; prints every point."""
    env, ev = motion.env, motion.eval
    held_out = [a for o in (0.25, 0.5, 0.75) for a in circle_phases(ev.track_phases, o)]
    rows, best = [], None
    points = [(wp, wa, zp) for wp in POS_FREQS for wa in ATT_FREQS for zp in DAMPINGS]
    for wp, wa, zp in points:
        cfg = GeometricConfig(pos_freq=wp, att_freq=wa, pos_damping=zp)
        spec = _spec(cfg, robot, sim)
        hover = evaluate_hover(spec, env, robot, sim, ev, episodes=64, backend="torch", seed=7)
        rmse = evaluate_track(spec, env, robot, sim, ev, phases=held_out, backend="torch")
        rows.append([wp, wa, zp, f"{hover.success_rate:.2f}", f"{rmse.mean_rmse_m:.3f}"])
        if hover.success_rate >= HOVER_FLOOR and (best is None or rmse.mean_rmse_m < best[0]):
            best = (rmse.mean_rmse_m, cfg)
    print_table(
        ["w_pos", "w_att", "z_pos", "hover (torch)", "4 m/s RMSE, 24 held-out starts"], rows
    )
    if best is None:
        raise SystemExit(f"no grid point hovers >= {HOVER_FLOOR:.0%}")
    c = best[1]
    print(f"chosen: pos_freq={c.pos_freq}, att_freq={c.att_freq}, pos_damping={c.pos_damping}\n")
    return best[1]


def report(name: str, policy, motion: MotionConfig, robot: RobotConfig, sim: SimConfig) -> list:
    """The reported evaluation (PyBullet) of one controller or policy."""
    env, ev = motion.env, motion.eval
    start = time.perf_counter()
    row = [name]
    for speed in (4.0, 2.0):
        at = _at_speed(env, speed)
        one = evaluate_track(policy, at, robot, sim, ev)
        eight = evaluate_track(policy, at, robot, sim, ev, phases=circle_phases(ev.track_phases))
        row += [f"{one.mean_rmse_m:.3f}", f"{eight.mean_rmse_m:.3f}"]
    for kg in (0.0, ev.payload_kg):
        hover = evaluate_hover(policy, env, robot, sim, ev, payload_kg=kg)
        row += [f"{hover.success_rate:.2f}", f"{100 * hover.final_error_m:.1f}"]
    return [*row, f"{time.perf_counter() - start:.0f}"]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--no-grid", action="store_true", help="evaluate mission.geometric as set")
    parser.add_argument("--policy", default=str(PACKAGED_POLICY), help="learned policy file")
    parser.add_argument(
        "overrides", nargs="*", help="htamp overrides, e.g. motion.env.track.radius=1.0"
    )
    opts = parser.parse_args()
    motion, robot, sim, mission = composed(opts.overrides)
    cfg = mission.geometric if opts.no_grid else grid(motion, robot, sim)
    rows = [
        report(
            f"geometric ({cfg.pos_freq:g}/{cfg.att_freq:g} rad/s, {cfg.pos_damping:g})",
            _spec(cfg, robot, sim),
            motion,
            robot,
            sim,
        ),
        report("learned policy", load_policy(opts.policy), motion, robot, sim),
    ]
    print_table(
        [
            "controller",
            "4 m/s RMSE m",
            "4 m/s, 8 starts",
            "2 m/s RMSE m",
            "2 m/s, 8 starts",
            "hover",
            "final err cm",
            "hover 5 g",
            "final err 5 g cm",
            "wall s",
        ],
        rows,
    )


if __name__ == "__main__":
    main()
