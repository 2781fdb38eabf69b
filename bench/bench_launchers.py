"""Launcher benchmark: one 4-job seed sweep through each Hydra launcher on this machine.

Each row runs ``htamp -m seed=0,1,2,3 <job>`` in a fresh directory with its own SQLite
store, through the basic launcher (one job after the other), joblib, submitit's local
executor and Ray (a head on loopback, inside a network namespace: needs root), and prints
the wall time, the jobs recorded FINISHED and the sweep run's seed statistics. The wall
time includes each launcher's start-up (Ray's head, submitit's processes).

    .venv/bin/python bench/bench_launchers.py                     # the task stage, no flights
    .venv/bin/python bench/bench_launchers.py --job "stages=[]"   # launch overhead alone
"""

from __future__ import annotations

import argparse
import os
import shlex
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from mlflow.tracking import MlflowClient
from table import print_table

#: The Ray head on loopback that tests/tracking/test_scale_out.py also runs its Ray sweep in.
RAY_HEAD = Path(__file__).resolve().parents[1] / "tests" / "tracking" / "ray_local_head.sh"
LAUNCHERS = {
    "basic": [],
    "joblib": ["hydra/launcher=joblib", "hydra.launcher.n_jobs=2"],
    "submitit_local": ["hydra/launcher=submitit_local"],
    "ray": ["hydra/launcher=ray"],
}


def _port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def run(launcher: str, job: list[str], seeds: str, root: Path) -> tuple:
    """One sweep through ``launcher``; returns the table row."""
    cwd = root / launcher
    cwd.mkdir()
    cmd = [sys.executable, "-m", "htamp.cli", "-m", *LAUNCHERS[launcher], f"seed={seeds}", *job]
    env = {k: v for k, v in os.environ.items() if k != "MLFLOW_TRACKING_URI"}
    if launcher == "ray":
        port = _port()
        cmd = [
            "unshare",
            "--net",
            str(RAY_HEAD),
            str(port),
            *cmd,
            f"hydra.launcher.ray.init.address=127.0.0.1:{port}",
        ]
        env["RAY"] = str(Path(sys.executable).parent / "ray")
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, cwd=cwd, env=env, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    if proc.returncode != 0:
        print(proc.stderr[-2000:], file=sys.stderr)
        return (launcher, f"{wall:.1f}", "failed", "", "")
    client = MlflowClient(f"sqlite:///{cwd / 'outputs' / 'mlflow.db'}")
    runs = [r for e in client.search_experiments() for r in client.search_runs([e.experiment_id])]
    jobs = [r for r in runs if r.data.tags.get("htamp.stage") == "pipeline"]
    (sweep,) = [r for r in runs if r.data.tags.get("htamp.stage") == "sweep"]
    done = sum(r.info.status == "FINISHED" for r in jobs)
    m = sweep.data.metrics
    key = "task/dqn/greedy_return"
    stat = (
        f"{m[key + '/mean']:.2f} [{m[key + '/ci95_low']:.2f}, {m[key + '/ci95_high']:.2f}]"
        if key + "/mean" in m
        else "-"
    )
    return (
        launcher,
        f"{wall:.1f}",
        f"{done}/{len(jobs)}",
        len({r.data.tags["htamp.pid"] for r in jobs}),
        stat,
    )


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument(
        "--job", default="stages=[task] uncertainty=none", help="overrides of every job"
    )
    parser.add_argument("--seeds", default="0,1,2,3")
    parser.add_argument("--launchers", default=",".join(LAUNCHERS))
    args = parser.parse_args()
    rows = []
    with tempfile.TemporaryDirectory(prefix="htamp-bench-launchers-") as tmp:
        for launcher in args.launchers.split(","):
            rows.append(run(launcher, shlex.split(args.job), args.seeds, Path(tmp)))
            print(f"{launcher}: {rows[-1][1]} s", file=sys.stderr, flush=True)
    print(f"\n4-job sweep `htamp -m seed={args.seeds} {args.job}`, {os.cpu_count()} CPUs\n")
    print_table(
        ("launcher", "wall s", "jobs finished", "job processes", "greedy return mean [95 % CI]"),
        rows,
    )


if __name__ == "__main__":
    main()
