"""The plan printed by ``dry_run=true``: what would run, on what, recorded where."""

from __future__ import annotations

from pathlib import Path

from omegaconf import DictConfig

from htamp.config.scenario import Scenario


def describe_plan(cfg: DictConfig, scenario: Scenario, stages: list[str], out_dir: Path) -> str:
    """A human-readable summary of an invocation, without running anything."""
    from htamp.tracking.locations import resolve_uri

    lines = [
        f"htamp plan (dry run): scenario '{scenario.name}' from {scenario.source}",
        f"  workspace   {' x '.join(f'{v:g}' for v in scenario.workspace.size)} m",
    ]
    for t in scenario.tables:
        here = [o.name for o in scenario.objects if o.table == t.name]
        lines.append(
            f"  table       {t.name} at ({t.position[0]:g}, {t.position[1]:g}), "
            f"{t.slots} slots, holds {', '.join(here) or 'nothing'}"
        )
    lines.append("  goals       " + ", ".join(f"{c} -> {t}" for c, t in scenario.goals.items()))
    lines.append(
        "  robots      " + ", ".join(f"{r.name} at {r.start_table}" for r in scenario.robots)
    )
    lines.append(
        f"  stages      {' -> '.join(stages) if stages else '(none: record the invocation only)'}"
    )
    from htamp.config.store import typed_group
    from htamp.plan.size import enumerates, model_size

    size = model_size(scenario)
    how = "enumerated" if enumerates(typed_group(cfg, "task"), scenario) else "sampled"
    lines.append(
        f"  task model  at most {size.states_bound:,} states (bound; task.max_states "
        f"{cfg.task.max_states:,}), {size.joint_actions:,} joint actions; {how} (task.model={getattr(cfg.task.model, 'value', cfg.task.model)})"
    )
    lines.append(f"  seed        {cfg.seed}, preset {cfg.preset.name}")
    where = resolve_uri(cfg.tracking.uri) if cfg.tracking.enabled else "off (tracking=none)"
    lines.append(f"  tracking    {where}, experiment '{scenario.name}'")
    lines.append(f"  run dir     {out_dir}")
    return "\n".join(lines)
