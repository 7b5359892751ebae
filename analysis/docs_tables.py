"""Renders the results tables of docs/ from their results files.

A page holds a table between two markers,

    <!-- table: NAME -->
    ...
    <!-- end table -->

and everything between them is generated: a line naming the commit and the
date the results file was measured on (its stamp, `analysis/results_file.py`)
and the file, then the table. NAME is one of TABLES.

  .venv/bin/python analysis/docs_tables.py            # rewrite the tables of every page under docs/ and README.md
  .venv/bin/python analysis/docs_tables.py --check    # exit 1 naming each page whose tables differ from their files

(`--root FOLDER`: the pages and results files of another copy of the repository.)
"""

import argparse
import dataclasses
import math
import re
import sys
from collections.abc import Callable
from pathlib import Path

if __package__ in (None, ""):  # run as a script: the repository root on the path, for `analysis.*`
    sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from analysis import results_file  # noqa: E402

REPOSITORY = Path(__file__).resolve().parent.parent
RESULTS = Path("analysis/results")
BLOCK = re.compile(r"(<!-- table: (?P<name>[a-z0-9_]+) -->\n)(?P<body>.*?)(<!-- end table -->)", re.DOTALL)
ENVELOPE_ROBOTS = ("cheetah3", "mini_cheetah", "go1", "a1", "go2", "solo12", "anymal_c")
ENVELOPE_COLUMNS = (("trot", "vx"), ("bound", "vx"), ("gallop", "vx"), ("trot", "yaw_rate"))


@dataclasses.dataclass(frozen=True)
class Rendered:
    """A table and what it was measured on: (commit, date) per results file."""

    table: str
    sources: dict[Path, dict[str, str]]


def markdown_table(path: Path) -> Callable[[Path], Rendered]:
    """The first table of a stamped Markdown or text results file."""

    def render(root: Path) -> Rendered:
        text, measured = results_file.read_text(root / path)
        rows, started = [], False
        for line in text.splitlines():
            if line.startswith("|"):
                rows.append(line)
                started = True
            elif started:
                break
        if not rows:
            raise ValueError(f"{path}: holds no table")
        return Rendered("\n".join(rows) + "\n", {path: measured})

    return render


def _envelope_cell(staircase: dict | None, degrees: bool) -> str:
    """One staircase: the largest level held, and what the next level did."""
    if staircase is None:
        return "-"
    levels, means, held = staircase["levels"], staircase["means"], staircase["held"]

    def level_text(value: float) -> str:
        return f"{math.degrees(value):.0f}" if degrees else f"{value:.2f}"

    best = max(held, default=None)
    if best is not None and best == levels[-1]:
        return f"at least {level_text(best)}"
    following = 0 if best is None else levels.index(best) + 1
    if following < len(means):
        mean = means[following]
        why = f"{level_text(levels[following])}: mean {level_text(mean)}"
    else:  # the run ended during that level: it fell
        why = f"fell at {level_text(levels[following])}"
    return f"{'none' if best is None else level_text(best)} ({why})"


def envelope_table(root: Path) -> Rendered:
    """The gait envelope of every robot, from analysis/results/gait_envelope/ROBOT/gait_envelope.json."""
    lines = [
        "| robot | trot (m/s) | bound (m/s) | gallop (m/s) | trot yaw rate (deg/s) |",
        "|---|---|---|---|---|",
    ]
    sources = {}
    for robot in ENVELOPE_ROBOTS:
        path = RESULTS / "gait_envelope" / robot / "gait_envelope.json"
        data, measured = results_file.read_json(root / path)
        sources[path] = measured
        cells = [_envelope_cell(data.get(gait, {}).get(key), key == "yaw_rate") for gait, key in ENVELOPE_COLUMNS]
        lines.append(f"| `{robot}` | " + " | ".join(cells) + " |")
    return Rendered("\n".join(lines) + "\n", sources)


