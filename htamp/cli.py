"""The ``htamp`` command: Hydra composes the config, the pipeline runs the stages."""

from __future__ import annotations

import os
import signal
import sys
import warnings
from pathlib import Path
from typing import NoReturn

import hydra
from hydra.core.override_parser.overrides_parser import OverridesParser
from omegaconf import DictConfig, OmegaConf

from htamp.config import hydra_start
from htamp.config.scenario import ScenarioError
from htamp.config.scenario_file import load_scenario_file, resolve_scenario, shipped_scenarios
from htamp.config.scenario_source import register
from htamp.config.store import ConfigValueError, register_configs
from htamp.pipeline.context import UserError

CONF_DIR = Path(__file__).resolve().parents[1] / "conf"

# htamp's launcher configs (conf/hydra/launcher/) keep the plugins' names, and Hydra checks
# them against the plugins' schemas of the same name: as intended, not worth a warning.
warnings.filterwarnings(
    "ignore", message=r"(?s).*is validated against ConfigStore schema with the same name"
)

register()
register_configs()
hydra_start.install()
# `htamp --help` lists the shipped scenarios through this resolver (conf/hydra/help/htamp.yaml).
OmegaConf.register_new_resolver(
    "htamp_scenarios", lambda: ", ".join(shipped_scenarios()), replace=True
)


def job_id() -> str:
    """This process in run-directory names: ``p<pid>``, after the scheduler's job id where
    there is one (SLURM), so that invocations started in the same instant never share one."""
    scheduler = os.environ.get("SLURM_JOB_ID")
    return f"{scheduler}-p{os.getpid()}" if scheduler else f"p{os.getpid()}"


# Cached: a sweep's jobs receive the launching process's values with the config.
OmegaConf.register_new_resolver("htamp_job_id", job_id, use_cache=True, replace=True)
OmegaConf.register_new_resolver("htamp_cwd", os.getcwd, use_cache=True, replace=True)


def _scenario_values(args: list[str]) -> list[str]:
    """The ``scenario=`` choices among command-line overrides (sweeps included)."""
    parser = OverridesParser.create()
    values: list[str] = []
    for arg in args:
        if arg.startswith("-") or not arg.startswith("scenario="):
            continue
        try:
            override = parser.parse_overrides([arg])[0]
        except Exception:  # noqa: BLE001 - Hydra reports its own syntax errors
            continue
        if override.is_sweep_override():
            values.extend(override.sweep_string_iterator())
        else:
            values.append(str(override.value()))
    return values


def _expand_home(arg: str) -> str:
    """``scenario=~/x.yaml`` -> an absolute path (Hydra's grammar has no ``~``)."""
    if not arg.startswith("scenario="):
        return arg
    parts = arg[len("scenario=") :].split(",")
    return "scenario=" + ",".join(os.path.expanduser(p) if p.startswith("~") else p for p in parts)


def _fail(message: str, code: int = 2) -> NoReturn:
    """Report an error in one line and exit ``code`` (2: bad input; 1: the machine failed
    the run); HYDRA_FULL_ERROR=1 keeps the traceback."""
    if os.environ.get("HYDRA_FULL_ERROR") == "1" and sys.exc_info()[0] is not None:
        raise
    print(f"htamp: error: {message}", file=sys.stderr)
    sys.exit(code)


def _store_path(cfg: DictConfig) -> str | None:
    """The SQLite file of the invocation's store, for messages (None for a server)."""
    from hydra.core.hydra_config import HydraConfig

    from htamp.tracking.locations import DEFAULT_DB, configured_uri, sqlite_path

    uri = configured_uri(cfg.tracking.uri)
    if not uri:
        base = Path(HydraConfig.get().runtime.cwd) if HydraConfig.initialized() else Path.cwd()
        return str(base / DEFAULT_DB)
    path = sqlite_path(str(uri))
    return str(path) if path is not None else None


def _explain(err: ScenarioError, cfg: DictConfig) -> str:
    """Point at the command-line override that introduced the bad value, if one did."""
    from hydra.core.hydra_config import HydraConfig

    if not HydraConfig.initialized():
        return str(err)
    key = f"scenario.{err.key}"
    for ov in HydraConfig.get().overrides.task:
        name = ov.split("=", 1)[0].lstrip("+~")
        if name.startswith("scenario.") and (
            key == name or key.startswith(name + ".") or name.startswith(key + ".")
        ):
            return f"{err} (from the command-line override '{ov}')"
    return str(err)


