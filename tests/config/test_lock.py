"""The lock: every dependency pinned inside pyproject.toml's ranges, and installed as pinned."""

from __future__ import annotations

import os
from importlib import metadata
from pathlib import Path

import pytest
from packaging.requirements import Requirement
from packaging.utils import canonicalize_name
from packaging.version import Version

tomllib = pytest.importorskip("tomllib")  # Python 3.11+
REPO = Path(__file__).resolve().parents[2]


def _pins() -> dict[str, Version]:
    pins = {}
    for line in (REPO / "requirements.lock").read_text().splitlines():
        line = line.split("#")[0].strip()
        if line and not line.startswith("-"):
            name, _, version = line.partition("==")
            pins[canonicalize_name(name)] = Version(version)
    return pins


def _declared() -> list[Requirement]:
    project = tomllib.loads((REPO / "pyproject.toml").read_text())["project"]
    reqs = list(project["dependencies"])
    for extra in project["optional-dependencies"].values():
        reqs.extend(extra)
    return [Requirement(r) for r in reqs]


def test_every_declared_dependency_is_pinned_within_its_range() -> None:
    pins = _pins()
    for req in _declared():
        name = canonicalize_name(req.name)
        assert name in pins, f"{req.name} is not in requirements.lock (run make lock)"
        assert req.specifier.contains(pins[name], prereleases=True), (
            f"{req.name}=={pins[name]} outside {req.specifier}"
        )
    # the learning and tracking stack has an upper bound on its major version
    for req in _declared():
        if req.name in ("torch", "rsl-rl-lib", "mlflow", "hydra-core", "gymnasium", "numpy", "ray"):
            assert any(s.operator in ("<", "<=", "~=", "==") for s in req.specifier), req


@pytest.mark.skipif(
    os.environ.get("HTAMP_UNLOCKED") == "1", reason="make test-latest runs without the lock"
)
def test_installed_versions_are_the_locked_ones() -> None:
    drift = []
    for name, version in _pins().items():
        try:
            installed = Version(metadata.version(name))
        except metadata.PackageNotFoundError:
            drift.append(f"{name} missing")
            continue
        if installed.public != version.public:
            drift.append(f"{name} {installed} != {version}")
    assert not drift, "environment differs from requirements.lock: " + ", ".join(drift)
