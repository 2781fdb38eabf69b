"""The reported evaluation of a motion policy (PyBullet), its metrics and its figures."""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from pathlib import Path

from htamp.config.motion import MotionEvalConfig
from htamp.config.motion_env import MotionEnvConfig
from htamp.config.robot import RobotConfig
from htamp.config.sim import SimConfig
from htamp.learn.policy import MotionPolicy
from htamp.motion.evaluate import (
    ControllerSpec,
    HoverResult,
    TrackResult,
    circle_phases,
    evaluate_hovers,
    evaluate_track,
)
from htamp.viz.motion_plots import (
    ErrorTrace,
    plot_learning_curves,
    plot_pair,
    plot_tracking,
    plot_tracking_error,
)

HOVER_SUCCESS = "hover/eval/success_rate"
HOVER_ERROR = "hover/eval/final_error_m"
HOVER_PAYLOAD_SUCCESS = "hover/eval/payload_success_rate"
HOVER_PAYLOAD_ERROR = "hover/eval/payload_final_error_m"
TRACK_RMSE = "track/eval/rmse_m"
TRACK_RMSE_HOVER_ONLY = "track/eval/rmse_hover_only_m"
TRACK_PAIR_RMSE = "track/eval/pair_rmse_m"
TRACK_RMSE_PHASES = "track/eval/rmse_phases_m"
TRACK_RMSE_HOVER_ONLY_PHASES = "track/eval/rmse_hover_only_phases_m"
TRACK_SETTLE = "track/eval/settle_s"
TRAIN_WALL = "motion/train/wall_s"
TRAIN_STEPS = "motion/train/env_steps"
STAGE_WALL = "{stage}/train/wall_s"
"""Training seconds of one curriculum stage, checks included (``hover/train/wall_s``: the
time to pass the hover stage)."""
PEAK_RSS = "motion/peak_rss_mb"
"""The process's peak resident memory when the motion stage ends (MB): the job's own where
each job runs in a process of its own (``htamp`` alone, or a process-per-job launcher)."""

#: Figure files written next to the policy (paper figures 4, 5 and 6, and figure 5's
#: error over time).
FIG_CURVES, FIG_TRACKING, FIG_PAIR, FIG_TRACK_ERROR = (
    "fig4_learning_curves.png",
    "fig5_tracking.png",
    "fig6_two_quadrotors.png",
    "fig5_tracking_error.png",
)


@dataclass
class MotionReport:
    """Every evaluation of one policy (PyBullet), and its metrics under docs/architecture.md
    section 8 names."""

    hover: HoverResult
    """Hover, no payload."""
    hover_payload: HoverResult
    """Hover carrying ``payload_kg`` held by suction."""
    track: TrackResult
    """``track_phases`` robots around the circle, one lap after the transient (the first
    starts at angle 0: the contract's RMSE)."""
    track_hover_only: TrackResult | None
    """The same flight with the hover-only policy (None when there is none)."""
    pair: TrackResult | None
    """Two robots half a lap apart, same policy (None when ``pair`` is off)."""
    by_speed: dict[float, tuple[TrackResult, TrackResult | None]]
    """Speed -> the curriculum and the hover-only policy at each of ``extra_track_speeds``."""
    settle_radius_m: float
    """Error within which a tracking robot counts as settled (``success_radius``)."""

    @property
    def metrics(self) -> dict[str, float]:
        """Metric name -> value."""
        out = {
            HOVER_SUCCESS: self.hover.success_rate,
            HOVER_ERROR: self.hover.final_error_m,
            HOVER_PAYLOAD_SUCCESS: self.hover_payload.success_rate,
            HOVER_PAYLOAD_ERROR: self.hover_payload.final_error_m,
            TRACK_RMSE: self.track.rmse_m[0],
            TRACK_RMSE_PHASES: self.track.mean_rmse_m,
            TRACK_SETTLE: self.track.median_settle_s(self.settle_radius_m),
        }
        if self.track_hover_only is not None:
            out[TRACK_RMSE_HOVER_ONLY] = self.track_hover_only.rmse_m[0]
            out[TRACK_RMSE_HOVER_ONLY_PHASES] = self.track_hover_only.mean_rmse_m
        if self.pair is not None:
            out[TRACK_PAIR_RMSE] = self.pair.mean_rmse_m
        for speed, (res, base) in self.by_speed.items():
            out[f"track/eval/rmse_at_{speed:g}ms_m"] = res.rmse_m[0]
            if base is not None:
                out[f"track/eval/rmse_hover_only_at_{speed:g}ms_m"] = base.rmse_m[0]
        return out


GEOMETRIC_PREFIX = "baseline/geometric/"
"""Prefix of the geometric controller's metrics (the same names as the policy's after it)."""


def baseline_metrics(
    spec: ControllerSpec | MotionPolicy,
    env: MotionEnvConfig,
    robot: RobotConfig,
    sim: SimConfig,
    cfg: MotionEvalConfig,
    prefix: str = GEOMETRIC_PREFIX,
) -> dict[str, float]:
    """A controller (or another policy) through the policy's reported evaluation (hover
    with and without the payload, the tracking starts, the extra speeds; no pair), as
    ``<prefix><metric>``."""
    return prefixed(evaluate_baseline(spec, env, robot, sim, cfg), prefix)


