"""A scenario as a PyBullet world: floor, tables, coloured objects, robots, grippers.

Geometry (docs/architecture.md sections 3 and 7): the floor is the workspace's footprint at z = 0,
each table a static box standing on it, each object a cube (or a mesh) resting on its
slot's centre, each robot hovering ``start_altitude`` above its start table. Objects
from mesh files are scaled so that their largest extent equals the object's ``size``,
get their mass properties from trimesh (uniform density), and collide as the mesh's
convex hull.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import trimesh

from htamp.config.robot import RobotConfig
from htamp.config.scenario import Scenario, SceneObject, Table
from htamp.config.sim import RenderConfig, SimConfig, WorldConfig
from htamp.sim.aero import table_surfaces
from htamp.sim.backend import QuadState
from htamp.sim.bullet import (
    body_bounds,
    connect_direct,
    convex_collision,
    disconnect,
    mesh_visual,
    p,
    place_body,
)
from htamp.sim.contacts import Contacts, report_contacts
from htamp.sim.params import QuadParams
from htamp.sim.pybullet_quad import PyBulletQuads
from htamp.sim.render import render_rgb
from htamp.sim.suction import SuctionGrippers

_GREY = [0.5, 0.5, 0.5, 1.0]


def robot_start_positions(scenario: Scenario, altitude: float) -> np.ndarray:
    """(n, 3) start of each robot: over its table, robots sharing one spread along it."""
    tables = {t.name: t for t in scenario.tables}
    out = np.zeros((len(scenario.robots), 3))
    for name, table in tables.items():
        mine = [i for i, r in enumerate(scenario.robots) if r.start_table == name]
        along_y = table.size[1] >= table.size[0]
        length = table.size[1] if along_y else table.size[0]
        for k, i in enumerate(mine):
            offset = -length / 2 + (k + 0.5) * length / len(mine)
            x, y = table.position
            out[i] = (
                (x, y + offset, table.height + altitude)
                if along_y
                else (x + offset, y, table.height + altitude)
            )
    return out


class Warehouse:
    """The PyBullet world of one scenario, its robots and their suction grippers."""

    def __init__(
        self,
        scenario: Scenario,
        robot: RobotConfig | None = None,
        sim: SimConfig | None = None,
        world: WorldConfig | None = None,
        camera: RenderConfig | None = None,
    ) -> None:
        """Build the world in a fresh DIRECT client; ``camera`` films :meth:`render`."""
        self.scenario = scenario
        self.robot = robot or RobotConfig()
        self.sim = sim or SimConfig()
        self.world = world or WorldConfig()
        self.camera = camera or RenderConfig()
        """The camera of :meth:`render`."""
        self.params = QuadParams.from_config(self.robot, self.sim)
        self.client = connect_direct(self.sim)
        """The PyBullet client id."""
        self.names: dict[int, str] = {}
        """Body id -> name of every static or object body ("floor", tables, objects)."""
        try:
            self._build()
        except Exception:
            disconnect(self.client)
            raise

    def _build(self) -> None:
        scenario = self.scenario
        self._floor()
        for table in scenario.tables:
            self._table(table)
        self.object_ids: dict[str, int] = {o.name: self._object(o) for o in scenario.objects}
        """Object name -> body id."""
        starts = robot_start_positions(scenario, self.world.start_altitude)
        self.quads = PyBulletQuads(
            self.params,
            self.robot,
            self.client,
            len(scenario.robots),
            collide=True,
            visual=True,
            start_positions=starts,
            surfaces=table_surfaces([(*t.position, *t.size) for t in scenario.tables]),
            shared_airspace=True,
        )
        """The robots (robot order = scenario order)."""
        self.suction = SuctionGrippers(
            self.client, self.quads.body_ids, self.object_ids, self.world.suction
        )
        """One gripper per robot."""

    def _box(
        self, half: list[float], pos: list[float], rgba: list[float], mass: float = 0.0
    ) -> int:
        c = self.client
        col = p.createCollisionShape(p.GEOM_BOX, halfExtents=half, physicsClientId=c)
        vis = p.createVisualShape(p.GEOM_BOX, halfExtents=half, rgbaColor=rgba, physicsClientId=c)
        body = p.createMultiBody(mass, col, vis, pos, physicsClientId=c)
        p.changeDynamics(body, -1, lateralFriction=self.world.object_friction, physicsClientId=c)
        return body

    def _floor(self) -> None:
        sx, sy, _ = self.scenario.workspace.size
        # A thin slab rather than an infinite plane, so the video shows the workspace.
        body = self._box([sx / 2, sy / 2, 0.005], [0.0, 0.0, -0.005], self.world.floor_color)
        self.names[body] = "floor"

    def _table(self, table: Table) -> None:
        sx, sy, h = table.size
        body = self._box([sx / 2, sy / 2, h / 2], [*table.position, h / 2], self.world.table_color)
        self.names[body] = table.name

    def _object(self, obj: SceneObject) -> int:
        table = next(t for t in self.scenario.tables if t.name == obj.table)
        x, y, top = table.slot_position(obj.slot)
        rgba = self.world.colors.get(obj.color, _GREY)
        if obj.mesh is None:
            half = obj.size / 2
            body = self._box([half] * 3, [x, y, top + half], rgba, mass=obj.mass)
        else:
            body = self._mesh_object(obj, [x, y, top], rgba)
        p.changeDynamics(
            body,
            -1,
            activationState=p.ACTIVATION_STATE_DISABLE_SLEEPING,
            physicsClientId=self.client,
        )
        self.names[body] = obj.name
        return body

    def _mesh_object(self, obj: SceneObject, slot_top: list[float], rgba: list[float]) -> int:
        path = Path(str(obj.mesh)).expanduser()
        if not path.is_file():
            raise FileNotFoundError(
                f"{self.scenario.source}: object {obj.name}: mesh file {path} not found"
            )
        mesh: Any = trimesh.load(path, force="mesh")
        mesh.apply_scale(obj.size / float(np.max(mesh.extents)))
        hull = mesh.convex_hull  # a closed solid, so its mass properties are defined
        mesh.apply_translation(-hull.center_mass)
        hull.apply_translation(-hull.center_mass)
        hull.density = obj.mass / hull.volume
        c = self.client
        col = convex_collision(c, hull)
        vis = mesh_visual(c, mesh, rgba)
        pos = [slot_top[0], slot_top[1], slot_top[2] - float(hull.bounds[0][2])]
        body = p.createMultiBody(obj.mass, col, vis, pos, physicsClientId=c)
        p.changeDynamics(
            body,
            -1,
            localInertiaDiagonal=np.diag(hull.moment_inertia).tolist(),
            lateralFriction=self.world.object_friction,
            physicsClientId=c,
        )
        return body

    # ------------------------------------------------------------------ running
    def step(self, actions: np.ndarray) -> None:
        """Apply (n, 4) normalised rotor actions in [-1, 1] for one control step."""
        self.step_rpm(self.params.action_to_rpm(np.asarray(actions, dtype=float)))

    def step_rpm(self, rpm: np.ndarray) -> None:
        """Hold (n, 4) commanded rotor speeds (rpm) for one control step."""
        self.quads.step(rpm)

    def state(self) -> QuadState:
        """The robots' state."""
        return self.quads.state()

    def object_position(self, name: str) -> np.ndarray:
        """(3,) centre-of-mass position of object ``name`` (m)."""
        pos, _ = p.getBasePositionAndOrientation(self.object_ids[name], physicsClientId=self.client)
        return np.asarray(pos)

    def object_bounds(self, name: str) -> tuple[np.ndarray, np.ndarray]:
        """(3,) lowest and (3,) highest corners of object ``name``'s bounding box (m)."""
        low, high = body_bounds(self.client, self.object_ids[name])
        return np.asarray(low), np.asarray(high)

    def set_object_position(self, name: str, pos) -> None:
        """Put object ``name`` level and at rest with its centre at ``pos`` (3,) (m)."""
        place_body(self.client, self.object_ids[name], [float(v) for v in pos], at_rest=True)

    def contacts(self) -> Contacts:
        """Robot-robot and robot-world contacts after the last physics step."""
        held = {i: self.object_ids[name] for name, i in self.suction.holders().items()}
        return report_contacts(self.client, self.quads.body_ids, self.names, held)

    def render(self) -> np.ndarray:
        """(H, W, 3) uint8 RGB frame from :attr:`camera`."""
        return render_rgb(self.client, self.camera)

    def close(self) -> None:
        """Disconnect the PyBullet client."""
        disconnect(self.client)
