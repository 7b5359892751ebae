"""A configuration dataclass copied into the compiled core's struct of the
same name: both are written from one definition (the core's struct and its
binding by core/generate_config_structs.py), so the copy is field by field."""

import dataclasses
from typing import Any

import numpy as np

from cheetah3 import _core


def core_struct(config: Any) -> Any:
    """The core's copy of `config` (one of the CORE_STRUCTS of
    cheetah3.estimation.estimation_config and cheetah3.controller_config)."""
    values = getattr(_core, type(config).__name__)()
    for field in dataclasses.fields(config):
        value = getattr(config, field.name)
        # a list field is an Eigen vector in the core, set from an array
        setattr(values, field.name, np.asarray(value, dtype=float) if isinstance(value, list | tuple) else value)
    return values
