"""Hostile inputs: wall time and peak memory of ``htamp ... dry_run=true`` refusing each.

The corpus is the one ``tests/config/test_hostile_inputs.py`` checks (alias bomb, 50 MB
list, deep nesting, binary file, infinite workspace, slots that cannot fit, a mesh that
is not a mesh, oversized and mismatched policy files); each case runs in a fresh process
whose peak resident memory (children included) is read from ``getrusage``.

    .venv/bin/python bench/bench_hostile.py
"""

from __future__ import annotations

import subprocess
import sys
import tempfile
import time
from pathlib import Path

from table import print_table

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from tests.config.test_hostile_inputs import CASES, _case  # noqa: E402
from tests.helpers import htamp_cmd, htamp_env  # noqa: E402

_MEASURE = (
    "import resource, subprocess, sys\n"
    "code = subprocess.run(sys.argv[1:], capture_output=True, text=True)\n"
    "sys.stderr.write(code.stderr)\n"
    "sys.stderr.write(f'PEAK_KB={resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss}')\n"
    "sys.exit(code.returncode)\n"
)


def main() -> None:
    rows = []
    for case in CASES:
        tmp = Path(tempfile.mkdtemp(prefix=f"htamp-hostile-{case}-"))
        args, _ = _case(case, tmp)
        start = time.perf_counter()
        proc = subprocess.run(
            [sys.executable, "-c", _MEASURE, *htamp_cmd(*args, "dry_run=true")],
            cwd=tmp,
            env=htamp_env(),
            capture_output=True,
            text=True,
        )
        took = time.perf_counter() - start
        err, _, peak = proc.stderr.rpartition("PEAK_KB=")
        line = next((x for x in err.splitlines() if x.strip()), "")
        rows.append([case, proc.returncode, f"{took:.1f}", f"{int(peak) / 1024:.0f}", line[:90]])
    print_table(["case", "exit", "wall s", "peak MB", "message"], rows)


if __name__ == "__main__":
    main()
