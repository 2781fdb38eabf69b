"""The warehouse world: geometry from a scenario, suction, payload, contacts, video."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import trimesh
import yaml

from htamp.config.scenario import parse_scenario
from htamp.sim.params import hover_rpm
from htamp.sim.warehouse import Warehouse

SCENARIOS = Path(__file__).resolve().parents[2] / "scenarios"
LEVEL = np.array([[0.0, 0.0, 0.0, 1.0]])


def _scenario(name: str = "paper_setting_a", **edits):
    data = yaml.safe_load((SCENARIOS / f"{name}.yaml").read_text())
    data.update(edits)
    return parse_scenario(data, f"{name}.yaml")


@pytest.fixture
def warehouse():
    w = Warehouse(_scenario())
    yield w
    w.close()


def _place(w: Warehouse, robot: int, pos) -> None:
    w.quads.reset(
        [robot], np.asarray(pos, dtype=float)[None], LEVEL, np.zeros((1, 3)), np.zeros((1, 3))
    )


def _hover_over(w: Warehouse, obj: str, gap: float) -> np.ndarray:
    """Robot 0 just above ``obj``: its disc's underside ``gap`` above the object's top."""
    top = w.object_position(obj)[2] + w.scenario.objects[0].size / 2
    pos = w.object_position(obj) * [1, 1, 0] + [0, 0, top + w.robot.collision_height / 2 + gap]
    _place(w, 0, pos)
    return pos


@pytest.mark.parametrize("name", ["paper_setting_a", "paper_setting_b"])
def test_world_matches_the_scenario(name):
    sc = _scenario(name)
    w = Warehouse(sc)
    try:
        for obj in sc.objects:
            table = next(t for t in sc.tables if t.name == obj.table)
            x, y, top = table.slot_position(obj.slot)
            np.testing.assert_allclose(
                w.object_position(obj.name), [x, y, top + obj.size / 2], atol=1e-9
            )
        for i, spec in enumerate(sc.robots):
            table = next(t for t in sc.tables if t.name == spec.start_table)
            np.testing.assert_allclose(w.state().pos[i], [*table.position, table.height + 0.3])
        for _ in range(24):  # everything at rest stays put; robots hover on action 0
            w.step(np.zeros((2, 4)))
        np.testing.assert_allclose(w.object_position(sc.objects[0].name)[2], 0.415, atol=1e-3)
        assert w.contacts().robot_robot == [] and w.contacts().robot_world == []
    finally:
        w.close()


def test_suction_only_within_reach(warehouse):
    w = warehouse
    _hover_over(w, "r1", gap=0.05)
    assert w.suction.engage(0) is None
    _hover_over(w, "r1", gap=0.005)
    assert w.suction.engage(0) == "r1"
    assert w.suction.held(0) == "r1" and w.suction.engage(0) is None
    assert w.suction.release(0) == "r1" and w.suction.held(0) is None


def test_payload_needs_the_predicted_rpm(warehouse):
    w = warehouse
    prm = w.params
    mp = w.scenario.objects[0].mass
    _hover_over(w, "r1", gap=0.004)
    assert w.suction.engage(0) == "r1"
    rpm_p = hover_rpm(prm.mass + mp, prm.kf, prm.gravity)
    assert math.isclose(rpm_p, math.sqrt((prm.mass + mp) * prm.gravity / (4 * prm.kf)))
    other = [prm.hover_rpm] * 4
    lift = prm.rpm_to_action(np.array([[rpm_p * 1.05] * 4, other]))
    for _ in range(12):  # climb off the table
        w.step(lift)
    hold = prm.rpm_to_action(np.array([[rpm_p] * 4, other]))
    v0 = w.state().vel[0, 2]
    for _ in range(48):
        w.step(hold)
    assert abs(w.state().vel[0, 2] - v0) < 0.01  # no net acceleration: weight carried
    assert w.object_position("r1")[2] > 0.45  # the object came along
    # without the extra rpm the pair sinks at mp g / (m + mp)
    plain = prm.rpm_to_action(np.array([other, other]))
    v1 = w.state().vel[0, 2]
    for _ in range(24):
        w.step(plain)
    accel = (w.state().vel[0, 2] - v1) / (24 * prm.control_dt)
    assert math.isclose(accel, -mp * prm.gravity / (prm.mass + mp), rel_tol=0.05)
    # released, the object falls and the robot no longer carries it
    w.suction.release(0)
    z = w.object_position("r1")[2]
    w.step(plain)
    assert w.object_position("r1")[2] < z - 0.001


def test_contacts_robot_robot_and_robot_world(warehouse):
    w = warehouse
    _place(w, 0, [0.0, 0.0, 1.0])
    _place(w, 1, [0.05, 0.0, 1.0])  # discs of radius 0.06 overlap
    w.step(np.zeros((2, 4)))
    c = w.contacts()
    assert c.robot_robot == [(0, 1)] and c.robot_collided(1)
    _place(w, 1, [0.9, 0.0, 0.4 + w.robot.collision_height / 2 - 0.002])  # sunk into table_2
    _place(w, 0, [0.0, 0.0, 1.5])
    w.step(np.zeros((2, 4)))
    c = w.contacts()
    assert c.robot_robot == [] and (1, "table_2") in c.robot_world and not c.robot_collided(0)


def test_held_object_is_not_a_collision(warehouse):
    w = warehouse
    _hover_over(w, "r1", gap=-0.001)  # touching
    w.step(np.zeros((2, 4)))
    assert (0, "r1") in w.contacts().robot_world
    _hover_over(w, "r1", gap=0.002)
    w.suction.engage(0)
    w.step(np.zeros((2, 4)))
    assert all(name != "r1" for _, name in w.contacts().robot_world)


def test_mesh_object_and_render(tmp_path):
    mesh_file = tmp_path / "box.stl"
    trimesh.creation.box(extents=[2.0, 1.0, 1.0]).export(mesh_file)
    sc = _scenario(
        objects=[
            {
                "name": "m1",
                "color": "red",
                "table": "table_1",
                "slot": 0,
                "mesh": str(mesh_file),
                "size": 0.04,
                "mass": 0.01,
            }
        ]
    )
    w = Warehouse(sc)
    try:
        x, y, top = sc.tables[0].slot_position(0)
        np.testing.assert_allclose(w.object_position("m1"), [x, y, top + 0.01], atol=1e-6)
        w.step(np.zeros((2, 4)))
        assert abs(w.object_position("m1")[2] - (top + 0.01)) < 1e-3
        img = w.render()
        assert img.shape == (w.camera.height, w.camera.width, 3) and img.dtype == np.uint8
        assert img.std() > 5  # not a blank frame
    finally:
        w.close()


def test_missing_mesh_file_is_reported(tmp_path):
    sc = _scenario(
        objects=[
            {
                "name": "m1",
                "color": "red",
                "table": "table_1",
                "slot": 0,
                "mesh": str(tmp_path / "nope.obj"),
            }
        ]
    )
    with pytest.raises(FileNotFoundError, match="m1"):
        Warehouse(sc)
