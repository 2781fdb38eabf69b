"""Reading a scenario file: safe YAML, precise errors, world keys vs. group overrides.

A scenario file holds the world (``name``, ``workspace``, ``tables``, ``objects``,
``goals``, ``robots``) and may override values of other config groups under their
group name (``curriculum``, ``motion``, ``uncertainty``, ...). The world keys become
``scenario.*`` in the composed config; override sections are merged into their groups.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml
from omegaconf import OmegaConf
from omegaconf.errors import OmegaConfBaseException

from htamp.config.scenario import (
    OVERRIDE_KEYS,
    Scenario,
    ScenarioError,
    parse_scenario,
)

#: Shipped scenarios live here, selectable by name.
SCENARIO_DIR = Path(__file__).resolve().parents[2] / "scenarios"
#: Key set by htamp in ``scenario.*``: the file the scenario was read from.
SOURCE_KEY = "source"


#: Largest scenario file read (bytes): a warehouse of a thousand objects is under 100 kB.
MAX_SCENARIO_BYTES = 1 << 20
#: Deepest nesting of mappings and lists in a scenario (the format needs four levels).
MAX_SCENARIO_DEPTH = 32


class _StrictLoader(yaml.SafeLoader):
    """A safe YAML loader for scenarios: duplicate keys refused instead of the last kept,
    aliases (``*name``) refused, so that no node is shared and an alias bomb cannot expand,
    and nesting bounded, so that no walk recurses without end."""

    def __init__(self, stream: Any) -> None:
        super().__init__(stream)
        self._depth = 0

    def compose_node(self, parent: Any, index: Any) -> Any:
        if self.check_event(yaml.AliasEvent):
            event = self.peek_event()
            raise yaml.composer.ComposerError(
                None,
                None,
                f"aliases (*{event.anchor}) are not allowed in scenarios: write the value out",
                event.start_mark,
            )
        self._depth += 1
        try:
            if self._depth > MAX_SCENARIO_DEPTH:
                event = self.peek_event()
                raise yaml.composer.ComposerError(
                    None, None, f"nested deeper than {MAX_SCENARIO_DEPTH} levels", event.start_mark
                )
            return super().compose_node(parent, index)
        finally:
            self._depth -= 1


def _mapping_no_duplicates(
    loader: _StrictLoader, node: yaml.MappingNode, deep: bool = False
) -> dict:
    seen = set()
    for key_node, _ in node.value:
        key = loader.construct_object(key_node, deep=deep)
        if key in seen:
            mark = key_node.start_mark
            raise yaml.constructor.ConstructorError(
                None, None, f"duplicate key {key!r} (line {mark.line + 1})", mark
            )
        seen.add(key)
    return loader.construct_mapping(node, deep=deep)


_StrictLoader.add_constructor(
    yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _mapping_no_duplicates
)


@dataclass(frozen=True)
class ScenarioFile:
    """A scenario file, read and validated."""

    path: Path
    """Absolute path of the file."""
    world: dict[str, Any]
    """The world keys, as written (plus ``source``)."""
    overrides: dict[str, Any]
    """Sections overriding other config groups, keyed by group name."""
    scenario: Scenario
    """The validated world."""


def display_path(path: Path | str) -> str:
    """``path`` relative to the working directory when under it, for short messages."""
    path = Path(path)
    try:
        return str(path.resolve().relative_to(Path.cwd().resolve()))
    except ValueError:
        return str(path)


def resolve_scenario(name: str) -> Path:
    """Map a ``scenario=`` value to a file: a shipped name, or a path to a YAML file.

    Raises:
        ScenarioError: when no such scenario exists.
    """
    expanded = os.path.expanduser(name)
    if expanded.endswith((".yaml", ".yml")) or os.sep in expanded or "/" in expanded:
        path = Path(expanded)
        if not path.is_absolute():
            path = Path.cwd() / path
        if not path.is_file():
            raise ScenarioError(name, "", "scenario file not found")
        return path.resolve()
    path = SCENARIO_DIR / f"{name}.yaml"
    if not path.is_file():
        shipped = ", ".join(shipped_scenarios()) or "none"
        raise ScenarioError(
            f"scenario={name}",
            "",
            f"no shipped scenario of that name (shipped: {shipped}; or give a path to a .yaml file)",
        )
    return path


def shipped_scenarios() -> list[str]:
    """Names of the scenarios under ``scenarios/``."""
    return sorted(p.stem for p in SCENARIO_DIR.glob("*.yaml")) if SCENARIO_DIR.is_dir() else []


def read_yaml(path: Path) -> Any:
    """Parse ``path`` with the strict safe loader; errors become one-line ScenarioErrors."""
    shown = display_path(path)
    try:
        with path.open("rb") as f:
            raw = f.read(MAX_SCENARIO_BYTES + 1)  # never more than the cap, whatever the file
    except OSError as err:
        raise ScenarioError(shown, "", f"cannot read file ({err.strerror})") from err
    if len(raw) > MAX_SCENARIO_BYTES:
        raise ScenarioError(
            shown, "", f"larger than the {MAX_SCENARIO_BYTES:,} bytes a scenario may have"
        )
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as err:
        raise ScenarioError(
            shown, "", f"not a UTF-8 text file (byte {err.start}): a scenario is YAML text"
        ) from err
    if "\x00" in text:
        raise ScenarioError(
            shown, "", "not a text file (it holds NUL bytes): a scenario is YAML text"
        )
    try:
        return yaml.load(text, Loader=_StrictLoader)  # noqa: S506 - _StrictLoader is a SafeLoader
    except yaml.YAMLError as err:
        mark = getattr(err, "problem_mark", None)
        where = f"line {mark.line + 1}, column {mark.column + 1}" if mark else "YAML"
        problem = " ".join(str(getattr(err, "problem", None) or err).split())
        raise ScenarioError(shown, where, f"invalid YAML: {problem}") from err


def validate_overrides(overrides: Mapping[str, Any], source: str) -> None:
    """Check each group-override section against that group's schema."""
    from htamp.config.store import group_schema

    for group, section in overrides.items():
        if not isinstance(section, Mapping):
            raise ScenarioError(source, group, f"expected a mapping of {group} settings")
        base = OmegaConf.structured(group_schema(group))
        OmegaConf.set_struct(base, True)
        try:
            OmegaConf.merge(base, section)
        except OmegaConfBaseException as err:
            key = f"{group}.{err.full_key}" if getattr(err, "full_key", None) else group
            problem = str(err).splitlines()[0]
            raise ScenarioError(source, key, problem) from err


