"""A configuration dataclass copied into the compiled core's struct of the
same name: both are written from one definition (the core's struct and its
binding by core/generate_config_structs.py), so the copy is field by field."""

import dataclasses
from typing import Any

from cheetah3 import _core


def core_struct(config: Any) -> Any:
    """The core's copy of `config` (one of cheetah3.estimation.estimation_config.CORE_STRUCTS)."""
    values = getattr(_core, type(config).__name__)()
    for field in dataclasses.fields(config):
        setattr(values, field.name, getattr(config, field.name))
    return values
