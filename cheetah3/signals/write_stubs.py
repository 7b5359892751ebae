"""Writes cheetah3/signals/__init__.pyi: the named vectors' accessors, which
named_vector makes at import time from cheetah3.signals.layouts, spelled out
as a type stub so that an editor, a type checker and grep find them
(`RobotStateVector.angular_velocity`). tests/test_signal_stubs.py holds the
committed stub to what this writes from the layouts.

  .venv/bin/python -m cheetah3.signals.write_stubs
"""

from __future__ import annotations

import sys
from pathlib import Path

from cheetah3.signals.layouts import LAYOUTS, Layout

STUB = Path(__file__).with_name("__init__.pyi")
HEADER = '''"""Type stub of cheetah3.signals, written by cheetah3.signals.write_stubs
from cheetah3.signals.layouts: do not edit by hand."""

import numpy as np

from cheetah3.signals.named_vector import CLASSES as CLASSES
from cheetah3.signals.named_vector import NamedVector as NamedVector
'''


def _class_stub(layout: Layout) -> str:
    lines = [f"class {layout.class_name}(NamedVector):", f'    """{layout.doc}"""', ""]
    for field in layout.fields:
        scalar = field.size == 1 and not field.per_step
        value = "float" if scalar else "np.ndarray"
        entries = f"{field.size} per MPC step" if field.per_step else f"{field.size}"
        lines += [
            f"    def {field.name}(self) -> {value}:",
            f'        """{field.doc} ({entries})"""',
            f"    def set_{field.name}(self, value: {'float' if scalar else 'np.ndarray | float'}) -> None: ...",
        ]
    return "\n".join(lines) + "\n"


def stub_text() -> str:
    classes = "\n\n".join(_class_stub(layout) for layout in LAYOUTS)
    names = ", ".join(f'"{layout.class_name}"' for layout in LAYOUTS)
    return f'{HEADER}\n\n{classes}\n__all__ = ["NamedVector", {names}]\n'


def main() -> int:
    STUB.write_text(stub_text())
    print(f"wrote {STUB}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
