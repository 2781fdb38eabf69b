"""The robot/sim/motion configs: OmegaConf-compatible schemas, the shipped cf2x file,
and the derived constants."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import yaml
from omegaconf import OmegaConf

from htamp.config.motion_env import MotionEnvConfig
from htamp.config.robot import RobotConfig
from htamp.config.sim import SimConfig, WorldConfig
from htamp.sim.body import airframe_mesh, mass_properties, principal_inertia
from htamp.sim.params import QuadParams

CF2X = Path(__file__).resolve().parents[2] / "conf" / "robot" / "cf2x.yaml"


@pytest.mark.parametrize("schema", [RobotConfig, SimConfig, WorldConfig, MotionEnvConfig])
def test_schemas_are_structured_configs(schema):
    cfg = OmegaConf.structured(schema)
    assert OmegaConf.to_object(cfg) == schema()


def test_cf2x_yaml_matches_the_schema_and_defaults():
    data = yaml.safe_load(CF2X.read_text())
    merged = OmegaConf.merge(OmegaConf.structured(RobotConfig), data)  # unknown keys would raise
    assert OmegaConf.to_object(merged) == RobotConfig()
    assert set(data) == set(OmegaConf.structured(RobotConfig).keys())


def test_cf2x_derived_constants():
    prm = QuadParams.from_config(RobotConfig(), SimConfig())
    assert math.isclose(prm.hover_rpm, math.sqrt(0.027 * 9.81 / (4 * 3.16e-10)))
    assert math.isclose(prm.action_range, 0.5)
    assert math.isclose(prm.max_rpm, prm.hover_rpm * math.sqrt(2.25))
    assert prm.substeps == 5
    np.testing.assert_allclose(np.linalg.norm(prm.rotor_positions, axis=1), 0.0397)
    assert prm.rotor_spin.sum() == 0


def test_inertia_from_airframe_when_not_given():
    robot = RobotConfig(inertia=None)
    computed = principal_inertia(robot)
    np.testing.assert_allclose(computed, [1.4e-5, 1.4e-5, 2.17e-5], rtol=0.25)
    assert math.isclose(mass_properties(robot).inertia.trace(), computed.sum())
    # the mesh's origin is the centre of mass
    props = mass_properties(robot)
    mesh = airframe_mesh(robot)
    assert np.allclose(mesh.bounds.mean(0)[:2], 0.0, atol=1e-9)
    assert props.center_of_mass[2] > 0  # rotors sit above the hub centre
    # explicit inertia wins
    assert np.allclose(principal_inertia(RobotConfig()), [1.4e-5, 1.4e-5, 2.17e-5])


@pytest.mark.parametrize(
    "bad, message",
    [
        ({"mass": 0.0}, "robot.mass"),
        ({"action_range": 1.5}, "robot.action_range"),
        ({"rotor_spin": [1.0, -1.0]}, "robot.rotor_angles_deg"),
        ({"inertia": [1e-5, 0.0, 1e-5]}, "robot.inertia"),
    ],
)
def test_bad_robot_config_is_named(bad, message):
    with pytest.raises(ValueError, match=message):
        RobotConfig(**bad)
    with pytest.raises(ValueError, match=message):  # also when composed from YAML
        OmegaConf.to_object(OmegaConf.merge(OmegaConf.structured(RobotConfig), bad))


def test_derived_action_range_must_fit():
    with pytest.raises(ValueError, match="robot.action_range"):
        QuadParams.from_config(RobotConfig(thrust_to_weight=5.0), SimConfig())


def test_control_rate_must_divide_physics_rate():
    with pytest.raises(ValueError, match="sim.physics_hz"):
        SimConfig(physics_hz=240, control_hz=50)
