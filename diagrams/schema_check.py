"""Checks raw YAML data against a dataclass schema before it is loaded, so
that a bad file gets one line naming the field and what is wrong with it."""

from __future__ import annotations

import dataclasses
import types
import typing

from cheetah3.config_fields import renamed_field


class SchemaError(ValueError):
    """A value that does not fit the schema; the message names the field."""


def _describe(value) -> str:
    return f"{type(value).__name__} {value!r}" if not isinstance(value, (dict, list)) else type(value).__name__


def _join(path: str, name: str) -> str:
    return f"{path}.{name}" if path else name


def check_against_schema(data, schema, path: str = "") -> None:
    """Raises SchemaError for the first unknown key or wrongly typed value."""
    origin = typing.get_origin(schema)
    args = typing.get_args(schema)
    where = path or "the file"
    if origin in (typing.Union, types.UnionType):
        if data is None and type(None) in args:
            return
        check_against_schema(data, next(a for a in args if a is not type(None)), path)
        return
    if dataclasses.is_dataclass(schema):
        if not isinstance(data, dict):
            raise SchemaError(f"{where}: expected a mapping of fields, got {_describe(data)}")
        hints = typing.get_type_hints(schema)
        names = {field.name for field in dataclasses.fields(schema)}
        for key, value in data.items():
            if key not in names and (new := renamed_field(schema, key)) is not None:
                raise SchemaError(f"{_join(path, key)}: renamed to {_join(path, new)}")
            if key not in names:
                raise SchemaError(
                    f"{path + '.' if path else ''}{key}: unknown field (known: {', '.join(sorted(names))})"
                )
            check_against_schema(value, hints[key], f"{path + '.' if path else ''}{key}")
        return
    if origin is list:
        if not isinstance(data, list):
            raise SchemaError(f"{where}: expected a list, got {_describe(data)}")
        for index, item in enumerate(data):
            check_against_schema(item, args[0], f"{path}[{index}]")
        return
    if schema is float:
        if isinstance(data, bool) or not isinstance(data, (int, float)):
            raise SchemaError(f"{where}: expected a number, got {_describe(data)}")
    elif schema is int:
        if isinstance(data, bool) or not isinstance(data, int):
            raise SchemaError(f"{where}: expected an integer, got {_describe(data)}")
    elif schema is bool:
        if not isinstance(data, bool):
            raise SchemaError(f"{where}: expected true or false, got {_describe(data)}")
    elif schema is str:
        if not isinstance(data, str):
            raise SchemaError(f"{where}: expected a string, got {_describe(data)}")
