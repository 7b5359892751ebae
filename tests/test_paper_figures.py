"""The short version of analysis/paper_figures.py (its --short), run
through its command line: every figure and the report are written, and the
report carries numbers."""

import pytest

from analysis import paper_figures

pytestmark = pytest.mark.closed_loop


def test_paper_figures_short(tmp_path, capsys):
    paper_figures.main(["--out", str(tmp_path), "--short"])
    assert capsys.readouterr().out.endswith(f"wrote {tmp_path}/report.md and the figures\n")
    for name in ("fig4_gallop_solve_times", "fig5_trot_turn_and_acceleration", "fig6_bound_orientation", "fig7_kick"):
        assert (tmp_path / f"{name}.png").stat().st_size > 10_000
    for name in ("fig8_gallop_leg_data", "fig9_gallop_forces_orientation", "fig10_gallop_tracking"):
        assert (tmp_path / f"{name}.png").stat().st_size > 10_000
    report = (tmp_path / "report.md").read_text()
    rows = [line for line in report.splitlines() if line.startswith("| fig") and not line.startswith("| figure")]
    assert len(rows) == 6 and "FELL" not in report.split("fig8")[0]
    assert "hip speed peak" in report.split("fig8")[1].split("\n")[0]
    assert "peak vy 1." in report  # the kick pushes past 1 m/s
    assert len(report.splitlines()) == 10  # the lines make_figures returns
