"""New SQLite stores copied from a kept, migrated empty one: the same schema as a store
MLflow makes, its own Default experiment, and MLflow's own way whenever the template is
missing or damaged."""

from __future__ import annotations

import os
import sqlite3
from contextlib import closing
from pathlib import Path

import pytest

from htamp.tracking import store_template
from htamp.tracking.runs import open_client


@pytest.fixture
def cache(tmp_path: Path, monkeypatch) -> Path:
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))
    return store_template.template_path()


def _schema(db: Path) -> tuple[list, list]:
    with closing(sqlite3.connect(db)) as c:
        tables = c.execute("SELECT name, sql FROM sqlite_master ORDER BY name").fetchall()
        return tables, c.execute("SELECT * FROM alembic_version").fetchall()


def _open_in(directory: Path, monkeypatch) -> tuple[Path, list]:
    directory.mkdir(parents=True)
    db = directory / "mlflow.db"
    monkeypatch.chdir(directory)  # MLflow puts the Default experiment's artifacts under the cwd
    experiments = open_client(f"sqlite:///{db}").search_experiments()
    return db, [(e.experiment_id, e.name, e.artifact_location) for e in experiments]


def test_a_second_new_store_is_the_first_ones_schema_with_its_own_default_experiment(
    tmp_path: Path, cache: Path, monkeypatch
) -> None:
    first, first_experiments = _open_in(tmp_path / "a", monkeypatch)
    assert cache.is_file()
    with closing(sqlite3.connect(cache)) as c:
        assert c.execute("SELECT COUNT(*) FROM experiments").fetchone() == (0,)
    made_at = cache.stat().st_mtime_ns
    second, second_experiments = _open_in(tmp_path / "b", monkeypatch)
    assert cache.stat().st_mtime_ns == made_at  # copied, not made again
    assert _schema(second) == _schema(first)
    assert first_experiments == [("0", "Default", str(tmp_path / "a" / "mlruns" / "0"))]
    assert second_experiments == [("0", "Default", str(tmp_path / "b" / "mlruns" / "0"))]
    # the copy is a store like any other: runs go in and come back
    client = open_client(f"sqlite:///{second}")
    run = client.create_run(client.create_experiment("x", str(tmp_path / "art")))
    client.log_metric(run.info.run_id, "m", 1.5)
    assert client.get_run(run.info.run_id).data.metrics == {"m": 1.5}


def test_a_damaged_template_is_made_again_and_the_store_still_opens(
    tmp_path: Path, cache: Path, monkeypatch
) -> None:
    cache.parent.mkdir(parents=True)
    cache.write_bytes(b"SQLite format 3\x00" + os.urandom(4096))
    db, experiments = _open_in(tmp_path / "a", monkeypatch)
    assert [name for _, name, _ in experiments] == ["Default"]
    assert _schema(cache)[1] == _schema(db)[1]  # a sound template again, at the store's revision


def test_an_existing_file_is_never_replaced_by_the_template(
    tmp_path: Path, cache: Path, monkeypatch
) -> None:
    _open_in(tmp_path / "a", monkeypatch)
    target = tmp_path / "mine.db"
    target.write_bytes(b"not yours")
    assert store_template.copy_template(target) is False
    assert target.read_bytes() == b"not yours"
    assert not list(tmp_path.glob(".mine.db.*"))