def evaluate_baseline(
    spec: ControllerSpec | MotionPolicy,
    env: MotionEnvConfig,
    robot: RobotConfig,
    sim: SimConfig,
    cfg: MotionEvalConfig,
) -> MotionReport:
    """:func:`evaluate_policy` of a controller or policy compared with the trained one:
    no hover-only policy, no pair."""
    return evaluate_policy(spec, env, robot, sim, dataclasses.replace(cfg, pair=False))


def prefixed(report: MotionReport, prefix: str = GEOMETRIC_PREFIX) -> dict[str, float]:
    """``report``'s metrics as ``<prefix><metric>``."""
    return {prefix + k: v for k, v in report.metrics.items()}


def evaluate_policy(
    policy: MotionPolicy | ControllerSpec,
    env: MotionEnvConfig,
    robot: RobotConfig,
    sim: SimConfig,
    cfg: MotionEvalConfig,
    hover_only: MotionPolicy | None = None,
) -> MotionReport:
    """Hover (with and without payload), tracking (and the hover-only policy's), the pair."""
    hover, payload = evaluate_hovers(policy, env, robot, sim, cfg, [0.0, cfg.payload_kg])
    phases = circle_phases(cfg.track_phases)
    track = evaluate_track(policy, env, robot, sim, cfg, phases=phases)
    baseline = (
        evaluate_track(hover_only, env, robot, sim, cfg, phases=phases)
        if hover_only is not None
        else None
    )
    pair_env = (
        env
        if cfg.pair_speed is None
        else dataclasses.replace(
            env, track=dataclasses.replace(env.track, speed=float(cfg.pair_speed))
        )
    )
    pair = (
        evaluate_track(policy, pair_env, robot, sim, cfg, phases=[0.0, math.pi])
        if cfg.pair
        else None
    )
    by_speed = {}
    for speed in cfg.extra_track_speeds:
        at = dataclasses.replace(env, track=dataclasses.replace(env.track, speed=float(speed)))
        by_speed[float(speed)] = (
            evaluate_track(policy, at, robot, sim, cfg),
            evaluate_track(hover_only, at, robot, sim, cfg) if hover_only else None,
        )
    return MotionReport(hover, payload, track, baseline, pair, by_speed, cfg.success_radius)


def write_figures(
    report: MotionReport,
    curves: dict[str, dict],
    env: MotionEnvConfig,
    out_dir: Path,
    pair_speed: float | None = None,
    baseline: tuple[str, TrackResult] | None = None,
) -> list[Path]:
    """Figures 4 (if there are curves), 5, its error over time (with ``baseline``'s, a
    name and its tracking flight, when given) and 6 (if the pair flew) into ``out_dir``."""
    reference = (env.track.center, env.track.radius)
    files = []
    if curves:
        files.append(plot_learning_curves(curves, out_dir / FIG_CURVES))
    flown = {"curriculum": report.track}
    if report.track_hover_only is not None:
        flown["hover only"] = report.track_hover_only
    if baseline is not None:
        flown[baseline[0]] = baseline[1]
    radius = report.settle_radius_m
    traces = {
        label: ErrorTrace(
            res.errors_m, res.control_dt, res.mean_rmse_m, res.median_settle_s(radius)
        )
        for label, res in flown.items()
    }
    files.append(
        plot_tracking_error(
            traces,
            radius,
            report.track.window[0] * report.track.control_dt,
            out_dir / FIG_TRACK_ERROR,
            title=f"Distance to a target at {env.track.speed:g} m/s, from rest",
        )
    )
    flights = [(env.track.speed, report.track, report.track_hover_only, out_dir / FIG_TRACKING)]
    flights += [
        (v, res, base, out_dir / FIG_TRACKING.replace(".png", f"_{v:g}ms.png"))
        for v, (res, base) in report.by_speed.items()
    ]
    for speed, res, base, path in flights:
        paths = {"curriculum": (res.positions[:, 0], res.rmse_m[0])}
        if base is not None:
            paths["hover only"] = (base.positions[:, 0], base.rmse_m[0])
        files.append(
            plot_tracking(
                reference, paths, path, res.window, title=f"Tracking a target at {speed:g} m/s"
            )
        )
    if report.pair is not None:
        speed = env.track.speed if pair_speed is None else pair_speed
        files.append(
            plot_pair(
                reference,
                report.pair.positions,
                report.pair.targets,
                report.pair.rmse_m,
                out_dir / FIG_PAIR,
                title=f"Two quadrotors, one policy, targets at {speed:g} m/s",
            )
        )
    return files


def downsample(values: list[float], points: int = 2000) -> list[float]:
    """At most ``points`` bin means of ``values`` (learning curves stored with a policy)."""
    if len(values) <= points:
        return [float(v) for v in values]
    size = len(values) / points
    return [
        float(
            sum(values[int(i * size) : int((i + 1) * size)])
            / max(1, int((i + 1) * size) - int(i * size))
        )
        for i in range(points)
    ]
