"""Headless RGB frames of a PyBullet world with the TinyRenderer (no display, no GPU)."""

from __future__ import annotations

import numpy as np

from htamp.config.sim import RenderConfig
from htamp.sim.bullet import p


def render_rgb(client: int, cfg: RenderConfig) -> np.ndarray:
    """One frame from the configured camera.

    Returns:
        (height, width, 3) uint8 RGB image.
    """
    view = p.computeViewMatrixFromYawPitchRoll(
        cameraTargetPosition=list(cfg.target),
        distance=cfg.distance,
        yaw=cfg.yaw_deg,
        pitch=cfg.pitch_deg,
        roll=0.0,
        upAxisIndex=2,
        physicsClientId=client,
    )
    proj = p.computeProjectionMatrixFOV(
        fov=cfg.fov_deg,
        aspect=cfg.width / cfg.height,
        nearVal=cfg.near,
        farVal=cfg.far,
        physicsClientId=client,
    )
    _, _, rgba, _, _ = p.getCameraImage(
        cfg.width,
        cfg.height,
        viewMatrix=view,
        projectionMatrix=proj,
        renderer=p.ER_TINY_RENDERER,
        physicsClientId=client,
    )
    return np.asarray(rgba, dtype=np.uint8).reshape(cfg.height, cfg.width, 4)[..., :3].copy()


def marker(client: int, radius: float, rgba: list[float]) -> int:
    """A visual-only sphere (no collision, no mass) to show a target in renders."""
    vis = p.createVisualShape(p.GEOM_SPHERE, radius=radius, rgbaColor=rgba, physicsClientId=client)
    return p.createMultiBody(0.0, -1, vis, [0.0, 0.0, 0.0], physicsClientId=client)
