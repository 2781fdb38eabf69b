"""``htamp stages=[export] motion=pretrained``: the files, their checks, and the MLflow
model served from the run by ``runs:/<id>/motion_policy``."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import torch

from htamp.learn.policy import load_policy
from htamp.motion.export_check import TOLERANCE, random_error_states
from htamp.motion.pretrained import PACKAGED_POLICY


def test_export_stage_writes_checked_models_served_from_the_run(
    htamp, tmp_path: Path, mlflow_runs
) -> None:
    proc = htamp("stages=[export]", "motion=pretrained")
    assert proc.returncode == 0, proc.stderr
    db = tmp_path / "outputs" / "mlflow.db"
    run = {r.data.tags["htamp.stage"]: r for r in mlflow_runs(db)}["export"]
    metrics = run.data.metrics
    for name in ("onnx", "mlflow", "c"):
        assert 0 <= metrics[f"export/{name}_max_abs_error"] <= TOLERANCE
    assert metrics["export/c_forward_us"] > 0
    # policy.h compiled and flown in the loop: the torch actor's flights, side by side
    for key in ("hover/eval/success_rate", "hover/eval/final_error_m", "track/eval/rmse_m"):
        flown, torch_value = metrics[f"export/policy_h/{key}"], metrics[f"export/torch/{key}"]
        assert f"{flown:.4g}" == f"{torch_value:.4g}", key
    assert metrics["export/torch/hover/eval/success_rate"] >= 0.95
    assert metrics["export/policy_h/max_metric_difference"] < 1e-3
    (out,) = (tmp_path / "outputs" / "runs").glob("*/*/export")
    assert {p.name for p in out.iterdir()} >= {
        "policy.onnx",
        "policy.h",
        "motion_policy",
        "export_check.json",
    }
    assert json.loads((out / "export_check.json").read_text())["states"] == 1000
    header = (out / "policy.h").read_text()
    assert "action_mapping: rotor rpm = hover_rpm * (1 + action_range * a)" in header

    import mlflow.pyfunc

    mlflow.set_tracking_uri(f"sqlite:///{db}")
    try:
        model = mlflow.pyfunc.load_model(f"runs:/{run.info.run_id}/motion_policy")
        shipped = load_policy(PACKAGED_POLICY)
        x = random_error_states(200, shipped.spec["obs_dim"], seed=5)
        served = model.predict(x)
        served = served["rotor_commands"] if isinstance(served, dict) else served
        with torch.no_grad():
            expected = shipped.actor(torch.from_numpy(x)).numpy()
        assert np.abs(np.asarray(served) - expected).max() <= TOLERANCE
        assert "action_mapping" in model.metadata.metadata
    finally:
        mlflow.set_tracking_uri(None)


def test_export_without_a_motion_policy_fails_before_any_run(htamp, tmp_path: Path) -> None:
    for stages in ("stages=[export]", "stages=[export,motion]"):
        proc = htamp(stages, "uncertainty=none")
        assert proc.returncode == 2
        (line,) = proc.stderr.strip().splitlines()
        assert "stages=[motion,export]" in line and "motion=pretrained" in line
    assert not (tmp_path / "outputs" / "mlflow.db").exists()
