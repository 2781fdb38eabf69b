"""Real Hydra composition of the shipped config, shipped scenarios and users' own files."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest
from omegaconf import OmegaConf

from htamp.config.scenario_file import SCENARIO_DIR, scenario_from_config


@pytest.mark.parametrize("name", ["paper_setting_a", "paper_setting_b"])
def test_paper_settings_compose(compose_cfg, name: str) -> None:
    cfg = compose_cfg(f"scenario={name}")
    scenario = scenario_from_config(cfg.scenario)
    assert scenario.name == name
    assert [t.name for t in scenario.tables] == ["table_1", "table_2"]
    assert cfg.scenario.source.endswith(f"scenarios/{name}.yaml")
    assert list(cfg.stages) == ["motion", "task", "mission"]


def test_scenario_from_another_directory(compose_cfg, tmp_path: Path, monkeypatch) -> None:
    other = tmp_path / "warehouses"
    other.mkdir()
    text = (
        (SCENARIO_DIR / "paper_setting_b.yaml")
        .read_text()
        .replace("name: paper_setting_b", "name: dock3")
    )
    (other / "dock3.yaml").write_text(text)
    absolute = compose_cfg(f"scenario={other / 'dock3.yaml'}")
    assert absolute.scenario.name == "dock3"
    monkeypatch.chdir(tmp_path)
    relative = compose_cfg("scenario=warehouses/dock3.yaml", "scenario.goals.red=table_1")
    assert relative.scenario.name == "dock3"
    assert relative.scenario.goals.red == "table_1"
    assert scenario_from_config(relative.scenario).goals["red"] == "table_1"


def test_scenario_overrides_other_groups(compose_cfg, tmp_path: Path) -> None:
    text = (SCENARIO_DIR / "paper_setting_a.yaml").read_text()
    text += (
        "curriculum:\n  stages:\n    - {name: hover, env: htamp/QuadHover-v0, promotion_threshold: 0.9, max_episodes: 50}\n"
        "motion:\n  actor_hidden: [32, 32]\n"
        "uncertainty:\n  p_pick: 0.8\n"
    )
    path = tmp_path / "small.yaml"
    path.write_text(text)
    cfg = compose_cfg(f"scenario={path}", "uncertainty=fixed")
    assert len(cfg.curriculum.stages) == 1 and cfg.curriculum.stages[0].max_episodes == 50
    assert list(cfg.motion.actor_hidden) == [32, 32]
    assert cfg.uncertainty.kind == "fixed" and cfg.uncertainty.p_pick == 0.8
    assert "curriculum" not in cfg.scenario
    # the command line still wins over the scenario
    cfg = compose_cfg(f"scenario={path}", "motion.actor_hidden=[8]")
    assert list(cfg.motion.actor_hidden) == [8]


def test_schema_types_group_values(compose_cfg) -> None:
    with pytest.raises(Exception, match="num_envs"):
        compose_cfg("motion.num_envs=lots")
    with pytest.raises(Exception, match="stages"):
        compose_cfg("stages=[motion,dance]")


def test_cfg_job_shows_scenario_keys(htamp, tmp_path: Path) -> None:
    shutil.copy(SCENARIO_DIR / "paper_setting_b.yaml", tmp_path / "mine.yaml")
    proc = htamp("scenario=mine.yaml", "scenario.tables.0.slots=7", "--cfg", "job")
    assert proc.returncode == 0, proc.stderr
    cfg = OmegaConf.create(proc.stdout)
    assert cfg.scenario.name == "paper_setting_b"
    assert cfg.scenario.tables[0].slots == 7
    assert cfg.scenario.objects[0].slot == 3


def test_help_lists_groups_and_scenarios(htamp) -> None:
    proc = htamp("--help")
    assert proc.returncode == 0
    for word in (
        "scenario: paper_setting_a, paper_setting_b",
        "uncertainty: fixed, measured, none",
        "mlflow ui",
    ):
        assert word in proc.stdout


def test_shell_completion_offers_scenarios(htamp) -> None:
    proc = htamp("-sc", "query=bash", env={"COMP_LINE": "htamp scenario=paper"})
    assert proc.returncode == 0, proc.stderr
    assert "scenario=paper_setting_a" in proc.stdout and "scenario=paper_setting_b" in proc.stdout


def test_mesh_paths_resolve_next_to_the_scenario(compose_cfg, tmp_path: Path) -> None:
    import trimesh

    (tmp_path / "meshes").mkdir()
    trimesh.creation.box((0.03, 0.03, 0.03)).export(tmp_path / "meshes" / "crate.stl")
    text = (
        (SCENARIO_DIR / "paper_setting_a.yaml")
        .read_text()
        .replace(
            "{name: r1, color: red, table: table_1, slot: 0}",
            "{name: r1, color: red, table: table_1, slot: 0, mesh: meshes/crate.stl}",
        )
    )
    (tmp_path / "crates.yaml").write_text(text)
    cfg = compose_cfg(f"scenario={tmp_path / 'crates.yaml'}")
    assert cfg.scenario.objects[0].mesh == str((tmp_path / "meshes" / "crate.stl").resolve())
    (tmp_path / "meshes" / "crate.stl").unlink()
    from htamp.config.scenario import ScenarioError
    from htamp.config.scenario_file import load_scenario_file

    with pytest.raises(ScenarioError, match=r"objects\.0\.mesh: mesh file not found"):
        load_scenario_file(tmp_path / "crates.yaml")


@pytest.mark.parametrize("overrides", [(), ("curriculum=hover_track_ramp",)])
def test_speed_ramp_curricula_rehearse_hovering(compose_cfg, overrides) -> None:
    from htamp.config.store import typed_group

    cfg = compose_cfg(*overrides)
    stages = typed_group(cfg, "curriculum").resolved_stages()
    assert [s.name for s in stages][0] == "hover" and stages[-1].name == "track"
    assert all(s.rehearse_env == "htamp/QuadHover-v0" and s.rehearsal > 0 for s in stages[1:])
    assert stages[-1].max_episodes == 30000  # the quick preset's track budget
    assert max(stages[-1].speeds) == (4.0 if not overrides else 2.0)
    # Both train with the motion group's settings; the command line still wins.
    assert cfg.motion.env.track.radius == 1.25 and cfg.motion.env.reward.precision_weight == 1.0
    assert compose_cfg(*overrides, "motion.env.track.radius=1.1").motion.env.track.radius == 1.1


def test_the_robust_preset_draws_airframes_and_latency_for_a_policy_that_sees_its_command(
    compose_cfg,
) -> None:
    from htamp.config.store import typed_group

    motion = typed_group(compose_cfg("preset=robust"), "motion")
    default = typed_group(compose_cfg(), "motion")
    drawn = motion.randomize.drawn()
    assert drawn["latency_steps"] == (0.0, 1.0) and drawn["motor_time_constant"] == (0.0, 0.06)
    assert {"mass_scale", "inertia_scale", "thrust_scale"} <= drawn.keys()
    assert "noise_scale" not in drawn and default.randomize.drawn().keys() == {"payload_kg"}
    assert motion.env.observation.dim == default.env.observation.dim + 4  # the last command
    assert compose_cfg("preset=robust").curriculum.budgets == {"hover": 80000, "track": 30000}


def _with_hydra(*overrides: str):
    from hydra import compose, initialize_config_dir

    from htamp.cli import CONF_DIR

    with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
        return compose(config_name="config", overrides=list(overrides), return_hydra_config=True)


@pytest.mark.parametrize(
    ("launcher", "schema"),
    [
        ("joblib", "hydra_plugins.hydra_joblib_launcher.config.JobLibLauncherConf"),
        ("submitit_local", "hydra_plugins.hydra_submitit_launcher.config.LocalQueueConf"),
        ("submitit_slurm", "hydra_plugins.hydra_submitit_launcher.config.SlurmQueueConf"),
        ("ray", "hydra_plugins.hydra_ray_launcher._config.RayLauncherConf"),
    ],
)
def test_launcher_configs_are_valid_for_their_plugins(launcher: str, schema: str) -> None:
    from hydra.utils import get_class

    cfg = _with_hydra(f"hydra/launcher={launcher}")
    ours = OmegaConf.to_container(cfg.hydra.launcher, resolve=False)
    # every key is one the plugin knows, with a value of its type (a typo or stale key fails here)
    merged = OmegaConf.merge(OmegaConf.structured(get_class(schema)), ours)
    assert merged._target_ == ours["_target_"]
    get_class(ours["_target_"])  # the launcher class imports
    if launcher.startswith("submitit"):
        assert ours["cpus_per_task"] >= 1 and ours["submitit_folder"].startswith(
            "${hydra.sweep.dir}"
        )


def test_run_and_sweep_directories_are_unique_per_process(compose_cfg) -> None:
    import os

    from htamp.cli import job_id

    cfg = _with_hydra()
    run_dir = cfg.hydra.run.dir
    assert run_dir.startswith(os.getcwd()) and run_dir.endswith(f"-p{os.getpid()}")
    assert cfg.hydra.sweep.dir.endswith(job_id())
    stamp = Path(run_dir).name.split("-p")[0]
    assert "." in stamp and len(stamp.split(".")[1]) == 6  # microseconds


@pytest.mark.parametrize("search", ["hover_ddpg", "task_dqn"])
def test_search_configs_name_real_keys(search: str) -> None:
    cfg = _with_hydra(f"search={search}")
    sweeper = cfg.hydra.sweeper
    assert sweeper._target_.endswith("OptunaSweeper")
    # the sweeper reads an enum's name: it follows objective.direction
    assert sweeper.direction.name == cfg.objective.direction.name == "minimize"
    assert (
        _with_hydra(f"search={search}", "objective.direction=maximize").hydra.sweeper.direction.name
        == "maximize"
    )
    assert cfg.objective.metric
    for key in sweeper.params:
        assert OmegaConf.select(cfg, key, default="missing") != "missing", key


@pytest.mark.parametrize("seed", ["-1", "4294967296", "123456789012345678901"])
def test_seed_out_of_the_generators_range_is_refused(htamp, tmp_path: Path, seed: str) -> None:
    proc = htamp(f"seed={seed}", "dry_run=true")
    assert proc.returncode == 2
    (line,) = [x for x in proc.stderr.splitlines() if x.strip()]
    assert line.startswith("htamp: error: seed:") and "Traceback" not in proc.stderr
    assert not (tmp_path / "outputs" / "mlflow.db").exists()


def _options() -> list[tuple[str, str]]:
    """Every (group, option) under conf/ that a plain run selects (not the launchers,
    searches and help, which Hydra's plugins and sweeper read; tested above)."""
    conf = Path(__file__).resolve().parents[2] / "conf"
    skip = {"hydra", "search"}
    return sorted(
        (group.name, option.stem)
        for group in conf.iterdir()
        if group.is_dir() and group.name not in skip
        for option in group.glob("*.yaml")
    )


@pytest.mark.parametrize(("group", "option"), _options(), ids=[f"{g}={o}" for g, o in _options()])
def test_every_option_of_every_group_composes_and_validates(compose_cfg, group, option) -> None:
    from htamp.config.store import group_schema, typed_group, validate_groups

    cfg = compose_cfg(f"{group}={option}")
    validate_groups(cfg)  # every typed group's checks, as before a run
    assert isinstance(typed_group(cfg, group), group_schema(group))
