"""Task planning as the warehouse grows: model size, exact solution, DQN, heuristic, latency.

For each (robots, tables, objects) a ring warehouse (:func:`htamp.config.scenario_grid.ring_scenario`)
goes through the task stage with the default ``TaskConfig`` (``uncertainty=none`` or
``fixed``): enumerated and solved by value iteration where its state bound is at most
``max_states`` (5,000,000), else sampled. One row each, run in its own process so that its peak
memory is its own: states (exact, or the bound ``<= N``), value-iteration seconds, DQN
training seconds, the greedy DQN's and the heuristic's return (exact against V* where
enumerated, else the mean of ``task.eval_episodes`` simulated episodes with its 95 %
interval), the DQN's simulated success rate, and the task policy's decision latency
(one observation to one joint action, median of 500 calls on one thread).

    .venv/bin/python bench/bench_task_scale.py                        # the default grid
    .venv/bin/python bench/bench_task_scale.py --sizes 3x3x12 4x4x16 --uncertainty fixed
    .venv/bin/python bench/bench_task_scale.py --sizes 3x3x12 --set dqn.guided_exploration=0.5

``--set key=value ...`` overrides :class:`htamp.config.task.TaskConfig`.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import torch
from table import print_table, with_overrides

from htamp.config.scenario import parse_scenario
from htamp.config.scenario_grid import ring_scenario
from htamp.config.task import TaskConfig, UncertaintyConfig, UncertaintyKind
from htamp.learn.dqn import QNetwork, greedy_actions
from htamp.plan.size import model_size
from htamp.task.solve import run_task_planning
from htamp.tracking.provenance import peak_rss_mb

SIZES = ["2x2x6", "3x2x6", "2x3x6", "3x3x6", "2x4x8", "3x3x12", "4x4x16"]
COLUMNS = (
    "robots x tables x objects",
    "uncert.",
    "states",
    "joint a.",
    "VI s",
    "DQN s",
    "V*",
    "DQN return",
    "heuristic return",
    "DQN success",
    "ms / decision",
    "peak MB",
    "wall s",
)


def one(size: str, kind: str, seed: int, overrides: list[str]) -> dict:
    """The task stage on one warehouse; returns the row's values."""
    robots, tables, objects = map(int, size.split("x"))
    scenario = parse_scenario(ring_scenario(robots, tables, objects), size)
    task: TaskConfig = with_overrides(TaskConfig, overrides)
    start = time.perf_counter()
    with tempfile.TemporaryDirectory() as tmp:
        res = run_task_planning(
            scenario, task, UncertaintyConfig(kind=UncertaintyKind(kind)), seed, Path(tmp)
        )
        saved = torch.load(Path(tmp) / "task_dqn.pt", weights_only=True)
    wall = time.perf_counter() - start
    m, info = res["metrics"], res["info"]
    q = QNetwork(
        saved["obs_dim"], saved["num_actions"], saved["hidden_sizes"], saved.get("factors")
    ).eval()
    q.load_state_dict(saved["state_dict"])
    obs = torch.rand(1, saved["obs_dim"])
    times = []
    for _ in range(500):
        t0 = time.perf_counter()
        greedy_actions(q, obs)
        times.append(time.perf_counter() - t0)
    exact = info["model"] == "exact"

    def ret(name: str) -> str:
        if exact:
            key = "task/dqn/greedy_return" if name == "dqn" else "task/heuristic/exact_return"
            return f"{m[key]:.2f}"
        low, high = m[f"task/{name}/sim_return_ci95_low"], m[f"task/{name}/sim_return_ci95_high"]
        return f"{m[f'task/{name}/sim_return']:.2f} ({low:.1f}-{high:.1f})"

    return {
        "row": [
            size,
            kind,
            f"{info['states']:,}" if exact else f"<= {model_size(scenario).states_bound:.2g}",
            info["joint_actions"],
            f"{info['vi_s']:.2f}" if exact else "-",
            f"{info['dqn_wall_s']:.0f}",
            f"{m['task/vi/optimal_return']:.2f}" if exact else "-",
            ret("dqn"),
            ret("heuristic"),
            f"{m['task/dqn/success_rate']:.3f}",
            f"{1e3 * sorted(times)[len(times) // 2]:.3f}",
            f"{peak_rss_mb():.0f}",
            f"{wall:.0f}",
        ]
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", nargs="+", default=SIZES, help="ROBOTSxTABLESxOBJECTS")
    parser.add_argument("--uncertainty", nargs="+", default=["none", "fixed"])
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--one", default=None, help=argparse.SUPPRESS)
    parser.add_argument(
        "--set",
        dest="overrides",
        nargs="+",
        default=[],
        help="TaskConfig dot-list, e.g. max_states=1000000",
    )
    args = parser.parse_args()
    torch.set_num_threads(1)
    if args.one:
        size, kind = args.one.split(",")
        print(json.dumps(one(size, kind, args.seed, args.overrides)))
        return
    rows = []
    for size in args.sizes:
        for kind in args.uncertainty:
            cmd = [sys.executable, __file__, "--one", f"{size},{kind}", "--seed", str(args.seed)]
            cmd += ["--set", *args.overrides] if args.overrides else []
            out = subprocess.run(cmd, capture_output=True, text=True, check=False)
            if out.returncode:
                print(out.stderr[-2000:], file=sys.stderr)
                rows.append([size, kind] + ["failed"] * (len(COLUMNS) - 2))
            else:
                rows.append(json.loads(out.stdout.strip().splitlines()[-1])["row"])
            print("done:", " ".join(map(str, rows[-1])), flush=True)
    print()
    print_table(COLUMNS, rows)
    print(f"\noverrides: {' '.join(args.overrides) or 'none'}")


if __name__ == "__main__":
    main()
