"""Where a SQLite store's file is: SQLAlchemy's reading of the URI, relative or absolute."""

from __future__ import annotations

from pathlib import Path

import pytest

from htamp.tracking.locations import sqlite_path
from htamp.tracking.runs import open_client


@pytest.mark.parametrize(
    ("uri", "path"),
    [
        ("sqlite:///mlflow.db", Path("mlflow.db")),
        ("sqlite:///outputs/mlflow.db", Path("outputs/mlflow.db")),
        ("sqlite:////tmp/x/mlflow.db", Path("/tmp/x/mlflow.db")),
        ("sqlite:///:memory:", None),
        ("sqlite://", None),
        ("http://127.0.0.1:5000", None),
    ],
)
def test_a_sqlite_uri_names_the_file_sqlalchemy_opens(uri: str, path: Path | None) -> None:
    assert sqlite_path(uri) == path


def test_a_relative_store_is_made_in_the_working_directory(tmp_path: Path, monkeypatch) -> None:
    monkeypatch.chdir(tmp_path)
    client = open_client("sqlite:///stores/mlflow.db")
    client.create_experiment("here", str(tmp_path / "art"))
    assert (tmp_path / "stores" / "mlflow.db").is_file()
    assert (tmp_path / "stores" / "mlflow.db.lock").exists()
    reopened = open_client(f"sqlite:///{tmp_path}/stores/mlflow.db")
    assert {e.name for e in reopened.search_experiments()} == {"here", "Default"}
