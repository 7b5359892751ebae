# Set-up and the two commands of the README. Everything installs into .venv;
# the compiled core (cheetah3._core) builds during the install and again
# whenever its sources change.
# the first of python3, python3.13, python3.12, python3.11 that is 3.11 to 3.13
PYTHON ?= $(shell for candidate in python3 python3.13 python3.12 python3.11; do \
	$$candidate -c 'import sys; sys.exit(not (3, 11) <= sys.version_info[:2] <= (3, 13))' 2>/dev/null && { echo $$candidate; break; }; done)
CXX ?= c++
VENV := .venv
STAMP := $(VENV)/.installed
CORE_SOURCES := CMakeLists.txt $(shell find core -name '*.cpp' -o -name '*.hpp' 2>/dev/null)
# the core's signal layouts and configuration structs are generated from
# their one definition
LAYOUT_SOURCES := cheetah3/signals/layouts.py core/generate_signal_layouts.py \
	cheetah3/estimation/estimation_config.py cheetah3/controller_config.py cheetah3/config_fields.py \
	core/generate_config_structs.py
# the build requirements of pyproject.toml (read by the chosen interpreter), installed into .venv so that the
# editable install builds the core there (and incrementally, in build/)
BUILD_REQUIREMENTS = $(shell $(PYTHON) -c "import tomllib; print(' '.join(repr(r) for r in tomllib.load(open('pyproject.toml', 'rb'))['build-system']['requires']))")

$(STAMP): pyproject.toml constraints.txt $(CORE_SOURCES) $(LAYOUT_SOURCES)
	@test -n "$(PYTHON)" || { echo "cheetah3 set-up: needs Python 3.11, 3.12 or 3.13 (none of python3, python3.13, python3.12, python3.11 is one): install one, or set PYTHON" >&2; exit 1; }
	@printf 'int main() { if constexpr (sizeof(long) >= 4) { return 0; } }\n' | $(CXX) -std=c++17 -x c++ - -o /dev/null 2>/dev/null \
		|| { echo "cheetah3 set-up: a C++17 compiler is needed to build the compiled core, and '$(CXX)' is not one (install g++ or clang++, or set CXX)" >&2; exit 1; }
	test -x $(VENV)/bin/python || $(PYTHON) -m venv $(VENV)
	$(VENV)/bin/pip install --quiet --upgrade pip
	@# the distribution was named cheetah3 before 0.2: its editable install would shadow this one
	-$(VENV)/bin/pip uninstall --quiet --yes cheetah3 2>/dev/null
	$(VENV)/bin/pip install --quiet -c constraints.txt $(BUILD_REQUIREMENTS)
	$(VENV)/bin/pip install --quiet -c constraints.txt --no-build-isolation -e ".[dev]"
	touch $(STAMP)

.PHONY: setup demo test lint fixtures
setup: $(STAMP)

demo: $(STAMP)
	$(VENV)/bin/cheetah3 simulate diagrams/scenarios/demo.yaml --out out/demo

lint: $(STAMP)
	$(VENV)/bin/ruff check .
	$(VENV)/bin/ruff format --check .
	$(VENV)/bin/clang-format --dry-run --Werror $(filter-out CMakeLists.txt,$(CORE_SOURCES))

# the tiers (pyproject's markers): everything but the real-time tier on two
# workers, a module to a worker (its fixtures built once); then the real-time
# tier alone, since its assertions read the wall clock
test: lint
	$(VENV)/bin/pytest -n 2 --dist loadfile -m "not realtime"
	$(VENV)/bin/pytest -m realtime

# re-record the golden data of the per-tick laws and the safety limits after
# a deliberate change; each prints the arrays that moved and by how much (say
# why in the commit)
fixtures: $(STAMP)
	$(VENV)/bin/python analysis/record_core_fixtures.py
	$(VENV)/bin/python analysis/record_safety_fixtures.py
