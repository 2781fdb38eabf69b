"""The package's shape: imports point down the layers, PyBullet stays in ``sim``, files stay small.

Read from the source with ``ast``, so every import counts: module level, inside
functions, and under ``TYPE_CHECKING``.
"""

from __future__ import annotations

import ast
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1] / "htamp"

#: Layer of each top-level part of the package, lowest first. A module may import its own
#: package and the packages of lower layers only; packages on one layer know nothing of
#: each other (envs and learn meet through ``contracts``).
LAYERS: dict[str, int] = {
    "atomic": 0,
    "contracts": 0,
    "config": 0,
    "stats": 0,
    "sim": 1,
    "viz": 1,
    "plan": 2,
    "tracking": 2,
    "envs": 3,
    "learn": 3,
    "motion": 4,
    "task": 4,
    "mission": 5,
    "pipeline": 6,
    "cli": 7,
    "__init__": 7,
}

#: Modules of ``sim`` that are pure math and must not load PyBullet.
PURE_SIM = ("htamp.sim.rotations", "htamp.sim.params", "htamp.sim.dynamics", "htamp.sim.backend")

MAX_LINES = 400


def _part(path: Path) -> str:
    rel = path.relative_to(PACKAGE)
    return rel.parts[0] if len(rel.parts) > 1 else rel.stem


def _imports(path: Path) -> list[tuple[int, str]]:
    """(line, imported module) of every import in ``path``."""
    found = []
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            found.append((node.lineno, node.module))
        elif isinstance(node, ast.Import):
            found.extend((node.lineno, alias.name) for alias in node.names)
    return found


MODULES = sorted(PACKAGE.rglob("*.py"))


def test_every_part_has_a_layer() -> None:
    assert {_part(p) for p in MODULES} <= set(LAYERS)


def test_imports_point_down_the_layers() -> None:
    upward = []
    for path in MODULES:
        here = _part(path)
        for line, module in _imports(path):
            names = module.split(".")
            if names[0] != "htamp" or len(names) < 2:
                continue
            there = names[1]
            if there != here and LAYERS[there] >= LAYERS[here]:
                upward.append(f"{path.relative_to(PACKAGE.parent)}:{line} imports {module}")
    assert upward == []


def test_pybullet_is_called_only_inside_sim() -> None:
    outside = [
        f"{path.relative_to(PACKAGE.parent)}:{line}"
        for path in MODULES
        if _part(path) != "sim"
        for line, module in _imports(path)
        if module.split(".")[0] == "pybullet"
    ]
    assert outside == []


def test_pure_math_does_not_load_pybullet(python_run) -> None:
    code = f"import sys; import {', '.join(PURE_SIM)}; print('pybullet' in sys.modules)"
    out = python_run(code)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "False"


def test_no_module_over_400_lines() -> None:
    long = {
        str(path.relative_to(PACKAGE)): n
        for path in MODULES
        if (n := len(path.read_text(encoding="utf-8").splitlines())) > MAX_LINES
    }
    assert long == {}
