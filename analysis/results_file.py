"""Results files that say what they were measured on: the commit and the date.

Every study writes its results file through these functions, so that each
file carries the commit of the code that measured it and the date it was
measured (UTC). A Markdown or text file gets a first line

    <!-- measured: commit 85c955e, 2026-12-24 -->

(invisible where the Markdown is rendered); a JSON object gets a
"measured" entry {"commit": ..., "date": ...}. `analysis/docs_tables.py`
reads them back to stamp the tables it renders into docs/.
"""

import datetime
import json
import re
import subprocess
from pathlib import Path
from typing import Any

REPOSITORY = Path(__file__).resolve().parent.parent
# the code a measurement depends on: a change left uncommitted there marks the commit "+changes"
MEASURED_CODE = ("cheetah3", "core", "diagrams", "models", "analysis")
STAMP = re.compile(
    r"^<!-- measured: commit (?P<commit>[0-9a-f]+(?:\+changes)?|unknown), (?P<date>\d{4}-\d{2}-\d{2}) -->\n"
)


def _git(*arguments: str) -> str:
    return subprocess.run(
        ["git", "-C", str(REPOSITORY), *arguments], capture_output=True, text=True, check=True
    ).stdout.strip()


def measured_on() -> dict[str, str]:
    """The commit the code is at (abbreviated; "+changes" when the code
    under MEASURED_CODE differs from it, results files aside; "unknown"
    outside a git checkout) and today's date (UTC)."""
    try:
        commit = _git("rev-parse", "--short", "HEAD")
        if _git("status", "--porcelain", "--", *MEASURED_CODE, ":(exclude)analysis/results"):
            commit += "+changes"
    except (OSError, subprocess.CalledProcessError):  # not a git checkout, or no git
        commit = "unknown"
    return {"commit": commit, "date": datetime.datetime.now(datetime.UTC).date().isoformat()}


# what the code was at when the study started (this module is imported as it
# starts): the default stamp, so that commits made while a long study runs do
# not name code it did not run
STARTED_ON = measured_on()


def stamp_line(measured: dict[str, str]) -> str:
    """The first line of a stamped Markdown or text results file."""
    return f"<!-- measured: commit {measured['commit']}, {measured['date']} -->\n"


def write_text(path: Path, text: str, measured: dict[str, str] | None = None) -> None:
    """Writes a Markdown or text results file, its first line the stamp
    (`measured`, or STARTED_ON)."""
    path.write_text(stamp_line(measured or STARTED_ON) + text)


def write_json(path: Path, data: dict[str, Any], measured: dict[str, str] | None = None) -> None:
    """Writes a JSON results file: the object `data` with a "measured"
    entry (`measured`, or STARTED_ON)."""
    path.write_text(json.dumps({"measured": measured or STARTED_ON, **data}, indent=1) + "\n")


def read_text(path: Path) -> tuple[str, dict[str, str]]:
    """A stamped Markdown or text results file: its text after the stamp
    and what it was measured on. A file without the stamp is an error
    naming it."""
    text = path.read_text()
    match = STAMP.match(text)
    if match is None:
        raise ValueError(f"{path}: no '<!-- measured: commit ..., YYYY-MM-DD -->' first line")
    return text[match.end() :], {"commit": match["commit"], "date": match["date"]}


def read_json(path: Path) -> tuple[dict[str, Any], dict[str, str]]:
    """A JSON results file: the object without its "measured" entry, and that entry."""
    data = json.loads(path.read_text())
    if not isinstance(data, dict) or not isinstance(data.get("measured"), dict):
        raise ValueError(f'{path}: no "measured": {{commit, date}} entry')
    measured = data.pop("measured")
    return data, measured
