"""The ``export`` stage: the motion policy written for use outside htamp, and checked.

``htamp stages=[export] motion=pretrained`` (or ``stages=[motion,export]``) writes, as
artifacts of its run: ``policy.onnx``, ``policy.h`` (a dependency-free C header with the
weights and a forward function), ``motion_policy/`` (an MLflow model:
``mlflow.pyfunc.load_model("runs:/<run id>/motion_policy")``) and
``export_check.json``. Each is compared with the torch actor on random error states;
a disagreement above 1e-5 fails the stage. Then ``policy.h``, compiled into a shared
library, flies the motion stage's PyBullet evaluation beside the torch actor
(``export/policy_h/...`` and ``export/torch/...``). The input scaling and the action mapping
travel with them (the header's comment, the models' metadata).
"""

from __future__ import annotations

import logging

from htamp import atomic
from htamp.config.store import typed_group
from htamp.pipeline.context import StageContext, UserError
from htamp.pipeline.results import StageOutput
from htamp.pipeline.stages.motion import evaluation_env, motion_policy

log = logging.getLogger(__name__)

ONNX_FILE, HEADER_FILE, MODEL_DIR, CHECK_FILE = (
    "policy.onnx",
    "policy.h",
    "motion_policy",
    "export_check.json",
)
NO_POLICY_TO_EXPORT = (
    "stages: 'export' writes the motion policy, and none is available: run the motion stage "
    "before it (stages=[motion,export]) or load one (motion=pretrained, or "
    "motion.pretrained=<run id or path>)"
)
#: Random error states each export is checked on.
CHECK_STATES = 1000


def _metadata(ctx: StageContext, policy, layers) -> dict[str, str]:
    from htamp.sim.params import QuadParams

    params = QuadParams.from_config(typed_group(ctx.cfg, "robot"), typed_group(ctx.cfg, "sim"))
    return {
        "inputs": (
            f"{layers.inputs} floats, the raw error state target minus robot, world frame: "
            "position (m), roll pitch yaw (rad), velocity (m/s), Euler-angle rates (rad/s)"
            + ("; then the position-error integral (m s)" if layers.inputs == 15 else "")
        ),
        "input_scaling": (
            f"inside the model: x * scale, clipped to +-{layers.clip:g}; scale = "
            + ("none" if layers.scale is None else str([round(float(v), 6) for v in layers.scale]))
        ),
        "outputs": f"{layers.outputs} normalised rotor commands in [-1, 1] ({layers.head} head)",
        "action_mapping": (
            f"rotor rpm = hover_rpm * (1 + action_range * a), hover_rpm {params.hover_rpm:.6g}, "
            f"action_range {params.action_range:.6g}"
        ),
        "control_hz": f"{1.0 / params.control_dt:g}",
        "algo": str(policy.spec.get("algo", "")),
        "source": ctx.results.pretrained_source or "this invocation's motion stage",
        "scenario": ctx.scenario.name,
    }


def _flown(ctx: StageContext, policy, header: str) -> dict[str, float]:
    """The motion stage's PyBullet evaluation (hover with and without the payload, the
    tracking starts) flown by the torch actor and by ``policy.h`` compiled and called in
    the loop, side by side: ``export/torch/...``, ``export/policy_h/...`` and the largest
    difference between the two, ``export/policy_h/max_metric_difference``. Empty without
    a C compiler."""
    from htamp.motion import export_check as check
    from htamp.motion.header_actor import header_policy
    from htamp.motion.report import baseline_metrics

    if check.compiler() is None:
        return {}
    motion = typed_group(ctx.cfg, "motion")
    robot, sim = typed_group(ctx.cfg, "robot"), typed_group(ctx.cfg, "sim")
    env = evaluation_env(ctx, motion)
    torch_metrics = baseline_metrics(policy, env, robot, sim, motion.eval, "")
    header_metrics = baseline_metrics(
        header_policy(policy, header), env, robot, sim, motion.eval, ""
    )
    gap = max(abs(header_metrics[k] - torch_metrics[k]) for k in torch_metrics)
    log.info(
        "export: policy.h flown in PyBullet: hover success %.3f (torch %.3f), final error "
        "%.4f m (torch %.4f m), 4 m/s RMSE %.4f m (torch %.4f m)",
        header_metrics["hover/eval/success_rate"],
        torch_metrics["hover/eval/success_rate"],
        header_metrics["hover/eval/final_error_m"],
        torch_metrics["hover/eval/final_error_m"],
        header_metrics["track/eval/rmse_m"],
        torch_metrics["track/eval/rmse_m"],
    )
    return {
        **{f"export/torch/{k}": v for k, v in torch_metrics.items()},
        **{f"export/policy_h/{k}": v for k, v in header_metrics.items()},
        "export/policy_h/max_metric_difference": gap,
    }


