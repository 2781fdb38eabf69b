"""The tracking server as a run sees it: answering, or lost, and what happens then
(``tracking.on_lost``). Every call a recorder makes goes through one :class:`StoreLink`
per invocation; the first call that fails because the server is gone says so in one line,
and then ``continue`` skips every later call (the journal in the run directory keeps
them for ``htamp sync``) while ``stop`` ends the invocation."""

from __future__ import annotations

import sys
import time
from collections.abc import Callable
from typing import Any, TypeVar

from htamp.tracking.errors import StoreError

T = TypeVar("T")

ON_LOST = ("continue", "stop")
"""The values of ``tracking.on_lost``."""


class StoreLost(StoreError):
    """The tracking server stopped answering and ``tracking.on_lost=stop``."""


def is_lost(err: BaseException) -> bool:
    """Whether ``err`` says the server cannot be reached (not that it refused a request):
    a connection or timeout error, or MLflow's wrapper of one after its retries."""
    import requests

    if isinstance(err, requests.exceptions.ConnectionError | requests.exceptions.Timeout):
        return True
    message = str(err)
    return "API request to" in message and (
        "Max retries exceeded" in message or "timed out" in message or "Connection" in message
    )


def _reason(err: BaseException) -> str:
    """The gist of a connection error, in a few words."""
    text = str(err)
    for marker in ("Connection refused", "timed out", "Name or service not known", "reset"):
        if marker in text:
            return marker.lower()
    return type(err).__name__


class StoreLink:
    """Whether the server of one invocation still answers."""

    def __init__(self, uri: str, on_lost: str = "continue", sync_hint: str = "") -> None:
        """``sync_hint``: where the journal lies (named in the message)."""
        if on_lost not in ON_LOST:
            raise ValueError(f"tracking.on_lost must be one of {ON_LOST}, got {on_lost!r}")
        self.uri, self.on_lost, self.sync_hint = uri, on_lost, sync_hint
        self.lost: str | None = None
        """Why the server was given up (None while it answers)."""

    def call(self, fn: Callable[..., T], *args: Any, **kwargs: Any) -> T | None:
        """``fn(*args, **kwargs)``, or None once the server is lost."""
        if self.lost is not None:
            return None
        start = time.monotonic()
        try:
            return fn(*args, **kwargs)
        except Exception as err:
            if not self.uri.startswith(("http://", "https://")) or not is_lost(err):
                raise
            self.lost = _reason(err)
            waited = time.monotonic() - start
            message = (
                f"tracking: the server at {self.uri} stopped answering ({self.lost}; "
                f"gave up after {waited:.1f} s)"
            )
            if self.on_lost == "stop":
                raise StoreLost(
                    f"{message}; stopped (tracking.on_lost=stop); {self.sync_hint}"
                ) from err
            print(
                f"htamp: {message}; the run goes on, recorded in its run directory only; "
                f"{self.sync_hint}",
                file=sys.stderr,
            )
            return None
