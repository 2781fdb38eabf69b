"""Hostile inputs: wall time and peak memory of ``htamp ... dry_run=true`` refusing each.

The corpus is the one ``tests/config/test_hostile_inputs.py`` checks (alias bomb, 50 MB
list, deep nesting, binary file, infinite workspace, slots that cannot fit, a mesh that
is not a mesh, oversized and mismatched policy files); each case runs in a fresh process
whose peak resident memory (children included) is read from ``getrusage``.

    .venv/bin/python bench/bench_hostile.py
"""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

from table import print_table

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from tests.config.test_hostile_inputs import CASES, _case  # noqa: E402
from tests.helpers import run_measured  # noqa: E402


def main() -> None:
    rows = []
    for case in CASES:
        tmp = Path(tempfile.mkdtemp(prefix=f"htamp-hostile-{case}-"))
        args, _ = _case(case, tmp)
        code, err, took, peak_mb = run_measured(tmp, *args, "dry_run=true")
        line = next((x for x in err.splitlines() if x.strip()), "")
        rows.append([case, code, f"{took:.1f}", f"{peak_mb:.0f}", line[:90]])
    print_table(["case", "exit", "wall s", "peak MB", "message"], rows)


if __name__ == "__main__":
    main()
