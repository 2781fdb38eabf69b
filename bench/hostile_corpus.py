"""The hostile-input corpus: the cases ``tests/config/test_hostile_inputs.py`` checks and
``bench/bench_hostile.py`` times (alias bomb, 50 MB list, deep nesting, binary file,
infinite workspace, slots that cannot fit, a mesh that is not a mesh, oversized and
mismatched policy files), and the measured run of one case in a fresh process."""

from __future__ import annotations

import os
import subprocess
import sys
import time
from pathlib import Path

import torch

ROOT = Path(__file__).resolve().parents[1]
BAD = ROOT / "tests" / "config" / "bad_scenarios"
SHIPPED_A = ROOT / "scenarios" / "paper_setting_a.yaml"

#: The cases: files under ``BAD``, or built by :func:`case_args`.
CASES = [
    "alias_bomb",
    "huge_list",
    "deep_nesting",
    "binary",
    "infinite_workspace",
    "slots_cannot_fit",
    "not_a_mesh",
    "oversized_policy",
    "mismatched_policy",
]

# Runs a command and reports the peak resident memory of it and its children.
_MEASURE = (
    "import resource, subprocess, sys\n"
    "code = subprocess.run(sys.argv[1:]).returncode\n"
    "sys.stderr.write(f'PEAK_KB={resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss}')\n"
    "sys.exit(code)\n"
)


def _policy(tmp: Path, **edits) -> Path:
    """The shipped policy file with ``edits`` to its saved fields."""
    from htamp.motion.pretrained import PACKAGED_POLICY

    data = torch.load(PACKAGED_POLICY, weights_only=True)
    data.update(edits)
    path = tmp / "policy.pt"
    torch.save(data, path)
    return path


def case_args(case: str, tmp: Path) -> tuple[list[str], str]:
    """The ``htamp`` arguments of one hostile case (its files written under ``tmp``), and
    the name of the file its one-line error must name."""
    if case == "huge_list":  # 50 MB of one list
        path = tmp / "huge.yaml"
        with path.open("w") as f:
            f.write("name: huge\nobjects:\n")
            f.write("  - {name: r, color: red, table: table_1, slot: 0}\n" * 1_000_000)
    elif case == "binary":
        path = tmp / "binary.yaml"
        path.write_bytes(bytes(range(256)) * 64)
    elif case == "not_a_mesh":
        (tmp / "passwd.stl").write_bytes(b"root:x:0:0:root:/root:/bin/bash\n")
        path = tmp / "mesh.yaml"
        path.write_text(
            SHIPPED_A.read_text().replace(
                "{name: r1, color: red, table: table_1, slot: 0}",
                "{name: r1, color: red, table: table_1, slot: 0, mesh: passwd.stl}",
            )
        )
    elif case in ("oversized_policy", "mismatched_policy"):
        hidden = [60000, 60000] if case == "oversized_policy" else [64, 64]
        path = _policy(tmp, hidden=hidden)
        return ["stages=[motion,task,mission]", f"motion.pretrained={path}"], path.name
    else:
        path = BAD / f"{case}.yaml"
    return [f"scenario={path}"], path.name


def run_measured(cwd: Path, *args: str, timeout: float = 120) -> tuple[int, str, float, float]:
    """``htamp args`` in a fresh process in ``cwd``: (exit code, stderr, wall seconds, peak
    resident memory of the process and its children in MB)."""
    env = {
        k: v for k, v in os.environ.items() if k not in ("MLFLOW_TRACKING_URI", "HYDRA_FULL_ERROR")
    }
    start = time.perf_counter()
    proc = subprocess.run(
        [sys.executable, "-c", _MEASURE, sys.executable, "-m", "htamp.cli", *args],
        cwd=cwd,
        env=env,
        capture_output=True,
        text=True,
        timeout=timeout,
    )
    took = time.perf_counter() - start
    err, _, peak = proc.stderr.rpartition("PEAK_KB=")
    return proc.returncode, err, took, int(peak) / 1024
