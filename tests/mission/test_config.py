"""The mission group's YAML matches its schema's defaults, and bad values fail naming the key."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml
from omegaconf import OmegaConf

from htamp.config.mission import EstimateConfig, MissionConfig, PidConfig, TrimConfig

CONF = Path(__file__).resolve().parents[2] / "conf" / "mission" / "default.yaml"


def test_default_yaml_repeats_every_default():
    shipped = yaml.safe_load(CONF.read_text())
    schema = OmegaConf.to_container(OmegaConf.structured(MissionConfig()), enum_to_str=True)
    assert shipped == schema


def test_composed_config_types_the_mission_group(compose_cfg):
    cfg = compose_cfg("mission.controller=pid", "mission.flight.lane_offset=0.15")
    mission = OmegaConf.to_object(cfg.mission)
    assert isinstance(mission, MissionConfig) and mission.flight.lane_offset == 0.15


@pytest.mark.parametrize(
    ("make", "key"),
    [
        (lambda: MissionConfig(missions=0), "mission.missions"),
        (lambda: PidConfig(kp_pos=[1.0, 2.0]), "mission.pid.kp_pos"),
        (lambda: EstimateConfig(trials=0), "mission.estimate.trials"),
        (lambda: TrimConfig(gain=-1.0), "mission.trim.gain"),
    ],
)
def test_bad_values_name_their_key(make, key):
    with pytest.raises(ValueError, match=key.replace(".", r"\.")):
        make()