def run_export(ctx: StageContext) -> None:
    """Write and check the exported policies; record their errors and the C forward time.

    Raises:
        UserError: no motion policy to export, or one of another architecture.
        RuntimeError: an export disagrees with the torch actor by more than 1e-5.
    """
    import mlflow.pyfunc
    import torch

    from htamp.motion import export_check as check
    from htamp.motion.export import OUTPUT, c_header, onnx_model, policy_layers
    from htamp.tracking.models import save_onnx_pyfunc

    policy = motion_policy(ctx)
    if policy is None:
        raise UserError(NO_POLICY_TO_EXPORT)
    try:
        layers = policy_layers(policy)
    except ValueError as err:
        raise UserError(f"export: {err}") from err
    meta = _metadata(ctx, policy, layers)
    out = ctx.out_dir
    model = onnx_model(layers, meta)
    atomic.write_bytes(out / ONNX_FILE, model.SerializeToString())
    header = c_header(layers, ["htamp motion policy", "", *(f"{k}: {v}" for k, v in meta.items())])
    atomic.write_text(out / HEADER_FILE, header)
    x = check.random_error_states(CHECK_STATES, layers.inputs, ctx.seed)
    with torch.no_grad():
        expected = policy.actor(torch.from_numpy(x)).numpy()
    errors = {"export/onnx_max_abs_error": check.max_error(check.onnx_outputs(model, x), expected)}
    save_onnx_pyfunc(model, out / MODEL_DIR, x[:5], meta)
    served = mlflow.pyfunc.load_model(str(out / MODEL_DIR)).predict(x)  # {output name: array}
    served = served[OUTPUT] if isinstance(served, dict) else served
    errors["export/mlflow_max_abs_error"] = check.max_error(served, expected)
    if check.compiler() is not None:
        c_out, us = check.c_outputs(header, x)
        errors["export/c_max_abs_error"] = check.max_error(c_out, expected)
        errors["export/c_forward_us"] = us
    else:
        log.warning("export: no C compiler on this machine; policy.h is written but not checked")
    atomic.write_json(
        out / CHECK_FILE, {"states": CHECK_STATES, "tolerance": check.TOLERANCE, **errors}
    )
    ctx.recorder.log_metrics(errors, 0)
    bad = {k: v for k, v in errors.items() if k.endswith("_error") and not v <= check.TOLERANCE}
    if bad:
        raise RuntimeError(f"export: the exported policy disagrees with the torch actor: {bad}")
    flown = _flown(ctx, policy, header)
    ctx.recorder.log_metrics(flown, 0)
    errors.update(flown)
    atomic.write_json(
        out / CHECK_FILE, {"states": CHECK_STATES, "tolerance": check.TOLERANCE, **errors}
    )
    artifacts = {
        "onnx": out / ONNX_FILE,
        "header": out / HEADER_FILE,
        "mlflow_model": out / MODEL_DIR,
    }
    ctx.results.export = StageOutput(errors, artifacts, {"metadata": meta})


def restore_export(ctx: StageContext) -> None:
    """Put the result of a finished export stage, read back from its check file, into
    ``ctx.results.export`` (a resume does this for a stage that finished before)."""
    data = ctx.read_finished(CHECK_FILE)
    metrics = {k: v for k, v in data.items() if k.startswith("export/")}
    files = {"onnx": ONNX_FILE, "header": HEADER_FILE, "mlflow_model": MODEL_DIR}
    ctx.results.export = StageOutput(metrics, {k: ctx.out_dir / f for k, f in files.items()})
