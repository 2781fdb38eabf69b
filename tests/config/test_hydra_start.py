"""The two shortcuts of :mod:`htamp.config.hydra_start` change nothing Hydra decides."""

from __future__ import annotations

import pytest
import yaml
from hydra._internal.hydra import Hydra
from hydra._internal.utils import create_config_search_path
from hydra.core.config_store import ConfigStore
from hydra.core.global_hydra import GlobalHydra
from hydra.types import RunMode
from omegaconf import OmegaConf

from htamp.cli import CONF_DIR
from htamp.config import hydra_start


def _sets_hydra_mode(path) -> bool:
    data = yaml.safe_load(path.read_text()) or {}
    if not isinstance(data, dict):
        return False
    in_hydra_package = path.parent == CONF_DIR / "hydra"
    hydra_node = data if in_hydra_package else data.get("hydra", {})
    return isinstance(hydra_node, dict) and "mode" in hydra_node


def test_no_shipped_config_file_sets_the_run_mode() -> None:
    files = sorted(CONF_DIR.rglob("*.yaml"))
    assert len(files) > 30
    assert [p for p in files if _sets_hydra_mode(p)] == []


@pytest.mark.parametrize(
    "overrides, expected",
    [
        ([], None),
        (["search=task_dqn"], None),
        (["hydra/launcher=joblib", "seed=0,1"], None),
        (["hydra.mode=MULTIRUN"], RunMode.MULTIRUN),
        (["hydra.mode=RUN"], RunMode.RUN),
    ],
)
def test_the_run_mode_is_the_one_hydra_reads(overrides: list[str], expected) -> None:
    hydra = Hydra.create_main_hydra2("htamp", create_config_search_path(str(CONF_DIR)))
    try:
        ours = hydra.get_mode("config", list(overrides))
        assert ours == hydra_start._hydra_get_mode(hydra, "config", list(overrides)) == expected
    finally:
        GlobalHydra.instance().clear()


def test_a_composition_leaves_the_config_store_as_it_was(compose_cfg) -> None:
    import copy

    store = ConfigStore.instance()
    assert copy.deepcopy(store) is store
    node = store.load("htamp_schema.yaml").node
    before = OmegaConf.to_yaml(node)
    first = compose_cfg("seed=3", "motion=apg")
    compose_cfg("seed=4", "scenario=paper_setting_b")
    assert OmegaConf.to_yaml(store.load("htamp_schema.yaml").node) == before
    assert first.seed == 3 and first == compose_cfg("seed=3", "motion=apg")
