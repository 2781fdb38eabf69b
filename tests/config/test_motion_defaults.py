"""Each motion default has one home: ``htamp.config.motion`` (docs/architecture.md)."""

from __future__ import annotations

import functools
import re
from pathlib import Path

import pytest
import yaml
from omegaconf import OmegaConf

from htamp.cli import CONF_DIR
from htamp.config.motion import MotionConfig, paper_motion

DOCS = Path(__file__).resolve().parents[2] / "docs" / "motion.md"


def _flat(tree: dict, prefix: str = "") -> dict[str, object]:
    out: dict[str, object] = {}
    for key, value in tree.items():
        if isinstance(value, dict):
            out.update(_flat(value, f"{prefix}{key}."))
        else:
            out[f"{prefix}{key}"] = value
    return out


def _flat_config(motion: MotionConfig) -> dict[str, object]:
    return _flat(OmegaConf.to_container(OmegaConf.structured(motion), enum_to_str=True))


@functools.cache
def _dataclass_defaults() -> dict[str, object]:
    return _flat_config(MotionConfig())


def _documented() -> list[tuple[str, str]]:
    """The docs' table of defaults beyond the paper: (key, value) rows."""
    text = DOCS.read_text()
    section = text[text.index("### Defaults beyond the paper") :]
    return re.findall(r"^\| `(motion\.[\w.]+)` \| `([^`]+)` \|", section, flags=re.M)


def test_the_composed_default_motion_group_is_the_dataclass(compose_cfg) -> None:
    composed = _flat(OmegaConf.to_container(compose_cfg().motion, enum_to_str=True))
    assert composed == _dataclass_defaults()


def test_curriculum_files_hold_stages_only() -> None:
    for path in sorted((CONF_DIR / "curriculum").glob("*.yaml")):
        keys = set(yaml.safe_load(path.read_text()))
        assert keys <= {"stages", "budgets"}, f"{path.name} sets {sorted(keys)}"


@pytest.mark.parametrize("path", sorted((CONF_DIR / "motion").glob("*.yaml")), ids=lambda p: p.stem)
def test_motion_options_state_only_what_differs(path: Path) -> None:
    option = _flat({k: v for k, v in (yaml.safe_load(path.read_text()) or {}).items()})
    option.pop("defaults", None)
    defaults = _dataclass_defaults()
    for key, value in option.items():
        assert key in defaults, f"{path.name}: {key} is not a motion key"
        assert value != defaults[key], f"{path.name}: {key}={value!r} repeats the default"


def test_the_docs_defaults_table_is_what_runs(compose_cfg) -> None:
    rows = _documented()
    assert len(rows) >= 10
    cfg = OmegaConf.to_container(compose_cfg(), enum_to_str=True)
    for key, value in rows:
        node = cfg
        for part in key.split("."):
            node = node[part]
        assert node == yaml.safe_load(value), key


def test_paper_motion_differs_from_the_defaults_only_in_the_documented_rows() -> None:
    differ = {
        key
        for key, value in _flat_config(paper_motion()).items()
        if value != _dataclass_defaults()[key]
    }
    assert differ == {
        "actor_hidden",
        "critic_hidden",
        "obs_scale",
        "env.observation.integral_limit",
        "env.reward.precision_weight",
        "env.track.radius",
        "env.track.thrust_feedforward",
        "env.track.episode_s",
        "off_policy.policy_average",
    }
    assert differ <= {key.removeprefix("motion.") for key, _ in _documented()}
