"""Registration of the config schema in Hydra's ConfigStore."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from hydra.core.config_store import ConfigStore

from htamp.config import schema

#: Config groups whose YAML files are type-checked against a dataclass.
_GROUP_SCHEMAS: dict[str, type] = {
    "motion": schema.MotionConfig,
    "curriculum": schema.CurriculumConfig,
    "mission": schema.MissionConfig,
    "tracking": schema.TrackingConfig,
    "preset": schema.PresetConfig,
}


def _optional_schemas() -> None:
    """Add the schemas of layers that define their own config modules."""
    try:
        from htamp.config.robot import RobotConfig

        _GROUP_SCHEMAS["robot"] = RobotConfig
    except ImportError:
        pass
    try:
        from htamp.config.task import TaskConfig, UncertaintyConfig

        _GROUP_SCHEMAS["task"] = TaskConfig
        _GROUP_SCHEMAS["uncertainty"] = UncertaintyConfig
    except ImportError:
        pass


_optional_schemas()


def group_schema(group: str, section: Mapping[str, Any] | None = None) -> type:
    """The dataclass that types config group ``group``."""
    try:
        return _GROUP_SCHEMAS[group]
    except KeyError:
        raise KeyError(f"config group {group!r} has no schema") from None


def register_configs() -> None:
    """Store the top-level schema; ``conf/config.yaml`` lists it first in its defaults."""
    ConfigStore.instance().store(name="htamp_schema", node=schema.HtampConfig)
