"""The results tables of README.md and docs/ are those their results files give
(analysis/docs_tables.py), each stamped with the commit and date it was
measured on (analysis/results_file.py); the pages' links lead to files."""

import json
import re
import shutil
from pathlib import Path

import pytest

from analysis import docs_tables, results_file

REPOSITORY = Path(__file__).resolve().parent.parent


def test_every_page_table_equals_its_results_file():
    assert docs_tables.stale_pages() == []


def test_every_table_is_on_a_page_and_every_marker_names_a_table():
    names = [name for page in docs_tables.pages() for name in docs_tables.table_names(page.read_text())]
    assert set(names) == set(docs_tables.TABLES)
    assert len(names) == len(set(names)), "a table rendered on two pages"


def test_each_rendered_table_says_its_commit_and_date():
    for name in docs_tables.TABLES:
        block = docs_tables.render_block(name)
        stamp = re.match(r"Measured on commit [0-9a-f]{7,}(\+changes)?, \d{4}-\d{2}-\d{2} \(`analysis/results/", block)
        assert stamp, f"{name}: {block.splitlines()[0]}"
        rows = [line for line in block.splitlines() if line.startswith("|")]
        assert len(rows) >= 3, f"{name}: no table rows"
        assert len({row.count("|") for row in rows}) == 1, f"{name}: rows of different widths"


@pytest.fixture
def copy_of_pages(tmp_path) -> Path:
    """README.md, docs/ and analysis/results/ (without its large files) in a folder of their own."""
    shutil.copy(REPOSITORY / "README.md", tmp_path / "README.md")
    shutil.copytree(REPOSITORY / "docs", tmp_path / "docs")
    shutil.copytree(
        REPOSITORY / "analysis" / "results",
        tmp_path / "analysis" / "results",
        ignore=shutil.ignore_patterns("*.npz", "*.png", "*.csv"),
    )
    return tmp_path


def test_a_changed_result_makes_its_page_stale(copy_of_pages):
    assert docs_tables.stale_pages(copy_of_pages) == []
    results = copy_of_pages / "analysis" / "results" / "sim_to_sim.md"
    text, measured = results_file.read_text(results)
    first_row = next(line for line in text.splitlines() if line.startswith("| trot"))
    results_file.write_text(results, text.replace(first_row, first_row.replace("| no |", "| yes |", 1)), measured)
    assert docs_tables.stale_pages(copy_of_pages) == [copy_of_pages / "docs" / "engines.md"]
    page = copy_of_pages / "docs" / "engines.md"
    page.write_text(docs_tables.render_page(page.read_text(), copy_of_pages))
    assert docs_tables.stale_pages(copy_of_pages) == []
    assert first_row.replace("| no |", "| yes |", 1) in page.read_text()


def test_a_hand_edited_table_is_stale_and_the_command_line_renders_it_again(copy_of_pages, capsys):
    page = copy_of_pages / "docs" / "studies" / "standing_stability.md"
    rendered = page.read_text()
    page.write_text(rendered.replace("| cheetah3 | composite * | 99 |", "| cheetah3 | composite * | 98 |"))
    assert page.read_text() != rendered
    assert docs_tables.stale_pages(copy_of_pages) == [page]
    # the script's own command line: --check fails naming the page, a plain run rewrites it
    with pytest.raises(SystemExit, match="run: .venv/bin/python analysis/docs_tables.py"):
        docs_tables.main(["--root", str(copy_of_pages), "--check"])
    assert capsys.readouterr().err == "docs/studies/standing_stability.md: its tables differ from the results files\n"
    docs_tables.main(["--root", str(copy_of_pages)])
    assert capsys.readouterr().out == "rewrote docs/studies/standing_stability.md\n"
    assert page.read_text() == rendered
    docs_tables.main(["--root", str(copy_of_pages), "--check"])  # nothing stale: returns


