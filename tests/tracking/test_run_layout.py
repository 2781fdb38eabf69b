"""The MLflow run layout a real ``htamp`` invocation leaves in a real SQLite store."""

from __future__ import annotations

from pathlib import Path

from mlflow.tracking import MlflowClient


def test_multirun_over_two_scenarios(htamp, tmp_path: Path, mlflow_runs) -> None:
    proc = htamp("-m", "scenario=paper_setting_a,paper_setting_b", "stages=[]", "seed=7")
    assert proc.returncode == 0, proc.stderr
    db = tmp_path / "outputs" / "mlflow.db"
    runs = mlflow_runs(db)
    sweeps = [r for r in runs if r.data.tags.get("htamp.stage") == "sweep"]
    jobs = [r for r in runs if r.data.tags.get("htamp.stage") == "pipeline"]
    assert len(sweeps) == 1 and len(jobs) == 2
    sweep = sweeps[0]
    assert sweep.info.status == "FINISHED"
    # the sweep's closing summary, printed and kept beside its comparison
    assert "htamp sweep: 2 jobs, 2 finished, 0 not" in proc.stdout
    assert f"#/experiments/{sweep.info.experiment_id}/runs/{sweep.info.run_id}" in proc.stdout
    assert "scenario=paper_setting_a,paper_setting_b" in sweep.data.params["sweep.overrides"]
    client = MlflowClient(f"sqlite:///{db}")
    experiments = {
        r.data.tags["htamp.scenario"]: client.get_experiment(r.info.experiment_id).name
        for r in jobs
    }
    assert experiments == {
        "paper_setting_a": "paper_setting_a",
        "paper_setting_b": "paper_setting_b",
    }
    for job in jobs:
        assert job.info.status == "FINISHED"
        assert job.data.tags["mlflow.parentRunId"] == sweep.info.run_id
        assert job.data.tags["git.commit"] and job.data.tags["git.commit"] != ""
        assert job.data.params["seed"] == "7"
        assert job.data.params["scenario.tables.0.name"] == "table_1"
        assert (
            job.data.params["motion.actor_hidden"] == "[128, 128]"
        )  # the default curriculum sets it
        assert job.data.params["scenario.name"] == job.data.tags["htamp.scenario"]
        artifacts = {a.path for a in client.list_artifacts(job.info.run_id, ".hydra")}
        assert {".hydra/config.yaml", ".hydra/overrides.yaml", ".hydra/hydra.yaml"} <= artifacts
        # artifacts live under outputs/ of the directory the command started from
        assert client.get_run(job.info.run_id).info.artifact_uri.startswith(
            (tmp_path / "outputs").as_uri()
        )
    sweep_files = {a.path for a in client.list_artifacts(sweep.info.run_id)}
    assert "sweep_comparison.md" in sweep_files
    table = client.download_artifacts(sweep.info.run_id, "sweep_comparison.md", str(tmp_path))
    rows = [line for line in Path(table).read_text().splitlines() if "FINISHED" in line]
    assert len(rows) == 2 and any("paper_setting_b" in r for r in rows)
    assert not (tmp_path / "mlruns").exists()
    assert not list((tmp_path / "outputs" / "multirun").rglob("mlflow.db"))


def test_tracking_none_records_nothing(htamp, tmp_path: Path) -> None:
    proc = htamp("stages=[]", "tracking=none")
    assert proc.returncode == 0, proc.stderr
    assert not (tmp_path / "outputs" / "mlflow.db").exists()


def test_tracking_uri_from_environment_and_config(htamp, tmp_path: Path, mlflow_runs) -> None:
    env_db = tmp_path / "elsewhere" / "env.db"
    env_db.parent.mkdir()
    proc = htamp("stages=[]", env={"MLFLOW_TRACKING_URI": f"sqlite:///{env_db}"})
    assert proc.returncode == 0, proc.stderr
    cfg_db = tmp_path / "elsewhere" / "cfg.db"
    proc = htamp("stages=[]", f"tracking.uri=sqlite:///{cfg_db}")
    assert proc.returncode == 0, proc.stderr
    assert not (tmp_path / "outputs" / "mlflow.db").exists()
    for db in (env_db, cfg_db):
        (run,) = mlflow_runs(db)
        assert run.info.status == "FINISHED" and run.data.tags["htamp.stage"] == "pipeline"


def test_missing_motion_policy_fails_before_any_run(htamp, tmp_path: Path) -> None:
    proc = htamp("stages=[mission]", "mission.controller=policy", "motion.pretrained=null")
    assert proc.returncode == 2
    lines = [line for line in proc.stderr.splitlines() if line.strip()]
    assert len(lines) == 1 and "mission.controller" in lines[0] and "Traceback" not in proc.stderr
    assert not (tmp_path / "outputs" / "mlflow.db").exists()


def test_measured_uncertainty_without_a_motion_policy_names_the_ways_out(
    htamp, tmp_path: Path
) -> None:
    # The default uncertainty is measured: planning alone needs a policy to fly, or none.
    proc = htamp("stages=[task]")
    assert proc.returncode == 2
    (line,) = [line for line in proc.stderr.splitlines() if line.strip()]
    assert (
        "uncertainty=measured" in line
        and "motion=pretrained" in line
        and "uncertainty=none" in line
    )
    assert not (tmp_path / "outputs" / "mlflow.db").exists()


def test_dry_run_refuses_a_policy_file_that_does_not_exist(htamp, tmp_path: Path) -> None:
    proc = htamp("stages=[task,mission]", "motion.pretrained=missing/policy.pt", "dry_run=true")
    assert proc.returncode == 2
    (line,) = [x for x in proc.stderr.splitlines() if x.strip()]
    assert (
        "motion.pretrained" in line
        and "missing/policy.pt" in line
        and "Traceback" not in proc.stderr
    )