def _resolve_mesh(obj: dict, index: int, path: Path, shown: str) -> dict:
    """Make an object's ``mesh`` absolute, relative to the scenario file, and check it exists."""
    if obj.get("mesh") is None:
        return obj
    mesh = Path(os.path.expanduser(obj["mesh"]))
    mesh = mesh if mesh.is_absolute() else path.parent / mesh
    if not mesh.is_file():
        raise ScenarioError(shown, f"objects.{index}.mesh", f"mesh file not found: {mesh}")
    _check_mesh(mesh, shown, f"objects.{index}.mesh")
    return {**obj, "mesh": str(mesh.resolve())}


#: Largest mesh file and face count an object may have (a 3 cm object needs a few thousand).
MAX_MESH_BYTES, MAX_MESH_FACES = 16 << 20, 200_000


def _check_mesh(mesh: Path, shown: str, key: str) -> None:
    """The file must be a mesh trimesh reads, with faces, within the caps."""
    size = mesh.stat().st_size
    if size > MAX_MESH_BYTES:
        raise ScenarioError(
            shown, key, f"mesh file {mesh} has {size:,} bytes, more than {MAX_MESH_BYTES:,}"
        )
    import trimesh

    try:
        loaded = trimesh.load(str(mesh), force="mesh")
    except Exception as err:  # noqa: BLE001 - trimesh raises many types for a file it cannot read
        raise ScenarioError(
            shown,
            key,
            f"{mesh} is not a mesh file trimesh can read "
            f"({type(err).__name__}: {str(err).splitlines()[0] if str(err) else ''})",
        ) from err
    faces = len(getattr(loaded, "faces", ()))
    if faces == 0:
        raise ScenarioError(shown, key, f"{mesh} holds no mesh faces")
    if faces > MAX_MESH_FACES:
        raise ScenarioError(shown, key, f"{mesh} has {faces:,} faces, more than {MAX_MESH_FACES:,}")


