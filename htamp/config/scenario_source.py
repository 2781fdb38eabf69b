"""A Hydra config source that serves the ``scenario`` group from scenario files.

``scenario=NAME`` selects ``scenarios/NAME.yaml``; ``scenario=PATH.yaml`` (absolute or
relative to the working directory) selects any file. The file's world keys are placed
under ``scenario.`` and its group-override sections (``curriculum``, ``motion``, ...)
at the top level, so ``htamp --cfg job`` shows them and ``scenario.<key>=...``
overrides them. The source is reached through ``hydra.searchpath: [htamp-scenario://]``.
"""

from __future__ import annotations

from hydra._internal.sources_registry import SourcesRegistry
from hydra.core.object_type import ObjectType
from hydra.plugins.config_source import ConfigLoadError, ConfigResult, ConfigSource
from omegaconf import OmegaConf

from htamp.config.scenario import ScenarioError
from htamp.config.scenario_file import load_scenario_file, resolve_scenario, shipped_scenarios

GROUP = "scenario"


class ScenarioConfigSource(ConfigSource):
    """Serves ``scenario/<name or path>`` from shipped or user scenario files."""

    @staticmethod
    def scheme() -> str:
        return "htamp-scenario"

    @staticmethod
    def _option(config_path: str) -> str | None:
        """The ``scenario=`` value encoded in a Hydra config path, or None."""
        prefix = f"{GROUP}/"
        if not config_path.startswith(prefix):
            return None
        option = config_path[len(prefix) :]
        return option

    def load_config(self, config_path: str) -> ConfigResult:
        option = self._option(config_path)
        if option is None:
            raise ConfigLoadError(
                f"htamp-scenario serves only the '{GROUP}' group, not {config_path}"
            )
        try:
            loaded = load_scenario_file(resolve_scenario(option))
        except ScenarioError as err:
            raise ConfigLoadError(str(err)) from err
        config = OmegaConf.create({GROUP: loaded.world, **loaded.overrides})
        return ConfigResult(
            provider=self.provider,
            path=f"{self.scheme()}://{loaded.path}",
            config=config,
            header={"package": "_global_"},
        )

    def available(self) -> bool:
        return True

    def is_group(self, config_path: str) -> bool:
        return config_path in ("", GROUP)

    def is_config(self, config_path: str) -> bool:
        option = self._option(config_path)
        if option is None:
            return False
        try:
            resolve_scenario(option)
        except ScenarioError:
            return False
        return True

    def list(self, config_path: str, results_filter: ObjectType | None) -> list[str]:
        if config_path == "" and results_filter in (None, ObjectType.GROUP):
            return [GROUP]
        if config_path == GROUP and results_filter in (None, ObjectType.CONFIG):
            return shipped_scenarios()
        return []


def register() -> None:
    """Make the ``htamp-scenario://`` search-path scheme known to Hydra (idempotent)."""
    SourcesRegistry.instance().register(ScenarioConfigSource)
