"""The robustness envelope: how hover and tracking degrade when the flying airframe is
not the model a controller knows (``sim.airframe``, ``robot.motor_time_constant``).

Each perturbation is flown alone at each size of :class:`RobustnessConfig`, then every
perturbation at once on ``draws`` airframes drawn in its ``all_*`` ranges (their metrics
averaged). A case is one PyBullet evaluation (:func:`htamp.motion.evaluate.evaluate_hover`
without a payload, and :func:`~htamp.motion.evaluate.evaluate_track` from angle 0),
for each controller, built against the model (the nominal robot and sim configs).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterator
from dataclasses import dataclass
from typing import Any

import numpy as np

from htamp.config.motion import MotionEvalConfig
from htamp.config.motion_env import MotionEnvConfig
from htamp.config.robot import RobotConfig
from htamp.config.robustness import CRAZYFLIE_NOISE, RobustnessConfig
from htamp.config.sim import SimConfig
from htamp.motion.evaluate import evaluate_hover, evaluate_track

#: The metrics of a case, as the stage logs them after ``robustness/<case>/``.
METRICS = ("hover_success_rate", "hover_final_error_m", "track_rmse_m")


@dataclass(frozen=True)
class Case:
    """One airframe (or a set of drawn ones) to fly."""

    name: str
    """``nominal``, ``all``, or ``<perturbation>_<size>`` (e.g. ``mass_error_-0.1``)."""
    kind: str
    """The perturbation (``nominal``, ``all``, or a key of :class:`RobustnessConfig`)."""
    size: float
    """Its size (0 for ``nominal`` and ``all``)."""
    airframes: tuple[tuple[RobotConfig, SimConfig], ...]
    """The robot and sim configs flown (one, or ``draws`` for ``all``)."""


def _airframe(robot: RobotConfig, sim: SimConfig, **changes: Any) -> tuple:
    lag = changes.pop("motor_lag_s", None)
    noise = changes.pop("noise_scale", None)
    if noise is not None:
        changes.update({k: v * noise for k, v in CRAZYFLIE_NOISE.items()})
    robot = robot if lag is None else dataclasses.replace(robot, motor_time_constant=lag)
    frame = dataclasses.replace(sim.airframe, **changes)
    return robot, dataclasses.replace(sim, airframe=frame)


def cases(cfg: RobustnessConfig, robot: RobotConfig, sim: SimConfig, seed: int) -> Iterator[Case]:
    """Nominal, each perturbation alone at each size, then all of them drawn together."""
    yield Case("nominal", "nominal", 0.0, ((robot, sim),))
    for kind in (
        "mass_error",
        "inertia_error",
        "thrust_error",
        "motor_lag_s",
        "latency_steps",
        "noise_scale",
    ):
        for size in getattr(cfg, kind):
            value = int(size) if kind == "latency_steps" else float(size)
            yield Case(
                f"{kind}_{size:g}", kind, float(size), (_airframe(robot, sim, **{kind: value}),)
            )
    if cfg.draws:
        rng = np.random.default_rng(seed)
        drawn = []
        for _ in range(cfg.draws):
            m, i = rng.uniform(-cfg.all_mass_error, cfg.all_mass_error, 2)
            t = rng.uniform(-cfg.all_thrust_error, cfg.all_thrust_error)
            drawn.append(
                _airframe(
                    robot,
                    sim,
                    mass_error=float(m),
                    inertia_error=float(i),
                    thrust_error=float(t),
                    motor_lag_s=float(rng.uniform(0.0, cfg.all_motor_lag_s)),
                    latency_steps=cfg.all_latency_steps,
                    noise_scale=cfg.all_noise_scale,
                )
            )
        yield Case("all", "all", 0.0, tuple(drawn))


def fly(case: Case, controller: Any, env: MotionEnvConfig, cfg: MotionEvalConfig) -> dict:
    """The :data:`METRICS` of ``controller`` (a motion policy, or a
    :class:`~htamp.motion.evaluate.ControllerSpec` built against the model) on ``case``,
    averaged over its airframes."""
    rows = []
    for robot, sim in case.airframes:
        hover = evaluate_hover(controller, env, robot, sim, cfg)
        track = evaluate_track(controller, env, robot, sim, cfg, phases=[0.0])
        rows.append((hover.success_rate, hover.final_error_m, track.rmse_m[0]))
    return dict(zip(METRICS, (float(v) for v in np.mean(rows, axis=0)), strict=True))


def envelope(
    cfg: RobustnessConfig,
    controllers: dict[str, Any],
    env: MotionEnvConfig,
    robot: RobotConfig,
    sim: SimConfig,
    eval_cfg: MotionEvalConfig,
    seed: int,
) -> list[dict[str, Any]]:
    """One row per case and controller: case, kind, size, controller and the metrics."""
    eval_cfg = dataclasses.replace(eval_cfg, hover_episodes=cfg.hover_episodes)
    return [
        {
            "case": case.name,
            "kind": case.kind,
            "size": case.size,
            "controller": name,
            **fly(case, make, env, eval_cfg),
        }
        for case in cases(cfg, robot, sim, seed)
        for name, make in controllers.items()
    ]
