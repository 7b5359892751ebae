"""The short version of analysis/paper_figures.py: every figure and the
report are written, and the report carries numbers."""

from analysis.paper_figures import make_figures


def test_paper_figures_short(tmp_path):
    lines = make_figures(tmp_path, short=True)
    for name in ("fig4_gallop_solve_times", "fig5_trot_turn_and_acceleration", "fig6_bound_orientation", "fig7_kick"):
        assert (tmp_path / f"{name}.png").stat().st_size > 10_000
    assert (tmp_path / "fig10_gallop_tracking.png").exists()
    report = (tmp_path / "report.md").read_text()
    rows = [line for line in report.splitlines() if line.startswith("| fig") and not line.startswith("| figure")]
    assert len(rows) == 5 and "FELL" not in report.split("fig10")[0]
    assert "peak vy 1." in report  # the kick pushes past 1 m/s
    assert len(lines) == 9
