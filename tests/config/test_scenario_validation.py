"""Every scenario mistake in the corpus fails with one line naming the file and the key."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from htamp.config.scenario import ScenarioError
from htamp.config.scenario_file import load_scenario_file, resolve_scenario

CORPUS = sorted((Path(__file__).parent / "bad_scenarios").glob("*.yaml"))


def expectation(path: Path) -> tuple[str, str]:
    head = path.read_text().splitlines()[:2]
    key = re.match(r"# expect-key: ?(.*)", head[0]).group(1)
    message = re.match(r"# expect-message: ?(.*)", head[1]).group(1)
    return key, message


@pytest.mark.parametrize("path", CORPUS, ids=[p.stem for p in CORPUS])
def test_bad_scenario_names_file_and_key(path: Path) -> None:
    key, message = expectation(path)
    with pytest.raises(ScenarioError) as err:
        load_scenario_file(path)
    text = str(err.value)
    assert "\n" not in text
    assert path.name in text
    assert err.value.key.startswith(key), (
        f"{path.name}: key {err.value.key!r}, wanted {key!r}: {text}"
    )
    assert message in text


def test_corpus_covers_the_design_list() -> None:
    names = {p.stem for p in CORPUS}
    for required in (
        "unknown_table",
        "slot_out_of_range",
        "two_objects_one_slot",
        "colour_without_goal",
        "zero_table_size",
        "unknown_top_key",
        "target_top_level",
        "wrong_type_slots",
        "missing_robots",
        "yaml_syntax",
        "table_outside_workspace",
        "goal_table_too_small",
        "duplicate_table_name",
    ):
        assert required in names


def test_shipped_scenarios_are_valid() -> None:
    for name in ("paper_setting_a", "paper_setting_b"):
        loaded = load_scenario_file(resolve_scenario(name))
        assert loaded.scenario.name == name
        assert len(loaded.scenario.objects) == 6


def test_paper_layouts_follow_the_design() -> None:
    a = load_scenario_file(resolve_scenario("paper_setting_a")).scenario
    b = load_scenario_file(resolve_scenario("paper_setting_b")).scenario

    def slots(s, color):
        return sorted((o.table, o.slot) for o in s.objects if o.color == color)

    assert slots(a, "red") == [("table_1", i) for i in range(3)]
    assert slots(b, "red") == [("table_1", i) for i in range(3, 6)]
    assert slots(a, "yellow") == slots(b, "yellow") == [("table_2", i) for i in range(3)]
    assert a.goals == b.goals == {"red": "table_2", "yellow": "table_1"}
    # slots 0-2 and 3-5 are the two lanes along the table's long (y) side
    t = a.tables[0]
    assert all(t.slot_position(i)[1] < 0 for i in range(3))
    assert all(t.slot_position(i)[1] > 0 for i in range(3, 6))


@pytest.mark.parametrize(
    "case", ["unknown_table", "target_in_override", "yaml_syntax", "python_tag"]
)
def test_cli_reports_one_line_and_records_nothing(case: str, htamp, tmp_path: Path) -> None:
    path = Path(__file__).parent / "bad_scenarios" / f"{case}.yaml"
    proc = htamp(f"scenario={path}", "stages=[]")
    assert proc.returncode != 0
    lines = [line for line in proc.stderr.splitlines() if line.strip()]
    assert len(lines) == 1, proc.stderr
    assert "Traceback" not in proc.stderr + proc.stdout
    assert path.name in lines[0] and expectation(path)[0] in lines[0]
    assert not (tmp_path / "outputs" / "mlflow.db").exists()


def test_cli_reports_bad_override_with_its_origin(htamp, tmp_path: Path, mlflow_runs) -> None:
    proc = htamp("scenario.objects.0.slot=9", "stages=[]")
    assert proc.returncode == 2
    lines = [line for line in proc.stderr.splitlines() if line.strip()]
    assert len(lines) == 1, proc.stderr
    assert "paper_setting_a.yaml: objects.0.slot" in lines[0]
    assert "scenario.objects.0.slot=9" in lines[0]
    db = tmp_path / "outputs" / "mlflow.db"
    assert not db.exists() or not [r for r in mlflow_runs(db) if r.info.status == "RUNNING"]


def test_missing_file_and_unknown_name(htamp) -> None:
    for arg, words in (
        ("scenario=nowhere/dock.yaml", "scenario file not found"),
        ("scenario=paper_setting_z", "no shipped scenario"),
    ):
        proc = htamp(arg, "stages=[]")
        assert proc.returncode == 2 and words in proc.stderr and "Traceback" not in proc.stderr


@pytest.mark.parametrize(
    "content", [b"root:x:0:0:root:/root:/bin/bash\n", b"solid empty\nendsolid empty\n"]
)
def test_a_mesh_that_is_not_a_mesh_is_refused_at_validation(tmp_path: Path, content: bytes) -> None:
    (tmp_path / "passwd.stl").write_bytes(content)
    text = (Path(__file__).parent.parent.parent / "scenarios" / "paper_setting_a.yaml").read_text()
    text = text.replace(
        "{name: r1, color: red, table: table_1, slot: 0}",
        "{name: r1, color: red, table: table_1, slot: 0, mesh: passwd.stl}",
    )
    assert "passwd.stl" in text
    (tmp_path / "s.yaml").write_text(text)
    with pytest.raises(ScenarioError) as err:
        load_scenario_file(tmp_path / "s.yaml")
    assert err.value.key == "objects.0.mesh" and "\n" not in str(err.value)