def load_scenario_file(path: Path) -> ScenarioFile:
    """Read, split and validate the scenario at ``path``, once per version of the file and
    of the meshes it names: the command line's pre-flight check, the config source and
    the runner all get the same parsed value (sizes and modification times tell
    versions apart).

    Raises:
        ScenarioError: naming the file and the offending key.
    """
    path = Path(path)
    key = (str(path.resolve()), _stamp(path), str(Path.cwd()))  # messages show cwd-relative paths
    hit = _LOADED.get(key)
    if hit is not None and key[1] is not None and _mesh_stamps(hit[0]) == hit[1]:
        return hit[0]
    loaded = _load_scenario_file(path)
    if len(_LOADED) >= 64:
        _LOADED.clear()
    _LOADED[key] = (loaded, _mesh_stamps(loaded))
    return loaded


#: Scenario files read in this process: (path, its version, cwd) -> (file, its meshes' versions).
_LOADED: dict[tuple, tuple[ScenarioFile, tuple]] = {}


def _stamp(path: Path) -> tuple[int, int] | None:
    """(modification time in ns, size) of ``path``; None when it cannot be read."""
    try:
        stat = path.stat()
    except OSError:
        return None
    return stat.st_mtime_ns, stat.st_size


def _mesh_stamps(loaded: ScenarioFile) -> tuple:
    return tuple(_stamp(Path(o["mesh"])) for o in loaded.world["objects"] if o.get("mesh"))


def _load_scenario_file(path: Path) -> ScenarioFile:
    """:func:`load_scenario_file` without the memory of earlier reads."""
    shown = display_path(path)
    data = read_yaml(path)
    if data is None:
        raise ScenarioError(shown, "", "the file is empty")
    if isinstance(data, Mapping) and SOURCE_KEY in data:
        raise ScenarioError(shown, SOURCE_KEY, "reserved key: htamp sets it to the scenario's file")
    scenario = parse_scenario(data, shown)
    world = {k: v for k, v in data.items() if k not in OVERRIDE_KEYS}
    world["objects"] = [_resolve_mesh(o, i, path, shown) for i, o in enumerate(world["objects"])]
    world[SOURCE_KEY] = str(path)
    overrides = {k: v for k, v in data.items() if k in OVERRIDE_KEYS}
    validate_overrides(overrides, shown)
    return ScenarioFile(path=path, world=world, overrides=overrides, scenario=scenario)


def scenario_from_config(node: Any) -> Scenario:
    """The composed ``scenario`` node (after command-line overrides) as a validated
    Scenario: the file's parsed value where no override changed it, else parsed anew."""
    data: dict = (
        OmegaConf.to_container(node, resolve=True)  # type: ignore[assignment]  # a mapping node
        if OmegaConf.is_config(node)
        else dict(node)
    )
    source = data.get(SOURCE_KEY)
    if source and Path(source).is_file():
        loaded = load_scenario_file(Path(source))
        if loaded.world == data:
            return loaded.scenario
    data.pop(SOURCE_KEY, None)
    return parse_scenario(data, display_path(source) if source else "<config>")
