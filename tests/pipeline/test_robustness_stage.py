"""The robustness stage through the ``htamp`` command: metrics, table and plot in MLflow."""

from __future__ import annotations

import json
from pathlib import Path

SMALL = (
    "robustness.mass_error=[0.1]",
    "robustness.inertia_error=[]",
    "robustness.thrust_error=[]",
    "robustness.motor_lag_s=[0.05]",
    "robustness.latency_steps=[]",
    "robustness.noise_scale=[]",
    "robustness.draws=1",
    "robustness.hover_episodes=8",
    "motion.eval.track_phases=1",
)


def test_the_stage_records_the_envelope_of_the_policy_and_the_controllers(
    htamp, tmp_path: Path, mlflow_runs
) -> None:
    proc = htamp("stages=[robustness]", "motion=pretrained", *SMALL)
    assert proc.returncode == 0, proc.stderr[-3000:]
    runs = {r.data.tags["htamp.stage"]: r for r in mlflow_runs(tmp_path / "outputs" / "mlflow.db")}
    metrics = runs["robustness"].data.metrics
    for who in ("", "pid/", "geometric/"):
        for case in ("nominal", "mass_error_0.1", "motor_lag_s_0.05", "all"):
            for name in ("hover_success_rate", "hover_final_error_m", "track_rmse_m"):
                assert f"robustness/{who}{case}/{name}" in metrics
    assert metrics["robustness/nominal/hover_success_rate"] >= 0.9
    all_rate = metrics["robustness/all/hover_success_rate"]
    assert f"robustness/all/hover_success_rate {all_rate:.4g}" in proc.stdout  # the summary's
    (out,) = (tmp_path / "outputs" / "runs").glob("*/*/robustness")
    rows = json.loads((out / "robustness.json").read_text())["rows"]
    assert len(rows) == 4 * 3
    assert (out / "robustness.png").stat().st_size > 10_000
    assert "| nominal |" in (out / "robustness.md").read_text()


def test_the_stage_without_a_policy_is_refused_before_any_run(htamp, tmp_path: Path) -> None:
    proc = htamp("stages=[robustness]", *SMALL)
    assert proc.returncode == 2
    (line,) = proc.stderr.strip().splitlines()
    assert "robustness.controllers: 'policy'" in line and "motion=pretrained" in line
    assert not (tmp_path / "outputs" / "mlflow.db").exists()
