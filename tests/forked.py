"""The ``htamp`` command as the integration tests start it: forked from a warm interpreter.

A fresh interpreter spends 4-5 s importing Hydra, MLflow, torch and PyBullet before
``htamp`` does anything, and the integration tier starts the command about 80 times. Here
each pytest worker keeps one multiprocessing fork server that has imported them once
(:data:`PRELOAD`); each command is a process forked from it that takes its own arguments,
directory, environment, session and signal dispositions, runs ``htamp.cli.main`` (the
console script's entry point), and ends as an interpreter ends (threads joined, exit
handlers run). It is a real process: its own pid, killed and signalled like any other, its
output in files read back once it ends. :class:`Forked` answers as ``subprocess.Popen``
does to what the tests ask of it. Tests that measure a process's own cost
(``htamp_measured``) or need a bare interpreter (``python_run``) start a fresh one.
"""

from __future__ import annotations

import atexit
import contextlib
import multiprocessing
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import traceback
from pathlib import Path
from typing import Any

#: What every ``htamp`` process imports before its first stage (and the stages' heavy
#: dependencies): imported once in the fork server, never run there.
PRELOAD = [
    "htamp.cli",
    "htamp.pipeline.runner",
    "htamp.tracking.runs",
    "mlflow.store.tracking.sqlalchemy_store",
    "torch",
    "pybullet",
    "htamp.pipeline.stages",
]

_context: Any = None


def _fork_server() -> Any:
    global _context
    if _context is None:
        _context = multiprocessing.get_context("forkserver")
        _context.set_forkserver_preload(PRELOAD)
    return _context


def _exit_code(code: object) -> int:
    """The exit status ``sys.exit(code)`` gives an interpreter."""
    if code is None:
        return 0
    if isinstance(code, int):
        return code & 0xFF
    print(code, file=sys.stderr)
    return 1


def _command(args: list[str], cwd: str, env: dict, out: str, err: str, session: bool) -> None:
    """In the forked process: become ``htamp args`` started in ``cwd`` with ``env``."""
    if session:
        os.setsid()
    signal.signal(signal.SIGINT, signal.default_int_handler)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    for fd, path in ((1, out), (2, err)):
        target = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o600)
        os.dup2(target, fd)
        os.close(target)
    sys.stdout = open(1, "w", encoding="utf-8", errors="backslashreplace", closefd=False)  # noqa: SIM115
    sys.stderr = open(2, "w", encoding="utf-8", errors="backslashreplace", closefd=False)  # noqa: SIM115
    os.environ.clear()
    os.environ.update(env)
    os.chdir(cwd)
    sys.argv = [shutil.which("htamp", path=str(Path(sys.executable).parent)) or "htamp", *args]
    from htamp.cli import main

    code = 0
    try:
        main()
    except SystemExit as exc:
        code = _exit_code(exc.code)
    except BaseException:  # noqa: BLE001 - an interpreter prints what reached its top
        traceback.print_exc()
        code = 1
    with contextlib.suppress(Exception):
        threading._shutdown()  # type: ignore[attr-defined]  # as Py_Finalize: join threads
    atexit._run_exitfuncs()
    for stream in (sys.stdout, sys.stderr):
        with contextlib.suppress(Exception):
            stream.flush()
    os._exit(code)


class Forked:
    """One forked ``htamp`` process, with the part of ``subprocess.Popen`` the tests use."""

    def __init__(self, args: list[str], cwd: Path, env: dict, new_session: bool) -> None:
        self.args = ["htamp", *args]
        self._dir = tempfile.mkdtemp(prefix="htamp-forked-")
        self._out, self._err = (os.path.join(self._dir, n) for n in ("stdout", "stderr"))
        self._process = _fork_server().Process(
            target=_command,
            args=(list(args), str(cwd), dict(env), self._out, self._err, new_session),
            daemon=False,
        )
        self._process.start()
        self.pid: int = self._process.pid
        self.returncode: int | None = None
        self._output = ("", "")

    def poll(self) -> int | None:
        """The exit status once the process has ended (its output then read and its
        files removed), else None."""
        if self.returncode is None and self._process.exitcode is not None:
            self.returncode = self._process.exitcode
            out, err = (
                Path(p).read_text(errors="backslashreplace") for p in (self._out, self._err)
            )
            self._output = (out, err)
            shutil.rmtree(self._dir, ignore_errors=True)
        return self.returncode

    def wait(self, timeout: float | None = None) -> int:
        self._process.join(timeout)
        if self.poll() is None:
            raise subprocess.TimeoutExpired(self.args, timeout or 0)
        return self.returncode  # type: ignore[return-value]

    def communicate(self, timeout: float | None = None) -> tuple[str, str]:
        self.wait(timeout)
        return self._output

    def send_signal(self, sig: int) -> None:
        if self.poll() is None:
            with contextlib.suppress(ProcessLookupError):
                os.kill(self.pid, sig)

    def kill(self) -> None:
        self.send_signal(signal.SIGKILL)


def run(args: list[str], cwd: Path, env: dict, timeout: float) -> subprocess.CompletedProcess:
    """``htamp args`` to its end, as ``subprocess.run(..., capture_output=True, text=True)``."""
    proc = Forked(args, cwd, env, new_session=False)
    try:
        out, err = proc.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait(30)
        raise
    return subprocess.CompletedProcess(proc.args, proc.wait(), out, err)
