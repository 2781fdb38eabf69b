"""Two costs of Hydra's start that htamp does not need to pay (docs/architecture.md, section 1).

- Hydra deep-copies its config repository for every composition and, in ``--help``, once per
  config group; the copy includes the ConfigStore, a process-wide singleton whose ``load``
  already hands out copies. Copying it is a no-op made expensive: ``htamp --help`` spent 4 of
  its 5 seconds there.
- Before a run Hydra composes the whole config once only to read ``hydra.mode``, then composes
  it again to run. htamp's config files never set ``hydra.mode`` (tests/config/test_hydra_start.py
  holds that), so the mode is the command line's unless an argument names it or adds a config
  directory; only then is the first composition made.
"""

from __future__ import annotations

import sys
from typing import Any

from hydra._internal.hydra import Hydra
from hydra.core.config_store import ConfigStore

#: Arguments after which the config may set ``hydra.mode``: Hydra's own reading is kept.
MODE_WORDS = ("mode", "searchpath", "--config-dir", "-cd", "--config-path", "-cp")

_hydra_get_mode = Hydra.get_mode


def _store_copy(self: ConfigStore, memo: dict[int, Any]) -> ConfigStore:
    return self


def _get_mode(self: Hydra, config_name: str | None, overrides: list[str]) -> Any:
    if any(word in arg for arg in [*sys.argv[1:], *overrides] for word in MODE_WORDS):
        return _hydra_get_mode(self, config_name, overrides)
    return None


def install() -> None:
    """Apply both shortcuts (idempotent)."""
    ConfigStore.__deepcopy__ = _store_copy  # type: ignore[attr-defined]
    Hydra.get_mode = _get_mode  # type: ignore[method-assign]