TABLES: dict[str, Callable[[Path], Rendered]] = {
    "sim_to_sim": markdown_table(RESULTS / "sim_to_sim.md"),
    "bench_sim_mujoco": markdown_table(RESULTS / "bench_sim_mujoco.txt"),
    "standing_boundaries": markdown_table(RESULTS / "standing_boundaries.md"),
    "stride_maps": markdown_table(RESULTS / "stride_maps.md"),
    "stride_map_grid": markdown_table(RESULTS / "stride_map_grid.md"),
    "hardware_loop": markdown_table(RESULTS / "hardware_loop.md"),
    "latency": markdown_table(RESULTS / "latency.md"),
    "robustness": markdown_table(RESULTS / "robustness.md"),
    "gait_envelope": envelope_table,
}


def _files(paths: list[Path]) -> str:
    """One path, or the paths as one pattern where they differ in one folder
    (analysis/results/gait_envelope/*/gait_envelope.json), else listed."""
    parts = [path.parts for path in paths]
    if len(paths) > 1 and len({len(p) for p in parts}) == 1:
        differing = [i for i in range(len(parts[0])) if len({p[i] for p in parts}) > 1]
        if len(differing) == 1:
            return Path(*("*" if i == differing[0] else part for i, part in enumerate(parts[0]))).as_posix()
    return "`, `".join(path.as_posix() for path in paths)


def measured_line(sources: dict[Path, dict[str, str]]) -> str:
    """'Measured on commit C, DATE (`FILE`).', one clause per distinct stamp."""
    by_stamp: dict[tuple[str, str], list[Path]] = {}
    for path, measured in sources.items():
        by_stamp.setdefault((measured["commit"], measured["date"]), []).append(path)
    clauses = []
    for (commit, date), paths in sorted(by_stamp.items(), key=lambda item: item[0][1]):
        clauses.append(f"commit {commit}, {date} (`{_files(paths)}`)")
    return "Measured on " + "; ".join(clauses) + "; rendered by `analysis/docs_tables.py`.\n"


def render_block(name: str, root: Path = REPOSITORY) -> str:
    """What goes between a page's markers for table `name`."""
    if name not in TABLES:
        raise ValueError(f"unknown table '{name}' (known: {', '.join(TABLES)})")
    rendered = TABLES[name](root)
    return measured_line(rendered.sources) + "\n" + rendered.table


def render_page(text: str, root: Path = REPOSITORY) -> str:
    """The page with every table between its markers rendered anew."""
    return BLOCK.sub(lambda m: m.group(1) + render_block(m["name"], root) + m.group(4), text)


def pages(root: Path = REPOSITORY) -> list[Path]:
    """The pages that may hold tables: README.md and docs/**/*.md."""
    return [root / "README.md", *sorted((root / "docs").rglob("*.md"))]


def table_names(text: str) -> list[str]:
    """The tables a page holds, in order."""
    return [m["name"] for m in BLOCK.finditer(text)]


def stale_pages(root: Path = REPOSITORY) -> list[Path]:
    """The pages whose tables differ from what their results files give."""
    return [page for page in pages(root) if page.exists() and render_page(page.read_text(), root) != page.read_text()]


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--check", action="store_true", help="change nothing; exit 1 if a page's tables are stale")
    parser.add_argument(
        "--root", type=Path, default=REPOSITORY, help="the folder holding README.md, docs/ and analysis/results/"
    )
    args = parser.parse_args(argv)
    root = args.root
    try:
        if args.check:
            stale = stale_pages(root)
            for page in stale:
                print(f"{page.relative_to(root)}: its tables differ from the results files", file=sys.stderr)
            if stale:
                sys.exit("run: .venv/bin/python analysis/docs_tables.py")
            return
        for page in pages(root):
            if page.exists() and (text := render_page(page.read_text(), root)) != page.read_text():
                page.write_text(text)
                print(f"rewrote {page.relative_to(root)}")
    except (ValueError, OSError) as error:
        sys.exit(f"docs_tables: {error}")


if __name__ == "__main__":
    main()
