"""New SQLite stores copied from a migrated, empty one.

MLflow makes a new SQLite store's schema by running every one of its alembic migrations,
which costs about a second more than opening an existing store. The
first new store on a machine is made that way and kept, its experiments removed, as a
template in the user's cache, one per MLflow version; a later new store starts as a copy
of it. Finding no experiment in it, MLflow creates its ``Default`` experiment on opening,
with the artifact location it gives one in a new store. Anything that goes wrong with the
template (no cache directory, a damaged file) leaves MLflow to make the store itself.
"""

from __future__ import annotations

import logging
import os
import shutil
import sqlite3
import uuid
from contextlib import closing
from pathlib import Path

from mlflow.version import VERSION

log = logging.getLogger(__name__)


def template_path() -> Path:
    """Where this MLflow version's template lives: ``$XDG_CACHE_HOME/htamp`` (default
    ``~/.cache/htamp``)."""
    root = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(root) / "htamp" / f"mlflow-{VERSION}-empty.db"


def copy_template(path: Path) -> bool:
    """Put a copy of the template at ``path`` if there is one and ``path`` does not exist;
    whether it did. An existing file is never replaced."""
    template = template_path()
    if path.exists() or not _sound(template):
        return False
    partial = path.with_name(f".{path.name}.{uuid.uuid4().hex}.partial")
    try:
        shutil.copyfile(template, partial)
        os.link(partial, path)  # fails, rather than replaces, where a store appeared
        return True
    except OSError as err:
        log.debug("tracking store %s: not copied from %s (%s)", path, template, err)
        return False
    finally:
        partial.unlink(missing_ok=True)


def keep_as_template(path: Path) -> None:
    """Keep the store MLflow has just made at ``path``, emptied of its experiments, as the
    template (written whole, then moved into place)."""
    template = template_path()
    partial = template.with_name(f".{template.name}.{uuid.uuid4().hex}.partial")
    try:
        template.parent.mkdir(parents=True, exist_ok=True)
        with closing(sqlite3.connect(path)) as source, closing(sqlite3.connect(partial)) as copy:
            source.backup(copy)
            copy.execute("DELETE FROM experiment_tags")
            copy.execute("DELETE FROM experiments")
            copy.commit()
        os.replace(partial, template)
    except (OSError, sqlite3.Error) as err:
        log.debug("tracking store %s: not kept as the template (%s)", path, err)
    finally:
        partial.unlink(missing_ok=True)


def _sound(template: Path) -> bool:
    """Whether ``template`` is a whole SQLite database at one schema revision; one that is
    not is removed, to be made again."""
    if not template.is_file():
        return False
    try:
        with closing(sqlite3.connect(f"file:{template}?mode=ro", uri=True)) as db:
            ok = db.execute("PRAGMA quick_check").fetchone() == ("ok",)
            ok = ok and len(db.execute("SELECT * FROM alembic_version").fetchall()) == 1
    except sqlite3.Error:
        ok = False
    if not ok:
        log.debug("tracking store template %s: damaged, removed", template)
        template.unlink(missing_ok=True)
    return ok
