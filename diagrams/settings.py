"""Settings given on the command line over a scenario file (`--set
a.b=value`): each is applied to the file's YAML data before the scenario is
parsed, so a setting is validated exactly as the same value written in the
file would be, and a bad one is named by its field.

A setting's path names mapping keys with dots and list items with an index
(`commands[1].vx` or `commands.1.vx`); its value is YAML (`0.5`, `true`,
`trot`, `[0.0, 0.0, 50.0]`, `{gait: trot, vx: 1.0}`). A key the file leaves
out is added (its mapping too); a list item must already be in the file.
"""

from __future__ import annotations

import re
from collections.abc import Sequence

import yaml

_PART = re.compile(r"[^.\[\]]+|\[\d+\]")


class SettingError(ValueError):
    """A setting that cannot be applied; the message is one line."""


def parse_setting(setting: str) -> tuple[list[str | int], object]:
    """`a.b[2].c=value` as its path (keys, and list indices as ints) and its
    value read as YAML; SettingError for one without `=` or with an empty
    path."""
    path, equals, text = setting.partition("=")
    path = path.strip()
    if not equals or not path:
        raise SettingError(f"--set {setting}: needs the form FIELD=VALUE (e.g. controller.mpc.horizon=12)")
    parts = _PART.findall(path)
    if "".join(parts) != path.replace(".", ""):
        raise SettingError(f"--set {path}: not a field path (write a.b.c, or commands[1].vx for a list item)")
    keys: list[str | int] = [int(part[1:-1]) if part.startswith("[") else part for part in parts]
    keys = [int(key) if isinstance(key, str) and key.isdigit() else key for key in keys]
    try:
        value = yaml.safe_load(text)
    except yaml.YAMLError as error:
        raise SettingError(f"--set {path}: the value is not YAML ({getattr(error, 'problem', error)})") from None
    return keys, value


def _field(keys: Sequence[str | int]) -> str:
    return "".join(f"[{key}]" if isinstance(key, int) else f".{key}" for key in keys).lstrip(".")


def apply_settings(data: object, settings: Sequence[str]) -> dict:
    """The scenario file's YAML `data` (a mapping, or None for an empty
    file) with each of `settings` (`FIELD=VALUE`) set in it, in order;
    SettingError naming the setting's field where its path cannot be
    followed. The values themselves are checked by the scenario's parser."""
    data = {} if data is None else data
    if not isinstance(data, dict):
        raise SettingError("--set: the scenario file is not a mapping of fields")
    for setting in settings:
        keys, value = parse_setting(setting)
        node: object = data
        for depth, key in enumerate(keys):
            here = _field(keys[: depth + 1])
            last = depth == len(keys) - 1
            if isinstance(key, int):
                if not isinstance(node, list):
                    raise SettingError(f"--set {here}: {_field(keys[:depth])} is not a list in the scenario file")
                if key >= len(node):
                    raise SettingError(
                        f"--set {here}: the scenario file's {_field(keys[:depth])} has {len(node)} items "
                        "(set the whole list to add one)"
                    )
            elif not isinstance(node, dict):
                raise SettingError(f"--set {here}: {_field(keys[:depth])} is not a mapping in the scenario file")
            if last:
                node[key] = value
            elif isinstance(key, str) and node.get(key) is None:
                if isinstance(keys[depth + 1], int):
                    raise SettingError(
                        f"--set {here}: not in the scenario file; set the whole list (e.g. --set '{here}=[...]')"
                    )
                node[key] = {}
            node = node[key]
    return data
