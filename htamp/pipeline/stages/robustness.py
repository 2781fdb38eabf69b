"""The ``robustness`` stage: the learned motion policy and the classical controllers
flown on airframes that are not the model (:mod:`htamp.motion.robustness`).

``htamp stages=[robustness] motion=pretrained`` (or ``stages=[motion,robustness]``)
logs, for the policy, ``robustness/<case>/hover_success_rate``, ``.../hover_final_error_m``
and ``.../track_rmse_m`` (the headline cases ``nominal`` and ``all``, every perturbation
drawn together), and the same under ``robustness/<controller>/<case>/`` for ``pid`` and
``geometric``; artifacts ``robustness.json`` (the rows), ``robustness.md`` (a table) and
``robustness.png`` (hover success and 4 m/s RMSE against each perturbation's size).
"""

from __future__ import annotations

import logging
from typing import Any

from htamp import atomic
from htamp.config.store import typed_group
from htamp.pipeline.context import StageContext, UserError
from htamp.pipeline.results import StageOutput
from htamp.pipeline.stages.motion import evaluation_env, motion_policy

log = logging.getLogger(__name__)

TABLE_FILE, MARKDOWN_FILE, PLOT_FILE = "robustness.json", "robustness.md", "robustness.png"
ARTIFACTS = {"table": TABLE_FILE, "markdown": MARKDOWN_FILE, "plot": PLOT_FILE}
NO_POLICY = (
    "robustness.controllers: 'policy' flies the learned motion policy, and none is available: "
    "run the motion stage before it (stages=[motion,robustness]), load one (motion=pretrained), "
    "or fly only the classical controllers (robustness.controllers=[pid,geometric])"
)


def _controllers(ctx: StageContext, names: list[str], robot, sim) -> dict[str, Any]:
    from htamp.mission.controllers import PidController
    from htamp.mission.geometric import GeometricController
    from htamp.motion.evaluate import ControllerSpec
    from htamp.sim.params import QuadParams

    params = QuadParams.from_config(robot, sim)  # the model the controllers are built on
    mission = typed_group(ctx.cfg, "mission")
    out: dict[str, Any] = {}
    for name in names:
        if name == "policy":
            out[name] = motion_policy(ctx)
            if out[name] is None:
                raise UserError(NO_POLICY)
        elif name == "pid":
            out[name] = ControllerSpec(lambda n: PidController(params, mission.pid, n), "pid")
        else:
            out[name] = ControllerSpec(
                lambda n: GeometricController(params, mission.geometric, n), name
            )
    return out


def metric_names(rows: list[dict]) -> dict[str, float]:
    """The rows as metrics: the policy's under ``robustness/<case>/``, another
    controller's under ``robustness/<controller>/<case>/``."""
    from htamp.motion.robustness import METRICS

    out = {}
    for row in rows:
        who = "" if row["controller"] == "policy" else f"{row['controller']}/"
        out.update({f"robustness/{who}{row['case']}/{m}": row[m] for m in METRICS})
    return out


def _markdown(rows: list[dict]) -> str:
    names = sorted({r["controller"] for r in rows}, key=["policy", "pid", "geometric"].index)
    cases = list(dict.fromkeys(r["case"] for r in rows))
    by = {(r["case"], r["controller"]): r for r in rows}
    head = "| case | " + " | ".join(f"{n}: hover success, error m, 4 m/s RMSE m" for n in names)
    lines = [head + " |", "|---" * (len(names) + 1) + "|"]
    for case in cases:
        cells = [
            f"{by[case, n]['hover_success_rate']:.2f}, {by[case, n]['hover_final_error_m']:.3f}, "
            f"{by[case, n]['track_rmse_m']:.3f}"
            for n in names
        ]
        lines.append(f"| {case} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def run_robustness(ctx: StageContext) -> None:
    """Fly the envelope; record its metrics, table and plot."""
    from htamp.motion.robustness import envelope
    from htamp.viz.robustness_plots import plot_envelope

    cfg = typed_group(ctx.cfg, "robustness")
    motion = typed_group(ctx.cfg, "motion")
    robot, sim = typed_group(ctx.cfg, "robot"), typed_group(ctx.cfg, "sim")
    controllers = _controllers(ctx, cfg.controllers, robot, sim)
    env = evaluation_env(ctx, motion)
    rows = envelope(cfg, controllers, env, robot, sim, motion.eval, ctx.seed)
    metrics = metric_names(rows)
    ctx.recorder.log_metrics(metrics, 0)
    out = ctx.out_dir
    atomic.write_json(out / TABLE_FILE, {"rows": rows})
    atomic.write_text(out / MARKDOWN_FILE, _markdown(rows))
    plot_envelope(rows, out / PLOT_FILE)
    for row in rows:
        if row["case"] in ("nominal", "all"):
            log.info(
                "robustness %s, %s: hover success %.2f, error %.3f m, 4 m/s RMSE %.3f m",
                row["controller"],
                row["case"],
                row["hover_success_rate"],
                row["hover_final_error_m"],
                row["track_rmse_m"],
            )
    artifacts = {k: out / f for k, f in ARTIFACTS.items()}
    ctx.results.robustness = StageOutput(metrics, artifacts, {"rows": rows})


def restore_robustness(ctx: StageContext) -> None:
    """Put a finished robustness stage's rows, read back from its table, into
    ``ctx.results.robustness`` (a resume does this for a stage that finished before)."""
    rows = ctx.read_finished(TABLE_FILE)["rows"]
    ctx.results.robustness = StageOutput(
        metric_names(rows), {k: ctx.out_dir / f for k, f in ARTIFACTS.items()}, {"rows": rows}
    )
