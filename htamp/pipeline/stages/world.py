"""The PyBullet warehouse and the controller that the mission and uncertainty stages fly."""

from __future__ import annotations

from typing import TYPE_CHECKING

from htamp.config.mission import MissionConfig
from htamp.config.store import typed_group
from htamp.pipeline.context import StageContext, UserError
from htamp.pipeline.stages.motion import motion_policy

if TYPE_CHECKING:
    from htamp.mission.controllers import Controller
    from htamp.sim.warehouse import Warehouse


def warehouse_and_controller(ctx: StageContext) -> tuple[Warehouse, Controller, MissionConfig]:
    """The scenario's warehouse, the controller ``mission.controller`` names (flying the
    motion policy of :func:`~htamp.pipeline.stages.motion.motion_policy`), and the
    mission config.

    Raises:
        UserError: ``mission.controller=policy`` and no motion policy is available.
    """
    from htamp.mission.policies import MissingPolicyError, make_controller
    from htamp.sim.warehouse import Warehouse

    cfg: MissionConfig = typed_group(ctx.cfg, "mission")
    robot, sim = typed_group(ctx.cfg, "robot"), typed_group(ctx.cfg, "sim")
    policy = motion_policy(ctx)
    w = Warehouse(ctx.scenario, robot, sim, cfg.world, cfg.recording.camera)
    try:
        return w, make_controller(cfg, w.params, len(ctx.scenario.robots), policy), cfg
    except MissingPolicyError as err:
        w.close()
        raise UserError(str(err)) from err
