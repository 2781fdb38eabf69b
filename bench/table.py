"""What the benchmarks share: aligned plain-text tables, and configs with ``--set`` overrides."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from omegaconf import OmegaConf


def with_overrides(schema: Any, overrides: Sequence[str]) -> Any:
    """An instance of the config dataclass ``schema`` (a class, or an instance to start
    from) with ``key=value`` dot-list overrides."""
    merged = OmegaConf.merge(OmegaConf.structured(schema), OmegaConf.from_dotlist(list(overrides)))
    return OmegaConf.to_object(merged)


def print_table(columns: Sequence[str], rows: Sequence[Sequence[object]]) -> None:
    """Print ``rows`` under ``columns``, right-aligned, with a rule under the header."""
    cells = [tuple(columns), *[tuple(map(str, r)) for r in rows]]
    widths = [max(len(row[i]) for row in cells) for i in range(len(columns))]
    for k, row in enumerate(cells):
        print("  ".join(c.rjust(w) for c, w in zip(row, widths, strict=True)), flush=True)
        if k == 0:
            print("  ".join("-" * w for w in widths))
