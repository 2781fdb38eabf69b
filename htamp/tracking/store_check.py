"""The tracking server asked once before any stage, and every later call bounded in time
(no mlflow needed: the check is one HTTP request of the standard library).

MLflow's HTTP client retries a failing request 7 times with exponential back-off (about
250 s) and waits 120 s for each answer; a URI where nothing listens, or a server that
dies during a run, would hold an invocation for minutes. :func:`check_server` refuses
an unusable server in one line before any work, and :func:`bound_http_calls` sets
MLflow's retry settings so that one call gives up within ``tracking.timeout_s``.
"""

from __future__ import annotations

import base64
import json
import os
import urllib.error
import urllib.request

#: Seconds the check before any stage waits for the server's answer.
CHECK_TIMEOUT_S = 5.0
#: Retries of one MLflow HTTP call after its first try (with back-off 1, 2 s).
RETRIES = 2
_PROBE = "/api/2.0/mlflow/experiments/search?max_results=1"


def is_server(uri: str | None) -> bool:
    """Whether ``uri`` is a tracking server (HTTP), not a local store."""
    return bool(uri) and str(uri).startswith(("http://", "https://"))


def _headers() -> dict[str, str]:
    """The credentials MLflow's client would send (its environment variables)."""
    token = os.environ.get("MLFLOW_TRACKING_TOKEN")
    if token:
        return {"Authorization": f"Bearer {token}"}
    user, password = (os.environ.get(f"MLFLOW_TRACKING_{k}") for k in ("USERNAME", "PASSWORD"))
    if user and password:
        pair = base64.b64encode(f"{user}:{password}".encode()).decode()
        return {"Authorization": f"Basic {pair}"}
    return {}


def server_problem(uri: str, timeout_s: float = CHECK_TIMEOUT_S) -> str | None:
    """Why the tracking server at ``uri`` cannot be used (one line), or None when it
    answers an experiment search as an MLflow server does."""
    request = urllib.request.Request(uri.rstrip("/") + _PROBE, headers=_headers())
    try:
        with urllib.request.urlopen(request, timeout=timeout_s) as response:  # noqa: S310
            body = response.read(1 << 20)
    except urllib.error.HTTPError as err:
        if err.code in (401, 403):
            return (
                f"{uri} refused the request (HTTP {err.code}): set MLFLOW_TRACKING_TOKEN or "
                "MLFLOW_TRACKING_USERNAME and MLFLOW_TRACKING_PASSWORD"
            )
        return f"{uri} answered HTTP {err.code} to an experiment search: not an MLflow server"
    except TimeoutError:
        return f"{uri} did not answer within {timeout_s:g} s"
    except (urllib.error.URLError, OSError) as err:
        reason = getattr(err, "reason", err)
        return f"nothing answers at {uri} ({reason})"
    try:
        answer = json.loads(body or b"{}")
    except ValueError:
        answer = None
    if not isinstance(answer, dict) or not set(answer) <= {"experiments", "next_page_token"}:
        return f"{uri} answered an experiment search with something else: not an MLflow server"
    return None


def bound_http_calls(timeout_s: float) -> None:
    """Make every MLflow HTTP call of this process give up within about ``timeout_s``:
    :data:`RETRIES` retries with back-off 1 and 2 s, each try waiting at most a third
    of what is left."""
    per_try = max(1.0, (timeout_s - 3.0 - RETRIES) / (RETRIES + 1))
    os.environ["MLFLOW_HTTP_REQUEST_MAX_RETRIES"] = str(RETRIES)
    os.environ["MLFLOW_HTTP_REQUEST_BACKOFF_FACTOR"] = "1"
    os.environ["MLFLOW_HTTP_REQUEST_BACKOFF_JITTER"] = "0.5"
    os.environ["MLFLOW_HTTP_REQUEST_TIMEOUT"] = str(int(per_try))


def checked_store(uri: str | None, timeout_s: float) -> str | None:
    """For a tracking server: why it cannot be used (one line), or None after bounding
    every later MLflow call of this process to ``timeout_s``; a local store: None."""
    if not is_server(uri):
        return None
    problem = server_problem(str(uri))
    if problem is None:
        bound_http_calls(timeout_s)
    return problem
