"""Resume benchmark: ``htamp stages=[motion]`` SIGKILLed part-way, then ``htamp resume=<id>``.

Starts the motion stage (default config unless ``--args`` says otherwise) in a fresh
directory with its own SQLite store, kills it with SIGKILL after ``--kill-after`` seconds,
resumes it by its parent run id and prints the two wall times, the training wall-clock
the checkpoint had saved, the resumed run's status and the motion metrics. With
``--reference`` the same command also runs uninterrupted first, for comparison.

    .venv/bin/python bench/bench_resume.py                       # kill after 120 s
    .venv/bin/python bench/bench_resume.py --reference --seed 1
"""

from __future__ import annotations

import argparse
import os
import shlex
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import torch
from mlflow.tracking import MlflowClient
from table import print_table

METRICS = ("hover/eval/success_rate", "track/eval/rmse_m", "track/eval/rmse_hover_only_m")


def _htamp(cwd: Path, *args: str) -> subprocess.Popen:
    env = {k: v for k, v in os.environ.items() if k != "MLFLOW_TRACKING_URI"}
    return subprocess.Popen(
        [sys.executable, "-m", "htamp.cli", *args],
        cwd=cwd,
        env=env,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
    )


def _runs(cwd: Path) -> dict[str, object]:
    client = MlflowClient(f"sqlite:///{cwd}/outputs/mlflow.db")
    exps = [e.experiment_id for e in client.search_experiments()]
    return {r.data.tags["htamp.stage"]: r for r in client.search_runs(exps)}


def _row(label: str, wall_s: float, cwd: Path, extra: str = "") -> list[str]:
    runs = _runs(cwd)
    metrics = runs["motion"].data.metrics
    status = f"{runs['pipeline'].info.status}/{runs['motion'].info.status}"
    return [
        label,
        f"{wall_s:.0f}",
        extra,
        status,
        *(f"{metrics.get(m, float('nan')):.3f}" for m in METRICS),
    ]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--kill-after", type=float, default=120.0)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--args", default="", help="more overrides, e.g. 'motion.num_envs=512'")
    parser.add_argument("--reference", action="store_true", help="also run uninterrupted")
    opts = parser.parse_args()
    args = ["stages=[motion]", f"seed={opts.seed}", *shlex.split(opts.args)]
    rows = []
    if opts.reference:
        ref = Path(tempfile.mkdtemp(prefix="htamp-bench-resume-ref-"))
        start = time.perf_counter()
        proc = _htamp(ref, *args)
        _, err = proc.communicate()
        if proc.returncode != 0:
            raise SystemExit(err[-2000:])
        rows.append(_row("uninterrupted", time.perf_counter() - start, ref))
    cwd = Path(tempfile.mkdtemp(prefix="htamp-bench-resume-"))
    start = time.perf_counter()
    proc = _htamp(cwd, *args)
    try:
        proc.wait(timeout=opts.kill_after)
        raise SystemExit(f"the run ended before the kill (exit {proc.returncode})")
    except subprocess.TimeoutExpired:
        proc.send_signal(signal.SIGKILL)
        proc.wait()
    killed_s = time.perf_counter() - start
    (run_dir,) = (cwd / "outputs" / "runs").glob("*/*")
    saved = torch.load(run_dir / "resume" / "motion" / "motion.pt", weights_only=True)
    done = [f"{o['name']}" for o in saved["completed"]]
    loop = (saved["current"] or {}).get("loop")
    trained = sum(o["train"]["wall_s"] for o in saved["completed"])
    trained += loop["result"]["wall_s"] if loop else 0.0
    parent_id = _runs(cwd)["pipeline"].info.run_id
    start = time.perf_counter()
    proc = _htamp(cwd, f"resume={parent_id}")
    _, err = proc.communicate()
    if proc.returncode != 0:
        raise SystemExit(err[-2000:])
    resumed_s = time.perf_counter() - start
    rows.append(
        [
            f"killed at {killed_s:.0f} s",
            f"{killed_s:.0f}",
            f"checkpoint: {trained:.0f} s trained, stages done: {', '.join(done) or '-'}",
            "-",
            "",
            "",
            "",
        ]
    )
    extra = f"total {killed_s + resumed_s:.0f} s"
    if opts.reference:  # the target: no more than the time the run had left, plus 30 s
        left = float(rows[0][1]) - killed_s
        extra += f"; uninterrupted had {left:.0f} s left (+30 s: {left + 30:.0f})"
    rows.append(_row("resumed", resumed_s, cwd, extra))
    print_table(["run", "wall s", "", "status", *METRICS], rows)


if __name__ == "__main__":
    main()
