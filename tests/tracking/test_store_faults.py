"""Faults of the tracking server: nothing listening, something that is not MLflow, a
server that hangs or goes away mid-run (a live one passes the check in test_sync.py)."""

from __future__ import annotations

import http.server
import socket
import threading
import time
from collections.abc import Iterator
from contextlib import contextmanager

import pytest
from mlflow import MlflowClient

from htamp.tracking.store_check import bound_http_calls, server_problem
from tests.tracking.servers import free_port


def _one_line(proc) -> str:
    (line,) = [x for x in proc.stderr.splitlines() if x.strip()]
    assert "Traceback" not in proc.stderr
    return line


def test_a_uri_where_nothing_listens_is_refused_within_seconds(htamp) -> None:
    url = f"http://127.0.0.1:{free_port()}"
    for extra in ([], ["dry_run=true"]):
        start = time.monotonic()
        proc = htamp("stages=[task]", "uncertainty=none", f"tracking.uri={url}", *extra)
        assert proc.returncode == 2 and time.monotonic() - start < 10
        line = _one_line(proc)
        assert line.startswith("htamp: error: tracking.uri:") and url in line
        assert "nothing answers" in line


@contextmanager
def _serving(handler: type) -> Iterator[str]:
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    try:
        yield f"http://127.0.0.1:{server.server_address[1]}"
    finally:
        server.shutdown()
        server.server_close()


class _NotMlflow(http.server.BaseHTTPRequestHandler):
    """A web server that answers every request with a page, as a wrong port might."""

    def do_GET(self) -> None:  # noqa: N802 (the standard library's name)
        body = b"<html>a wiki</html>"
        self.send_response(200)
        self.send_header("Content-Type", "text/html")
        self.send_header("Content-Length", str(len(body)))
        self.end_headers()
        self.wfile.write(body)

    def log_message(self, *args) -> None:
        """Quiet."""


def test_a_server_that_is_not_mlflow_is_refused(htamp) -> None:
    with _serving(_NotMlflow) as url:
        proc = htamp("stages=[]", f"tracking.uri={url}")
    assert proc.returncode == 2
    assert "not an MLflow server" in _one_line(proc) and url in _one_line(proc)


@contextmanager
def _silent_server() -> Iterator[str]:
    """Accepts connections and never answers (a hung server, or one behind a dead link)."""
    sock = socket.socket()
    sock.bind(("127.0.0.1", 0))
    sock.listen(16)
    held: list[socket.socket] = []
    stop = threading.Event()

    def accept() -> None:
        sock.settimeout(0.2)
        while not stop.is_set():
            try:
                held.append(sock.accept()[0])
            except OSError:
                continue

    thread = threading.Thread(target=accept, daemon=True)
    thread.start()
    try:
        yield f"http://127.0.0.1:{sock.getsockname()[1]}"
    finally:
        stop.set()
        thread.join()
        for conn in held:
            conn.close()
        sock.close()


@pytest.mark.integration
def test_a_hanging_server_costs_a_call_at_most_the_timeout(monkeypatch) -> None:
    for key in ("MAX_RETRIES", "BACKOFF_FACTOR", "BACKOFF_JITTER", "TIMEOUT"):
        monkeypatch.setenv(f"MLFLOW_HTTP_REQUEST_{key}", "")  # restored after the test
    bound_http_calls(8.0)
    with _silent_server() as url:
        start = time.monotonic()
        assert "did not answer within 2 s" in (server_problem(url, timeout_s=2.0) or "")
        assert time.monotonic() - start < 4
        start = time.monotonic()
        with pytest.raises(Exception):  # noqa: B017 (MLflow raises its own wrapper of it)
            MlflowClient(tracking_uri=url).search_experiments()
        took = time.monotonic() - start
    assert took <= 8.0 + 2.0, took  # MLflow's defaults: 7 retries of 120 s each
