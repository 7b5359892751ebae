"""Wiring: whole Diagrams (simulation now; hardware and analysis builds
later) and the scenario files they read."""

from pathlib import Path

SCENARIOS_DIR = Path(__file__).resolve().parent / "scenarios"
