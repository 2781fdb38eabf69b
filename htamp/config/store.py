"""Registration of the config schema in Hydra's ConfigStore."""

from __future__ import annotations

from typing import Any

from hydra.core.config_store import ConfigStore
from omegaconf import OmegaConf
from omegaconf.errors import OmegaConfBaseException

from htamp.config import schema
from htamp.config.robot import RobotConfig
from htamp.config.sim import SimConfig
from htamp.config.task import TaskConfig, UncertaintyConfig

#: Config groups (and top-level sections) typed by a dataclass; a scenario may override these.
_GROUP_SCHEMAS: dict[str, type] = {
    "robot": RobotConfig,
    "sim": SimConfig,
    "motion": schema.MotionConfig,
    "curriculum": schema.CurriculumConfig,
    "task": TaskConfig,
    "uncertainty": UncertaintyConfig,
    "mission": schema.MissionConfig,
    "tracking": schema.TrackingConfig,
    "preset": schema.PresetConfig,
}


def group_schema(group: str) -> type:
    """The dataclass that types config group ``group``."""
    try:
        return _GROUP_SCHEMAS[group]
    except KeyError:
        raise KeyError(f"config group {group!r} has no schema") from None


class ConfigValueError(ValueError):
    """A composed config value fails its schema's own checks (one line, naming the key)."""


def typed_group(cfg: Any, group: str) -> Any:
    """The composed ``cfg.<group>`` as an instance of its dataclass, checks run.

    Raises:
        ConfigValueError: when the dataclass's ``__post_init__`` rejects a value.
    """
    node = cfg[group]
    if not OmegaConf.is_config(node) or OmegaConf.get_type(node) is dict:
        node = OmegaConf.merge(OmegaConf.structured(group_schema(group)), node)
    try:
        return OmegaConf.to_object(node)
    except (ValueError, OmegaConfBaseException) as err:
        message = str(err).splitlines()[0]
        raise ConfigValueError(
            message if message.startswith(group) else f"{group}: {message}"
        ) from err


def validate_groups(cfg: Any) -> None:
    """Run every typed group's checks, so that bad values fail before any work starts."""
    for group in _GROUP_SCHEMAS:
        if group in cfg:
            typed_group(cfg, group)


def register_configs() -> None:
    """Store the top-level schema; ``conf/config.yaml`` lists it first in its defaults."""
    ConfigStore.instance().store(name="htamp_schema", node=schema.HtampConfig)
