"""Mission benchmark: measured uncertainty, task policy and N missions per scenario.

For each scenario runs the real pipeline, ``htamp stages=[task,mission]
uncertainty=measured`` with the shipped motion policy (or ``--policy``), and prints the
measured probabilities (p_collision split into its situations, and the move pairs the
task model does not put at risk), the task policy's gap to V* and the missions' success
rate, steps, collisions, pick failures and time.
Target: success >= 90 % over 20 missions per scenario.

    .venv/bin/python bench/bench_mission.py                         # both paper settings, 20 missions
    .venv/bin/python bench/bench_mission.py --controller pid        # the PID baseline
    .venv/bin/python bench/bench_mission.py --controller policy_h   # the policy's C header in the loop
    .venv/bin/python bench/bench_mission.py --policy <run id or policy.pt> --missions 50
    .venv/bin/python bench/bench_mission.py --scenarios three_tables three_robots
    .venv/bin/python bench/bench_mission.py --policy <policy.pt> mission.trim.gain=0   # the raw policy

Trailing ``key=value`` arguments are passed to ``htamp`` as overrides. ``late`` counts,
per mission, the robot actions still busy at the step time limit (they failed);
``failed`` lists why the missions that failed ended.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from table import print_table

from htamp.config.mission import ControllerKind

COLUMNS = (
    "scenario",
    "controller",
    "p_pick",
    "p_drop",
    "p_move",
    "p_coll (opposite / converging / one table)",
    "other move pairs: collided/trials",
    "estimate s",
    "V*",
    "DQN gap %",
    "missions",
    "success",
    "steps",
    "collisions",
    "pick fail.",
    "late",
    "failed",
    "mission s",
    "wall s",
)


def run(
    scenario: str,
    controller: str,
    policy: str,
    missions: int,
    seed: int,
    out: Path,
    overrides: list[str],
) -> tuple:
    """One ``htamp`` invocation; returns the table row."""
    run_dir = out / scenario
    cmd = [
        sys.executable,
        "-m",
        "htamp.cli",
        "stages=[task,mission]",
        "uncertainty=measured",
        f"scenario={scenario}",
        f"mission.controller={controller}",
        f"motion.pretrained={policy}",
        f"mission.missions={missions}",
        f"seed={seed}",
        "tracking=none",
        "mission.video=false",
        f"hydra.run.dir={run_dir}",
        *overrides,
    ]
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    if proc.returncode != 0:
        raise SystemExit(f"{' '.join(cmd)} failed:\n{proc.stderr[-2000:]}")
    est = json.loads((run_dir / "uncertainty" / "uncertainty_measured.json").read_text())
    task = json.loads((run_dir / "task" / "task_summary.json").read_text())
    mission = json.loads((run_dir / "mission" / "mission_summary.json").read_text())
    p, m, tm = est["probabilities"], mission["metrics"], task["metrics"]
    coll = est["p_collision"]
    situations = [
        f"{coll[k]['value']:.3f}" if k in coll else "-"
        for k in ("opposite_moves", "converging_moves", "one_table")
    ]
    return (
        scenario,
        controller,
        f"{p['p_pick']:.3f}",
        f"{p['p_drop']:.3f}",
        f"{p['p_move']:.3f}",
        f"{p['p_collision']:.3f} ({' / '.join(situations)})",
        ", ".join(f"{k} {v['successes']}/{v['trials']}" for k, v in coll["other_moves"].items()),
        f"{est['wall_s']:.0f}",
        f"{tm['task/vi/optimal_return']:.3f}",
        f"{100 * tm['task/dqn/optimality_gap']:.2f}",
        missions,
        f"{m['mission/success_rate']:.2f}",
        f"{m['mission/steps']:.1f}",
        f"{m['mission/collisions']:.2f}",
        f"{m['mission/pick_failures']:.2f}",
        f"{sum(r['timed_out'] for r in mission['missions']) / len(mission['missions']):.2f}",
        "; ".join(f"{r['mission']}: {r['reason']}" for r in mission["missions"] if not r["success"])
        or "-",
        f"{m['mission/wall_s']:.1f}",
        f"{wall:.0f}",
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenarios", nargs="+", default=["paper_setting_a", "paper_setting_b"])
    parser.add_argument("--controller", choices=[k.value for k in ControllerKind], default="policy")
    parser.add_argument(
        "--policy", default="package", help="motion.pretrained: package, a policy file or a run id"
    )
    parser.add_argument("--missions", type=int, default=20)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", type=Path, default=None, help="keep the run directories here")
    parser.add_argument("overrides", nargs="*", help="htamp overrides, e.g. mission.trim.gain=0")
    args = parser.parse_args()
    # overrides written after --scenarios land in its list: a scenario name has no "="
    args.overrides += [s for s in args.scenarios if "=" in s]
    args.scenarios = [s for s in args.scenarios if "=" not in s] or parser.get_default("scenarios")
    with tempfile.TemporaryDirectory() as tmp:
        out = args.out or Path(tmp)
        rows = [
            run(s, args.controller, args.policy, args.missions, args.seed, out, args.overrides)
            for s in args.scenarios
        ]
    print_table(COLUMNS, rows)


if __name__ == "__main__":
    main()
