"""Task-level benchmark: model size, value iteration, DQN training time and optimality gap.

Runs the whole task stage (:func:`htamp.task.solve.run_task_planning`) with the
default ``TaskConfig`` (its DQN settings scaled to each model by
:func:`htamp.plan.size.dqn_for_model`) on both paper settings with and without uncertainty, plus a
three-robot and a three-table scenario, and prints one row per run, with the
heuristic planner's gap beside the DQN's. Targets for the
paper settings: greedy DQN within 1 % of V*, trained in at most 60 s on a 2-core CPU.

    .venv/bin/python bench/bench_task.py                 # seed 0, artifacts in a temp dir
    .venv/bin/python bench/bench_task.py --seeds 0 1 2 --out outputs/bench_task
    .venv/bin/python bench/bench_task.py --scenarios three_tables --uncertainty fixed --seeds 0 1 2
    .venv/bin/python bench/bench_task.py --paper-only --seeds 0 1 2 --set dqn.batch_size=512
"""

from __future__ import annotations

import argparse
import tempfile
from pathlib import Path

import torch
from table import print_table, with_overrides

from htamp.config.scenario_file import load_scenario_file
from htamp.config.task import TaskConfig, UncertaintyConfig, UncertaintyKind
from htamp.task.solve import run_task_planning

REPO = Path(__file__).resolve().parents[1]
PAPER = [REPO / "scenarios/paper_setting_a.yaml", REPO / "scenarios/paper_setting_b.yaml"]
EXTRA = [REPO / "tests/data/three_robots.yaml", REPO / "tests/data/three_tables.yaml"]
COLUMNS = (
    "scenario",
    "uncert.",
    "seed",
    "states",
    "joint a.",
    "build s",
    "VI s",
    "V*",
    "E[steps]",
    "DQN s",
    "greedy",
    "gap %",
    "success",
    "heuristic gap %",
)


def run(path: Path, kind: str, seed: int, out: Path, overrides: list[str]) -> tuple:
    """One task stage; returns the table row."""
    scenario = load_scenario_file(path).scenario
    res = run_task_planning(
        scenario,
        with_overrides(TaskConfig, overrides),
        UncertaintyConfig(kind=UncertaintyKind(kind)),
        seed,
        out / f"{scenario.name}_{kind}_{seed}",
    )
    m, info = res["metrics"], res["info"]
    return (
        scenario.name,
        kind,
        seed,
        info["states"],
        info["joint_actions"],
        f"{info['build_s']:.2f}",
        f"{info['vi_s']:.4f}",
        f"{m['task/vi/optimal_return']:.3f}",
        f"{info['optimal_expected_steps']:.2f}",
        f"{info['dqn_wall_s']:.1f}",
        f"{m['task/dqn/greedy_return']:.3f}",
        f"{100 * m['task/dqn/optimality_gap']:.3f}",
        f"{m['task/dqn/success_rate']:.3f}",
        f"{100 * m['task/heuristic/optimality_gap']:.3f}",
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, nargs="+", default=[0])
    parser.add_argument("--out", type=Path, default=None, help="keep the artifacts here")
    parser.add_argument(
        "--paper-only", action="store_true", help="skip the 3-robot and 3-table scenarios"
    )
    parser.add_argument(
        "--scenarios", nargs="+", default=None, help="run only these (file names without .yaml)"
    )
    parser.add_argument("--uncertainty", nargs="+", default=["none", "fixed"])
    parser.add_argument(
        "--set",
        dest="overrides",
        nargs="+",
        default=[],
        metavar="KEY=VALUE",
        help="override TaskConfig fields, e.g. dqn.batch_size=512",
    )
    args = parser.parse_args()
    paths = PAPER + ([] if args.paper_only else EXTRA)
    if args.scenarios:
        paths = [p for p in paths if p.stem in args.scenarios]
    torch.set_num_threads(1)
    with tempfile.TemporaryDirectory() as tmp:
        out = args.out or Path(tmp)
        rows = []
        for path in paths:
            for kind in args.uncertainty:
                for seed in args.seeds:
                    rows.append(run(path, kind, seed, out, args.overrides))
                    print(f"done: {rows[-1][0]} {kind} seed {seed}", flush=True)
        print()
        print_table(COLUMNS, rows)
        print(f"\noverrides: {' '.join(args.overrides) or 'none'}")


if __name__ == "__main__":
    main()
