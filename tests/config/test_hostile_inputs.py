"""The hostile-input corpus through the shipped CLI: each file refused by ``htamp ...
dry_run=true`` in one line, exit 2, no traceback, under 500 MB, and without hanging (the
10 s target is measured by bench/bench_hostile.py on an idle machine: a timed test fails
on a loaded one)."""

from __future__ import annotations

from pathlib import Path

import pytest

from bench.hostile_corpus import CASES, case_args


@pytest.mark.parametrize("case", CASES)
def test_hostile_input_is_refused_fast_small_and_in_one_line(
    case: str, tmp_path: Path, htamp_measured
) -> None:
    args, name = case_args(case, tmp_path)
    code, err, took, peak_mb = htamp_measured(tmp_path, *args, "dry_run=true")
    assert code == 2, err
    lines = [line for line in err.splitlines() if line.strip()]
    assert len(lines) == 1 and name in lines[0] and "Traceback" not in err, err
    assert took < 60.0  # a guard against hangs; the 10 s target is bench/bench_hostile.py's
    assert peak_mb < 500, f"peak {peak_mb:.0f} MB"
    assert not (tmp_path / "outputs" / "mlflow.db").exists()  # nothing recorded
