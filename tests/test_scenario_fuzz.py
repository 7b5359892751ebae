"""The scenario loader under mutated input (hypothesis): the shipped
scenarios with keys deleted, values swapped for other types, NaN and
infinities, huge and negative numbers, unknown keys and deep nesting, and
files that are not UTF-8. The loader raises nothing but its one-line
ScenarioError, and a mutation it accepts runs without a non-finite torque."""

import copy
import math

import numpy as np
import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from cheetah3.diagrams import SCENARIOS_DIR
from cheetah3.diagrams.scenario import ScenarioError, load_scenario, parse_scenario

SHIPPED = {path.stem: yaml.safe_load(path.read_text()) or {} for path in sorted(SCENARIOS_DIR.glob("*.yaml"))}
NESTED = [[[[[[[[[[[[[[[[[[[[0.0]]]]]]]]]]]]]]]]]]]]
REPLACEMENTS = [
    math.nan,
    math.inf,
    -math.inf,
    1e308,
    -1e308,
    -1.0,
    0.0,
    10**30,
    -7,
    "text",
    "",
    [],
    {},
    None,
    True,
    NESTED,
    {"unknown": 1},
    [math.nan, 1.0, 2.0],
]


def _paths(data, prefix=()):
    yield prefix
    if isinstance(data, dict):
        for key, value in data.items():
            yield from _paths(value, (*prefix, key))
    elif isinstance(data, list):
        for index, value in enumerate(data):
            yield from _paths(value, (*prefix, index))


def _parent(data, path):
    for key in path[:-1]:
        data = data[key]
    return data


@st.composite
def mutated_scenarios(draw):
    data = copy.deepcopy(SHIPPED[draw(st.sampled_from(sorted(SHIPPED)))])
    for _ in range(draw(st.integers(1, 3))):
        path = draw(st.sampled_from(list(_paths(data))))
        kind = draw(st.sampled_from(["delete", "replace", "add_key"]))
        if not path:  # the whole file
            data = copy.deepcopy(draw(st.sampled_from(REPLACEMENTS))) if kind == "replace" else data
            continue
        parent = _parent(data, path)
        if kind == "delete":
            del parent[path[-1]]
        elif kind == "replace":
            parent[path[-1]] = copy.deepcopy(draw(st.sampled_from(REPLACEMENTS)))
        elif isinstance(parent[path[-1]], dict):
            key = draw(st.sampled_from(["colour", "Duration", "vx ", "mode"]))
            parent[path[-1]][key] = copy.deepcopy(draw(st.sampled_from(REPLACEMENTS)))
    return yaml.safe_dump(data)


def _load(text: str):
    """The scenario, or None after checking the loader's one-line error."""
    try:
        return parse_scenario(text, "fuzz.yaml")
    except ScenarioError as error:
        message = str(error)
        assert message.startswith("fuzz.yaml: ") and "\n" not in message, message
        return None


@settings(max_examples=300, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(mutated_scenarios())
def test_the_loader_answers_every_mutation_with_a_scenario_or_one_line(text):
    _load(text)


@pytest.mark.closed_loop
@settings(max_examples=16, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(mutated_scenarios())
def test_an_accepted_mutation_runs_without_a_non_finite_torque(text):
    from cheetah3.diagrams.runner import build_diagram, run_diagram

    scenario = _load(text)
    if scenario is None:
        return  # rejected, with its one line
    scenario.duration = min(scenario.duration, 0.5)
    run = run_diagram(build_diagram(scenario))
    assert np.all(np.isfinite(run.signals["joint_torques"]))


@pytest.mark.parametrize(
    "content",
    [b"\xff\xfe\x00duration: 3", b"duration: \x80\x81", b"commands: [{time: 0, gait: '\xc3\x28'}]"],
    ids=["utf16-bom", "high-bytes", "bad-sequence"],
)
def test_a_file_that_is_not_utf8_is_one_line(tmp_path, content):
    path = tmp_path / "bad.yaml"
    path.write_bytes(content)
    with pytest.raises(ScenarioError) as error:
        load_scenario(path)
    assert str(error.value) == f"{path}: not UTF-8 text"


def test_deep_nesting_is_one_line():
    text = "terrain: " + "[" * 5000 + "]" * 5000
    assert _load(text) is None
