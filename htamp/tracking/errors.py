"""Errors of the tracking layer (importable without mlflow)."""

from __future__ import annotations


class StoreError(RuntimeError):
    """The tracking store cannot be used (e.g. a corrupt SQLite file); the message says what to do."""