@hydra.main(version_base="1.3", config_path=str(CONF_DIR), config_name="config")
def app(cfg: DictConfig) -> float | None:
    """Hydra task function: one invocation of the pipeline. Returns the value of
    ``objective.metric`` (for a sweeper such as Optuna's), or None when none is set."""
    from htamp.pipeline.runner import run_invocation
    from htamp.tracking.errors import StoreError
    from htamp.tracking.sweep import fail_sweep

    _handle_sigterm()  # also in a launcher's job process
    try:
        return run_invocation(cfg).objective(cfg.objective.metric)
    except ScenarioError as err:
        fail_sweep(cfg)
        _fail(_explain(err, cfg))
    except (UserError, ConfigValueError, StoreError) as err:
        fail_sweep(cfg)
        _fail(str(err))
    except Exception as err:
        from hydra.core.hydra_config import HydraConfig

        from htamp.pipeline.filesystem import filesystem_problem

        run_dir = HydraConfig.get().runtime.output_dir if HydraConfig.initialized() else None
        problem = filesystem_problem(err, _store_path(cfg), run_dir)
        if problem is None:
            raise
        _fail(f"{problem}; the run is marked FAILED where its store took it", code=1)


class Terminated(KeyboardInterrupt):
    """SIGTERM (sent by timeout, systemd, docker, SLURM): unwinds like Ctrl-C, so that every
    run this process owns is marked KILLED."""


def _on_sigterm(signum: int, frame: object) -> None:
    signal.signal(signal.SIGTERM, signal.SIG_DFL)  # a second SIGTERM ends the process at once
    raise Terminated


def _handle_sigterm() -> None:
    """Turn SIGTERM into :class:`Terminated` where nobody else handles it (submitit and Ray
    install their own handlers; only the main thread may set one)."""
    try:
        if signal.getsignal(signal.SIGTERM) in (signal.SIG_DFL, None):
            signal.signal(signal.SIGTERM, _on_sigterm)
    except ValueError:
        pass


def _resume(args: list[str]) -> list[str]:
    """``resume=<run id or directory>`` -> the command line of that invocation (in the
    directory it started from, so that relative paths and the default store are the same)."""
    values = [a for a in args if a.startswith("resume=")]
    if not values:
        return args
    from htamp.pipeline.resume import resume_arguments
    from htamp.tracking.errors import StoreError

    if len(values) > 1 or any(a in ("-m", "--multirun") for a in args):
        _fail("resume: give one resume=<run id or run directory>, without -m/--multirun")
    others = [a for a in args if not a.startswith("resume=")]
    try:
        resumed, cwd = resume_arguments(values[0].split("=", 1)[1], others)
    except (UserError, StoreError) as err:
        _fail(str(err))
    os.chdir(cwd)
    return resumed


SYNC_USAGE = "usage: htamp sync <run directory> [tracking uri]"


def _sync(args: list[str]) -> NoReturn:
    """``htamp sync <run dir> [uri]``: send the run directory's journal to a store
    (:mod:`htamp.tracking.sync`), refused while the invocation there still runs."""
    if not 1 <= len(args) <= 2 or args[0].startswith("-"):
        _fail(SYNC_USAGE)
    from filelock import FileLock, Timeout

    from htamp.pipeline.resume import LOCK_FILE
    from htamp.tracking.errors import StoreError
    from htamp.tracking.sync import sync_run_dir

    run_dir = Path(args[0]).expanduser()
    uri = args[1] if len(args) == 2 else None
    lock = FileLock(run_dir / LOCK_FILE)
    try:
        lock.acquire(timeout=0)
    except Timeout:
        _fail(f"sync: the invocation in {run_dir} is still running; sync it when it ends")
    except OSError as err:
        _fail(f"sync: {run_dir}: {err.strerror or err}")
    try:
        for synced in sync_run_dir(run_dir, uri):
            print(f"htamp: sync: {synced.line()}")
    except (FileNotFoundError, ValueError, StoreError) as err:
        _fail(f"sync: {err}")
    finally:
        lock.release()
    sys.exit(0)


def _check_output_dir(args: list[str]) -> None:
    """Refuse, before Hydra creates it, a run directory that cannot be written (Hydra
    writes its ``.hydra`` files there before any htamp code runs)."""
    from htamp.pipeline.filesystem import unwritable

    key = "hydra.sweep.dir=" if any(a in ("-m", "--multirun") for a in args) else "hydra.run.dir="
    given = [a.split("=", 1)[1] for a in args if a.startswith(key)]
    problem = unwritable(Path(given[-1]) if given else Path("outputs"))
    if problem:
        _fail(problem, code=1)


def main() -> None:
    """Console entry point: ``htamp sync`` (above), or check scenario files first, then
    hand over to Hydra."""
    if sys.argv[1:2] == ["sync"]:
        _sync(sys.argv[2:])
    sys.argv[1:] = _resume([_expand_home(a) for a in sys.argv[1:]])
    try:
        for value in _scenario_values(sys.argv[1:]):
            load_scenario_file(resolve_scenario(value))
    except ScenarioError as err:
        _fail(str(err))
    _check_output_dir(sys.argv[1:])
    _handle_sigterm()
    try:
        app()
    except KeyboardInterrupt as err:
        from htamp.tracking.sweep import end_active_sweep

        end_active_sweep("KILLED")
        print(
            f"htamp: {'terminated' if isinstance(err, Terminated) else 'interrupted'}: its runs are ended (KILLED)",
            file=sys.stderr,
        )
        sys.exit(128 + (signal.SIGTERM if isinstance(err, Terminated) else signal.SIGINT))


if __name__ == "__main__":
    main()
