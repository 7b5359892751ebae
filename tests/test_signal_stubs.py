"""The named vectors' type stub (cheetah3/signals/__init__.pyi) is what
cheetah3.signals.write_stubs writes from the layouts, and names every
accessor the classes have at run time."""

import re

from cheetah3 import signals
from cheetah3.signals.write_stubs import STUB, stub_text


def test_the_committed_stub_is_written_from_the_layouts():
    assert STUB.read_text() == stub_text(), "run: .venv/bin/python -m cheetah3.signals.write_stubs"


def test_the_stub_names_every_accessor_of_every_named_vector():
    stub = STUB.read_text()
    for name, cls in signals.CLASSES.items():
        body = stub.split(f"class {name}(NamedVector):", 1)[1].split("\nclass ", 1)[0]
        declared = set(re.findall(r"def (\w+)\(self", body))
        accessors = {field.name for field in cls.LAYOUT.fields} | {f"set_{field.name}" for field in cls.LAYOUT.fields}
        assert declared == accessors, name
        assert all(callable(getattr(cls, accessor)) for accessor in accessors)
