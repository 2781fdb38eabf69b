"""Hostile inputs: wall time and peak memory of ``htamp ... dry_run=true`` refusing each.

The corpus is ``bench/hostile_corpus.py``'s, which ``tests/config/test_hostile_inputs.py``
checks too (its scenario files are read from ``tests/config/bad_scenarios/`` as data);
each case runs in a fresh process whose peak resident memory (children included) is
read from ``getrusage``.

    .venv/bin/python bench/bench_hostile.py
"""

from __future__ import annotations

import tempfile
from pathlib import Path

from hostile_corpus import CASES, case_args, run_measured
from table import print_table


def main() -> None:
    rows = []
    for case in CASES:
        tmp = Path(tempfile.mkdtemp(prefix=f"htamp-hostile-{case}-"))
        args, _ = case_args(case, tmp)
        code, err, took, peak_mb = run_measured(tmp, *args, "dry_run=true")
        line = next((x for x in err.splitlines() if x.strip()), "")
        rows.append([case, code, f"{took:.1f}", f"{peak_mb:.0f}", line[:90]])
    print_table(["case", "exit", "wall s", "peak MB", "message"], rows)


if __name__ == "__main__":
    main()
