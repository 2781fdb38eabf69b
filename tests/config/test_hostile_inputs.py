"""The hostile-input corpus through the shipped CLI: each file refused by ``htamp ...
dry_run=true`` in one line, exit 2, no traceback, under 500 MB, and without hanging (the
10 s target is measured by bench/bench_hostile.py on an idle machine: a timed test fails
on a loaded one)."""

from __future__ import annotations

from pathlib import Path

import pytest
import torch

BAD = Path(__file__).parent / "bad_scenarios"
SHIPPED_A = Path(__file__).parents[2] / "scenarios" / "paper_setting_a.yaml"

#: The corpus (files under bad_scenarios/, or built by :func:`_case`).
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


def _policy(tmp_path: Path, **edits) -> Path:
    from htamp.motion.pretrained import PACKAGED_POLICY

    data = torch.load(PACKAGED_POLICY, weights_only=True)
    data.update(edits)
    path = tmp_path / "policy.pt"
    torch.save(data, path)
    return path


def _case(case: str, tmp_path: Path) -> tuple[list[str], str]:
    """The arguments of one hostile case, and the file name its error must name."""
    if case == "huge_list":  # 50 MB of one list
        path = tmp_path / "huge.yaml"
        with path.open("w") as f:
            f.write("name: huge\nobjects:\n")
            f.write("  - {name: r, color: red, table: table_1, slot: 0}\n" * 1_000_000)
    elif case == "binary":
        path = tmp_path / "binary.yaml"
        path.write_bytes(bytes(range(256)) * 64)
    elif case == "not_a_mesh":
        (tmp_path / "passwd.stl").write_bytes(b"root:x:0:0:root:/root:/bin/bash\n")
        path = tmp_path / "mesh.yaml"
        path.write_text(
            SHIPPED_A.read_text().replace(
                "{name: r1, color: red, table: table_1, slot: 0}",
                "{name: r1, color: red, table: table_1, slot: 0, mesh: passwd.stl}",
            )
        )
    elif case in ("oversized_policy", "mismatched_policy"):
        hidden = [60000, 60000] if case == "oversized_policy" else [64, 64]
        path = _policy(tmp_path, hidden=hidden)
        return ["stages=[motion,task,mission]", f"motion.pretrained={path}"], path.name
    else:
        path = BAD / f"{case}.yaml"
    return [f"scenario={path}"], path.name


@pytest.mark.parametrize("case", CASES)
def test_hostile_input_is_refused_fast_small_and_in_one_line(
    case: str, tmp_path: Path, htamp_measured
) -> None:
    args, name = _case(case, tmp_path)
    code, err, took, peak_mb = htamp_measured(tmp_path, *args, "dry_run=true")
    assert code == 2, err
    lines = [line for line in err.splitlines() if line.strip()]
    assert len(lines) == 1 and name in lines[0] and "Traceback" not in err, err
    assert took < 60.0  # a guard against hangs; the 10 s target is bench/bench_hostile.py's
    assert peak_mb < 500, f"peak {peak_mb:.0f} MB"
    assert not (tmp_path / "outputs" / "mlflow.db").exists()  # nothing recorded
