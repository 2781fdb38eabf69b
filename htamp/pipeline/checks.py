"""Checks of an invocation's inputs that run before anything is built or recorded."""

from __future__ import annotations

from htamp.pipeline.context import UserError
from htamp.pipeline.stages import stage_names
from htamp.pipeline.stages.export import NO_POLICY_TO_EXPORT

#: Largest seed: NumPy's legacy generator takes 0 .. 2^32 - 1.
MAX_SEED = 2**32 - 1


def check_tracking(cfg) -> None:
    """Raise UserError, within seconds, when the tracking server the invocation records
    into does not answer as an MLflow server; bound every later call to it."""
    from htamp.tracking.locations import configured_uri
    from htamp.tracking.store_check import checked_store

    if not cfg.tracking.enabled:
        return
    problem = checked_store(configured_uri(cfg.tracking.uri), float(cfg.tracking.timeout_s))
    if problem:
        raise UserError(f"tracking.uri: {problem}")


def check_device(name: str) -> None:
    """Raise UserError when ``motion.device`` names a device this torch cannot reach."""
    kind = name.split(":")[0]
    if kind == "cpu":
        return
    import torch

    backend = {"cuda": torch.cuda, "mps": torch.backends.mps, "xpu": getattr(torch, "xpu", None)}
    module = backend.get(kind)
    if module is None or not module.is_available():
        raise UserError(
            f"motion.device: {name} is not available to this torch ({torch.__version__}); "
            "train on motion.device=cpu or on a machine with that device"
        )
    if kind != "mps" and ":" in name and int(name.split(":")[1]) >= module.device_count():
        raise UserError(
            f"motion.device: {name} does not exist here ({module.device_count()} {kind} devices)"
        )


def check_task_size(cfg, scenario) -> None:
    """Raise UserError when a stage would enumerate a task model larger than
    ``task.max_states``: the mission stage (its executor follows the enumerated model) or
    the task stage under ``task.model=exact`` (``auto`` samples a model that large)."""
    from htamp.plan.size import model_size

    stages = set(stage_names(cfg))
    exact = str(getattr(cfg.task.model, "value", cfg.task.model)) == "exact"
    if not ("mission" in stages or ("task" in stages and exact)):
        return
    size = model_size(scenario)
    if size.states_bound > cfg.task.max_states:
        needs = "the mission stage follows" if "mission" in stages else "task.model=exact asks for"
        raise UserError(
            f"task.max_states: the task model of scenario '{scenario.name}' may reach up to "
            f"{size.states_bound:,} states ({len(scenario.robots)} robots, {len(scenario.tables)} tables, "
            f"{len(scenario.objects)} objects; {size.joint_actions:,} joint actions), more than "
            f"task.max_states={cfg.task.max_states:,}, and {needs} the enumerated model: use fewer robots, "
            "tables or objects, raise task.max_states, or run stages=[task] (it samples a model this large)"
        )


def _policy_before(cfg, names: list[str], stage: str) -> bool:
    """Whether a motion policy reaches ``stage``: trained by a motion stage before it, or
    ``motion.pretrained``."""
    trained = "motion" in names and names.index("motion") < names.index(stage)
    return trained or bool(cfg.motion.get("pretrained"))


def check_inputs(cfg) -> None:
    """Raise UserError, before any work, for a seed out of range, or when the stages lack an input they need: a
    learned motion policy for ``mission.controller=policy`` (from the motion stage of this
    invocation, or ``motion.pretrained``) wherever PyBullet flights are needed."""
    if not 0 <= int(cfg.seed) <= MAX_SEED:
        raise UserError(
            f"seed: must be in 0..{MAX_SEED} (what NumPy's and torch's generators take), got {cfg.seed}"
        )
    spec = cfg.motion.get("pretrained")
    if spec:
        from htamp.motion.pretrained import check_pretrained

        try:  # a policy file is read and checked here, before anything is built
            check_pretrained(str(spec))
        except (ValueError, OSError) as err:
            message = str(err)
            raise UserError(
                message
                if message.startswith("motion.pretrained")
                else f"motion.pretrained: {message}"
            ) from err
    names = stage_names(cfg)
    from htamp.config.mission import ControllerKind

    controller = str(getattr(cfg.mission.controller, "value", cfg.mission.controller))
    flies = "mission" in names or "uncertainty" in names
    if flies and controller == ControllerKind.policy_h.value:
        from htamp.motion.export_check import compiler

        if compiler() is None:
            raise UserError(
                "mission.controller: 'policy_h' compiles the motion policy's C header, and "
                "no C compiler (cc, gcc or clang) is on this machine's PATH"
            )
    if "motion" in names:
        check_device(str(cfg.motion.device))
    flies_policy = "policy" in list(cfg.robustness.controllers)
    if "robustness" in names and flies_policy and not _policy_before(cfg, names, "robustness"):
        from htamp.pipeline.stages.robustness import NO_POLICY

        raise UserError(NO_POLICY)
    if "export" in names and not _policy_before(cfg, names, "export"):
        raise UserError(NO_POLICY_TO_EXPORT)
    if (
        flies
        and ControllerKind(controller).learned
        and "motion" not in names
        and not cfg.motion.get("pretrained")
    ):
        why = "the mission" if "mission" in names else "uncertainty=measured"
        plain = (
            ""
            if "mission" in names
            else "; or plan without flights: uncertainty=none or uncertainty=fixed"
        )
        raise UserError(
            f"mission.controller: '{controller}' flies the learned motion policy for {why}, but none is available: "
            "add the motion stage (stages=[motion,...]), set motion.pretrained=<run id or path> "
            f"(or motion=pretrained), or fly the PID baseline with mission.controller=pid{plain}"
        )
