"""Wiring (installed as ``cheetah3.diagrams``): whole Diagrams for simulation,
hardware and analysis, the scenario files they read, and the command line."""

from cheetah3.package_data import scenarios_folder

SCENARIOS_DIR = scenarios_folder()
