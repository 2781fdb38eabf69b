"""The filesystem failing under a run: the run directory's disk fills, the store's disk
fills, the run directory turns read-only. Each on a real small filesystem (a tmpfs
mounted for the test, where the machine lets the test mount one): one line naming the
path, exit 1, the store intact (SQLite's integrity check), no half-written file."""

from __future__ import annotations

import contextlib
import sqlite3
import subprocess
from collections.abc import Iterator
from pathlib import Path

import pytest

from tests.helpers import wait_for_stage, wait_until

TASK = ("stages=[task]", "uncertainty=none", "task.dqn.total_env_steps=6000")


@pytest.fixture
def small_filesystem(tmp_path: Path) -> Iterator[Path]:
    """A 16 MB tmpfs at ``tmp_path / "fs"`` (skipped where mounting is not allowed)."""
    mount = tmp_path / "fs"
    mount.mkdir()
    made = subprocess.run(
        ["mount", "-t", "tmpfs", "-o", "size=16m", "tmpfs", str(mount)],
        capture_output=True,
        text=True,
    )
    if made.returncode != 0:
        pytest.skip(f"cannot mount a small filesystem here: {made.stderr.strip()}")
    try:
        yield mount
    finally:
        subprocess.run(["umount", "-l", str(mount)], check=False)


def _fill(mount: Path) -> None:
    """Write until the filesystem has no byte left (large blocks, then single bytes)."""
    for name, size in (("filler", 1 << 16), ("filler2", 1)):
        try:
            with (mount / name).open("wb", buffering=0) as out:
                while out.write(b"\0" * size):
                    pass
        except OSError:
            pass


def _failed_in_one_line(proc, path_part: str, words: str) -> None:
    _, err = proc.communicate(timeout=300)
    assert proc.returncode == 1, err[-3000:]
    assert "Traceback" not in err, err[-3000:]
    (line,) = [x for x in err.splitlines() if x.startswith("htamp: error:")]
    assert path_part in line and words in line, line


def _runs_in(db: Path) -> int:
    """How many runs the store holds now (0 while it cannot be read)."""
    with (
        contextlib.suppress(sqlite3.Error),
        contextlib.closing(sqlite3.connect(f"file:{db}?mode=ro", uri=True)) as con,
    ):
        return con.execute("select count(*) from runs").fetchone()[0]
    return 0


def _intact(db: Path) -> list[tuple[str, str]]:
    with sqlite3.connect(db) as con:
        assert con.execute("pragma integrity_check").fetchone() == ("ok",)
        return con.execute("select name, status from runs").fetchall()


def _no_half_files(root: Path) -> None:
    assert not [p for p in root.rglob("*") if ".tmp" in p.name or p.name.startswith(".tmp")]


@pytest.mark.parametrize("full", ["run directory", "store"])
def test_a_disk_filling_fails_the_run_in_one_line_and_leaves_the_store_intact(
    full: str, small_filesystem: Path, tmp_path: Path, htamp_start
) -> None:
    on_run_fs = full == "run directory"
    run_dir = (small_filesystem if on_run_fs else tmp_path) / "run"
    db = (tmp_path if on_run_fs else small_filesystem) / "store.db"
    proc = htamp_start(tmp_path, *TASK, f"hydra.run.dir={run_dir}", f"tracking.uri=sqlite:///{db}")
    wait_for_stage(run_dir, "task")
    if not on_run_fs:  # the journal names the stage before the store has its run
        wait_until(lambda: _runs_in(db) >= 2, f"both runs in {db}", 60.0)
    _fill(small_filesystem)
    _failed_in_one_line(
        proc, str(small_filesystem if on_run_fs else db), "no space left on the device"
    )
    runs = _intact(db)
    if on_run_fs:  # the store has room to mark both runs
        assert sorted(status for _, status in runs) == ["FAILED", "FAILED"]
    else:  # both runs there; marking them needs space too
        assert len(runs) == 2
    _no_half_files(run_dir)


def test_a_read_only_output_directory_is_refused_before_anything_is_written(
    small_filesystem: Path, tmp_path: Path, htamp
) -> None:
    # The tmpfs seen read-only through a bind mount (a busy filesystem cannot be remounted
    # read-only while a run holds files open on it, so the fault comes at the start).
    read_only = tmp_path / "ro"
    read_only.mkdir()
    for options in (["--bind"], ["-o", "remount,ro,bind"]):
        subprocess.run(["mount", *options, str(small_filesystem), str(read_only)], check=True)
    try:
        db = tmp_path / "store.db"
        for where in ([f"hydra.run.dir={read_only / 'run'}"], []):
            proc = htamp(*TASK, *where, f"tracking.uri=sqlite:///{db}", cwd=read_only)
            assert proc.returncode == 1 and "Traceback" not in proc.stderr, proc.stderr[-2000:]
            (line,) = proc.stderr.strip().splitlines()
            assert f"{read_only}: the filesystem is read-only" in line
        assert not db.exists()  # refused before the store was opened
    finally:
        subprocess.run(["umount", str(read_only)], check=False)
