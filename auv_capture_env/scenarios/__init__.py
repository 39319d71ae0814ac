"""Scenario files: YAML mappings of the config sections, shipped in ``configs/``.

A scenario file holds an optional ``description`` (one line) and any of the
:class:`~auv_capture_env.core.params.EnvConfig` sections. Files are read as
plain data only (a ``yaml.SafeLoader`` that also refuses aliases, duplicate
keys, files over 1 MB and non-UTF-8 text; see
:mod:`auv_capture_env.scenarios.yaml_io`) and validated in full: any problem
raises :class:`ScenarioError` naming the file, the key and the reason, so a
broken file never yields an env.
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path
from typing import Any

from auv_capture_env.core.config import config_from_dict
from auv_capture_env.core.params import ConfigError, EnvConfig
from auv_capture_env.scenarios.yaml_io import YAMLInputError, read_yaml_file

__all__ = ["ScenarioError", "list_scenarios", "load_scenario", "scenario_path"]


class ScenarioError(ConfigError):
    """A scenario name or file is unknown, unreadable or invalid.

    Attributes:
        source: The file (or name) the error is about.
    """

    def __init__(self, source: str, key: str, reason: str) -> None:
        self.source = source
        super().__init__(key, reason)
        self.args = (f"{source}: {key}: {reason}" if key else f"{source}: {reason}",)

    def __str__(self) -> str:
        return str(self.args[0])


def _config_folder() -> Any:
    try:
        return resources.files("auv_capture_env.configs")
    except ModuleNotFoundError:
        # A source checkout used without installing: configs/ beside the package.
        return Path(__file__).resolve().parents[2] / "configs"


def _shipped() -> dict[str, Path]:
    folder = _config_folder()
    return {
        Path(str(entry)).stem: Path(str(entry)) for entry in folder.iterdir() if str(entry).endswith((".yaml", ".yml"))
    }


def list_scenarios() -> dict[str, str]:
    """Shipped scenario names and their one-line descriptions."""
    out = {}
    for name, path in sorted(_shipped().items()):
        data = _read(path)
        out[name] = str(data.get("description", ""))
    return out


def scenario_path(name_or_path: str | Path) -> Path:
    """The file of a shipped scenario name, or the given path if it is a file."""
    shipped = _shipped()
    if isinstance(name_or_path, str) and name_or_path in shipped:
        return shipped[name_or_path]
    path = Path(name_or_path)
    if path.suffix in (".yaml", ".yml"):
        if not path.is_file():
            raise ScenarioError(str(path), "", "no such file")
        return path
    raise ScenarioError(str(name_or_path), "", f"unknown scenario; shipped: {sorted(shipped)}")


def _read(path: Path) -> dict[str, Any]:
    try:
        data = read_yaml_file(path)
    except OSError as exc:
        raise ScenarioError(str(path), "", f"cannot read: {exc.strerror}") from None
    except YAMLInputError as exc:
        raise ScenarioError(str(path), "", str(exc)) from None
    if data is None:
        data = {}
    if not isinstance(data, dict):
        raise ScenarioError(str(path), "", f"must be a mapping of config sections, got {type(data).__name__}")
    return data


def load_scenario(name_or_path: str | Path, **overrides: Any) -> EnvConfig:
    """Validated config of a shipped scenario (by name) or a YAML file, with overrides on top.

    Args:
        name_or_path: A name from :func:`list_scenarios` or a path to a
            ``.yaml`` file.
        **overrides: Config sections merged over the file's (as in
            :func:`~auv_capture_env.core.config.config_from_dict`).

    Returns:
        The frozen config.

    Raises:
        ScenarioError: Unknown name, unreadable file, invalid YAML, or an
            invalid value (naming the file and the key).
    """
    path = scenario_path(name_or_path)
    data = _read(path)
    data.pop("description", None)
    try:
        return config_from_dict(data, **overrides)
    except ScenarioError:
        raise
    except ConfigError as exc:
        raise ScenarioError(str(path), exc.key, exc.reason) from None