def test_a_new_measurement_changes_the_stamp(copy_of_pages):
    results = copy_of_pages / "analysis" / "results" / "latency.md"
    text, _ = results_file.read_text(results)
    results_file.write_text(results, text, {"commit": "abcdef1", "date": "2027-01-02"})
    block = docs_tables.render_block("latency", copy_of_pages)
    assert block.startswith("Measured on commit abcdef1, 2027-01-02 (`analysis/results/latency.md`)")


def test_a_results_file_without_its_stamp_is_an_error_naming_it(copy_of_pages):
    results = copy_of_pages / "analysis" / "results" / "stride_maps.md"
    text, _ = results_file.read_text(results)
    results.write_text(text)
    with pytest.raises(ValueError, match=r"stride_maps\.md: no '<!-- measured"):
        docs_tables.render_block("stride_maps", copy_of_pages)
    envelope = copy_of_pages / "analysis" / "results" / "gait_envelope" / "go1" / "gait_envelope.json"
    data, _ = results_file.read_json(envelope)
    envelope.write_text(json.dumps(data))
    with pytest.raises(ValueError, match=r"go1/gait_envelope\.json: no \"measured\""):
        docs_tables.render_block("gait_envelope", copy_of_pages)


def test_an_unknown_table_is_an_error_naming_the_known_ones():
    with pytest.raises(ValueError, match=r"unknown table 'sim2sim' \(known: sim_to_sim, "):
        docs_tables.render_page("<!-- table: sim2sim -->\n<!-- end table -->\n")


def test_the_stamp_round_trips(tmp_path):
    measured = results_file.measured_on()
    assert re.fullmatch(r"[0-9a-f]{7,}(\+changes)?", measured["commit"])
    assert re.fullmatch(r"\d{4}-\d{2}-\d{2}", measured["date"])
    results_file.write_text(tmp_path / "t.md", "| a |\n|---|\n| 1 |\n", measured)
    assert results_file.read_text(tmp_path / "t.md") == ("| a |\n|---|\n| 1 |\n", measured)
    results_file.write_json(tmp_path / "t.json", {"runs": [1, 2]}, measured)
    assert results_file.read_json(tmp_path / "t.json") == ({"runs": [1, 2]}, measured)


def test_an_envelope_cell_says_the_largest_level_held_and_what_came_next():
    def staircase(means, held):
        return {"levels": [1.0, 2.0, 3.0], "means": means, "held": held}

    assert docs_tables._envelope_cell(staircase([1.0, 2.0, 3.05], [1.0, 2.0, 3.0]), False) == "at least 3.00"
    assert docs_tables._envelope_cell(staircase([1.0, 1.96], [1.0, 2.0]), False) == "2.00 (fell at 3.00)"
    assert docs_tables._envelope_cell(staircase([1.0, 1.5, 1.7], [1.0]), False) == "1.00 (2.00: mean 1.50)"
    assert docs_tables._envelope_cell(staircase([], []), False) == "none (fell at 1.00)"
    assert docs_tables._envelope_cell(staircase([1.0], [1.0]), True) == "57 (fell at 115)"


def _anchor(heading: str) -> str:
    """GitHub's anchor of a Markdown heading."""
    return re.sub(r"[^\w\- ]", "", heading.strip().lower()).replace(" ", "-")


def test_the_pages_links_lead_to_files_and_headings():
    link = re.compile(r"\]\((?!https?://)([^)#\s]*)(?:#([^)\s]*))?\)")
    for page in docs_tables.pages():
        for target, anchor in link.findall(page.read_text()):
            path = (page.parent / target).resolve() if target else page
            where = f"{page.relative_to(REPOSITORY)}: {target}#{anchor}"
            assert path.exists(), f"{where}: no such file"
            if anchor:
                headings = re.findall(r"^#+ (.*)$", path.read_text(), flags=re.M)
                assert anchor in {_anchor(h) for h in headings}, f"{where}: no such heading"
