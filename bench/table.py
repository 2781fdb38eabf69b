"""What the benchmarks share: aligned plain-text tables, and configs: ``htamp``'s as Hydra
composes it, and config dataclasses with ``--set`` overrides.

``tools/tune_geometric.py`` uses it too (it puts bench/ on ``sys.path``); nothing here
may import from ``tests/``.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from omegaconf import OmegaConf


def with_overrides(schema: Any, overrides: Sequence[str]) -> Any:
    """An instance of the config dataclass ``schema`` (a class, or an instance to start
    from) with ``key=value`` dot-list overrides."""
    merged = OmegaConf.merge(OmegaConf.structured(schema), OmegaConf.from_dotlist(list(overrides)))
    return OmegaConf.to_object(merged)


def composed_config(overrides: list[str]) -> Any:
    """``htamp``'s config as Hydra composes it with ``overrides``."""
    from hydra import compose, initialize_config_dir

    from htamp.cli import CONF_DIR

    with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
        return compose(config_name="config", overrides=overrides)


def composed(overrides: list[str]) -> tuple:
    """The motion, robot, sim and mission groups of ``htamp``'s config with ``overrides``."""
    return motion_groups(composed_config(overrides))


def motion_groups(cfg: Any) -> tuple:
    """The motion, robot, sim and mission groups of a composed config, as the motion stage
    sees them (the scenario's workspace)."""
    import dataclasses

    from htamp.config.scenario_file import scenario_from_config
    from htamp.config.store import typed_group

    motion = typed_group(cfg, "motion")
    size = list(scenario_from_config(cfg.scenario).workspace.size)
    termination = dataclasses.replace(motion.env.termination, workspace_size=size)
    motion = dataclasses.replace(
        motion, env=dataclasses.replace(motion.env, termination=termination)
    )
    return motion, typed_group(cfg, "robot"), typed_group(cfg, "sim"), typed_group(cfg, "mission")


def print_table(columns: Sequence[str], rows: Sequence[Sequence[object]]) -> None:
    """Print ``rows`` under ``columns``, right-aligned, with a rule under the header."""
    cells = [tuple(columns), *[tuple(map(str, r)) for r in rows]]
    widths = [max(len(row[i]) for row in cells) for i in range(len(columns))]
    for k, row in enumerate(cells):
        print("  ".join(c.rjust(w) for c, w in zip(row, widths, strict=True)), flush=True)
        if k == 0:
            print("  ".join("-" * w for w in widths))
