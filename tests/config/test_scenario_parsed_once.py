"""A scenario is parsed once on its way from the command line to the world."""

from __future__ import annotations

import pytest

from htamp.config import scenario_file
from htamp.config.scenario_file import load_scenario_file, resolve_scenario, scenario_from_config


@pytest.fixture
def parses(monkeypatch):
    """Counts parse_scenario calls, from a cold cache."""
    calls: list[str] = []
    real = scenario_file.parse_scenario

    def counting(data, source="<config>"):
        calls.append(source)
        return real(data, source)

    scenario_file._LOADED.clear()
    monkeypatch.setattr(scenario_file, "parse_scenario", counting)
    yield calls
    scenario_file._LOADED.clear()


def test_check_compose_and_run_share_one_parse(compose_cfg, parses) -> None:
    checked = load_scenario_file(resolve_scenario("paper_setting_a"))  # the CLI's pre-flight
    cfg = compose_cfg("scenario=paper_setting_a")  # the config source reads the same file
    assert scenario_from_config(cfg.scenario) is checked.scenario  # the runner's value
    assert len(parses) == 1


def test_an_override_is_parsed_and_applied(compose_cfg, parses) -> None:
    cfg = compose_cfg("scenario=paper_setting_a", "scenario.workspace.size=[5,4,2]")
    scenario = scenario_from_config(cfg.scenario)
    assert scenario.workspace.size == (5.0, 4.0, 2.0) and len(parses) == 2


def test_an_edited_file_is_read_again(tmp_path, parses) -> None:
    path = tmp_path / "w.yaml"
    text = resolve_scenario("paper_setting_a").read_text()
    path.write_text(text)
    first = load_scenario_file(path)
    path.write_text(text.replace("name: paper_setting_a", "name: edited", 1))
    assert load_scenario_file(path).scenario.name == "edited" != first.scenario.name
    assert len(parses) == 2
