"""Flattening a resolved config into MLflow params within MLflow's limits."""

from __future__ import annotations

import json
from collections.abc import Iterator, Mapping
from typing import Any

#: MLflow's limits (mlflow.utils.validation), repeated so that callers need not import mlflow.
MAX_PARAM_VALUE = 6000
MAX_KEY = 250
MAX_PER_BATCH = 100


def flatten(node: Any, prefix: str = "") -> dict[str, str]:
    """Dotted keys -> string values. Lists of mappings are indexed (``tables.0.name``);
    lists of scalars stay one JSON value. Over-long values are cut with a marker."""
    out: dict[str, str] = {}
    if isinstance(node, Mapping):
        items: Iterator = ((str(k), v) for k, v in node.items())
    elif isinstance(node, list | tuple) and any(
        isinstance(v, Mapping | list | tuple) for v in node
    ):
        items = ((str(i), v) for i, v in enumerate(node))
    else:
        value = json.dumps(node) if isinstance(node, list | tuple) else str(node)
        if len(value) > MAX_PARAM_VALUE:
            value = value[: MAX_PARAM_VALUE - 14] + "...(truncated)"
        return {prefix[:MAX_KEY]: value}
    for key, value in items:
        out.update(flatten(value, f"{prefix}.{key}" if prefix else key))
    if not out and prefix:
        out[prefix[:MAX_KEY]] = "{}" if isinstance(node, Mapping) else "[]"
    return out


def batches(params: Mapping[str, str], size: int = MAX_PER_BATCH) -> Iterator[dict[str, str]]:
    """Split ``params`` into dicts of at most ``size`` entries (MLflow's per-call limit)."""
    keys = sorted(params)
    for i in range(0, len(keys), size):
        yield {k: params[k] for k in keys[i : i + size]}
