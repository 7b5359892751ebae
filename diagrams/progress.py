"""Progress of runs and studies on stderr (tqdm): a bar redrawn in place on
a terminal; elsewhere (a CI log, a notebook's captured stream) tqdm's
occasional lines. Shared by the command line, the Python API and the
studies, so that stdout holds only results."""

from __future__ import annotations

import contextlib
import sys
from collections.abc import Callable, Iterator

from tqdm import tqdm


@contextlib.contextmanager
def simulation_progress(
    duration: float, description: str = "simulating", enabled: bool = True
) -> Iterator[Callable[[float], None]]:
    """A bar over `duration` simulated seconds on stderr; yields `show(t)`,
    which moves it to simulated time t (s). `enabled` False: no bar (show
    does nothing)."""
    bar = tqdm(
        total=round(duration, 6),
        desc=description,
        unit="s",
        unit_scale=False,
        bar_format="{desc}: {percentage:3.0f}%|{bar}| {n:.2f}/{total:.2f} s [{elapsed}<{remaining}]",
        file=sys.stderr,
        disable=not enabled,
        mininterval=0.5,
    )
    try:

        def show(t: float) -> None:
            bar.update(round(t, 6) - bar.n)

        yield show
    finally:
        bar.close()


def progress_bar(items, description: str, enabled: bool = True, unit: str = "run", total: int | None = None):
    """`items` (an iterable, or a count as an int: then update() the bar)
    counted on a bar on stderr, for a study's runs; `total`: how many an
    iterable without a length will give."""
    if isinstance(items, int):
        items, total = None, items
    return tqdm(items, desc=description, unit=unit, total=total, file=sys.stderr, disable=not enabled)


def note(line: str) -> None:
    """A line on stderr that does not tear a bar being drawn."""
    tqdm.write(line.rstrip("\n"), file=sys.stderr)
