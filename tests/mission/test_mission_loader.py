"""What a valid mission file turns into: plants, references, regions, predicates, letters, locations."""

from __future__ import annotations

import pathlib

import numpy as np
import pytest
import yaml

import ltlplan
from ltlplan.mission.loader import load_mission_text

ROOT = pathlib.Path(__file__).resolve().parents[2]

HEAD = """\
system:
  states: [x1, x2]
  inputs: [u]
  f: ["-x1 + x2", "-0.5*x1 - 0.5*x2*(1 - (cos(2*x1) + 2)**2)"]
  g: [["0"], ["cos(2*x1) + 2"]]
initial_state: [1.0, -1.0]
"""
TAIL = """\
predicates:
  p1: {track: z1, epsilon: 0.6}
specification:
  cosafe: "F p1"
"""
Z1 = "trajectories:\n  z1: {type: linear, H: [[0, 0.5], [-0.5, 0]], z0: [0, 0.5]}\n"

DI = """\
system: {model: double_integrator_2d}
initial_state: {vy: 0.0, px: -7.0, py: -6.0, vx: 0.5}
"""


def _load(text: str, name: str = "t"):
    return load_mission_text(text, name=name)


def test_initial_state_mapping_is_ordered_by_state():
    m = _load(DI + "trajectories: {z1: {type: constant, point: [0, 0, 0, 0]}}\n" + TAIL)
    np.testing.assert_array_equal(m.initial_state, [-7.0, -6.0, 0.5, 0.0])
    assert m.state_names == ("px", "py", "vx", "vy")


def test_expression_plant_has_exact_jacobians():
    m = _load(HEAD + Z1 + TAIL)
    x = np.array([0.4, -0.2])
    jf, jg = m.system.jacobians(x)
    x1, x2 = x
    c = np.cos(2 * x1) + 2
    np.testing.assert_allclose(jf, [[-1, 1], [-0.5 + 0.5 * x2 * 2 * c * (-2 * np.sin(2 * x1)), -0.5 * (1 - c ** 2)]],
                               rtol=1e-14)
    np.testing.assert_allclose(jg[:, :, 0], [[0, 0], [-2 * np.sin(2 * x1), 0]], rtol=1e-14)
    # the same plant as the built-in model
    from ltlplan.systems.models import get_model

    ref = get_model("paper")
    X = np.random.default_rng(0).uniform(-2, 2, size=(20, 2))
    np.testing.assert_allclose(m.system.f(X), ref.f(X), rtol=1e-13, atol=1e-13)
    np.testing.assert_allclose(m.system.g(X), ref.g(X), rtol=1e-13, atol=1e-13)


def test_parameters_and_constant_expressions():
    text = HEAD.replace("  inputs: [u]\n", "  inputs: [u]\n  parameters: {a: 0.5, w: \"a/1\"}\n").replace(
        '"-0.5*x1 - 0.5*x2', '"-a*x1 - a*x2') + (
        "trajectories:\n  z1: {type: circle, center: [0, 0], radius: \"a/1\", omega: \"-w\", phase: \"pi/2\"}\n"
    ) + TAIL.replace("epsilon: 0.6", "epsilon: \"6e-1\"")
    m = _load(text)
    assert m.predicates["p1"].epsilon == pytest.approx(0.6)
    t = np.linspace(0, 10, 7)
    np.testing.assert_allclose(m.trajectories["z1"].sample(t),
                               0.5 * np.stack([np.sin(0.5 * t), np.cos(0.5 * t)], axis=1), atol=1e-9)
    x = np.array([0.3, 0.1])
    np.testing.assert_allclose(m.system.f(x)[1], -0.5 * 0.3 - 0.5 * 0.1 * (1 - (np.cos(0.6) + 2) ** 2))


def test_paper_tight_circle_equals_paper_linear_reference():
    a = ltlplan.load_mission(ROOT / "missions" / "paper_example.yaml").trajectories["z1"]
    b = ltlplan.load_mission(ROOT / "missions" / "paper_tight.yaml").trajectories["z1"]
    t = np.linspace(-3, 40, 50)
    np.testing.assert_allclose(a.sample(t), b.sample(t), atol=1e-9)
    assert b.is_linear


def test_circle_moves_the_velocity_states_consistently():
    text = DI + ("trajectories:\n  z1: {type: circle, center: [1, -2], radius: 3, omega: 0.2, phase: 0.3,"
                 " rest: {}}\n") + TAIL
    ref = _load(text).trajectories["z1"]
    t = np.linspace(0, 30, 13)
    th = 0.2 * t + 0.3
    expected = np.stack([1 + 3 * np.cos(th), -2 + 3 * np.sin(th), -0.6 * np.sin(th), 0.6 * np.cos(th)], axis=1)
    np.testing.assert_allclose(ref.sample(t), expected, atol=1e-8)
    # h(z) is the time derivative along the orbit
    z = ref.sample(t)
    np.testing.assert_allclose(ref.h(z), np.stack([-0.6 * np.sin(th), 0.6 * np.cos(th), -0.12 * np.cos(th),
                                                   -0.12 * np.sin(th)], axis=1), atol=1e-9)


def test_circle_without_velocities_and_rest_values():
    text = DI + ("trajectories:\n  z1: {type: circle, center: [0, 0], radius: 1, omega: 1, velocities: [],"
                 " rest: {vx: 0.25}}\n") + TAIL
    ref = _load(text).trajectories["z1"]
    t = np.array([0.0, 1.0, 2.0])
    np.testing.assert_allclose(ref.sample(t), np.stack([np.cos(t), np.sin(t), 0.25 + 0 * t, 0 * t], axis=1),
                               atol=1e-9)


def test_expression_trajectory():
    text = HEAD + "trajectories:\n  z1: {type: expression, h: [\"0.5*x2\", \"-0.5*x1\"], z0: [0, 0.5]}\n" + TAIL
    ref = _load(text).trajectories["z1"]
    t = np.linspace(0, 12, 5)
    np.testing.assert_allclose(ref.sample(t), 0.5 * np.stack([np.sin(0.5 * t), np.cos(0.5 * t)], axis=1), atol=1e-8)
    np.testing.assert_allclose(ref.jacobian(np.zeros(2)), [[0, 0.5], [-0.5, 0]])


def test_regions_box_subset_and_polytope_columns():
    text = DI + "trajectories: {z1: {type: constant, point: [0, 0, 0, 0]}}\n" + """\
regions:
  lane: {type: box, bounds: {py: [-1, 1]}}
  wedge: {type: polytope, states: [py, px], A: [[1, 1], [1, -1]], lower: [-2, -3], upper: [2, 3]}
""" + TAIL
    m = _load(text)
    lane, wedge = m.regions["lane"], m.regions["wedge"]
    np.testing.assert_array_equal(lane.A, [[0, 1, 0, 0]])
    assert not lane.is_full_rank
    np.testing.assert_array_equal(wedge.A, [[1, 1, 0, 0], [-1, 1, 0, 0]])
    np.testing.assert_array_equal(wedge.lower, [-2, -3])


def test_exclusive_groups_and_constraints():
    two = Z1 + "  z2: {type: constant, point: [2, 2]}\n"
    preds = "predicates:\n  p1: {track: z1, epsilon: 0.6}\n  p2: {track: z2, epsilon: 0.6}\n"
    m = _load(HEAD + two + preds + "specification: {cosafe: F p1 & F p2}\n")
    assert m.specification.exclusive == (frozenset({"p1", "p2"}),)
    m = _load(HEAD + two + preds + "specification: {cosafe: F p1 & F p2, exclusive: []}\n")
    assert m.specification.exclusive == ()
    m = _load(HEAD + two + preds + "specification: {cosafe: F p1 & F p2, constraints: [\"!(p1 & p2)\"]}\n")
    from ltlplan.logic.parser import parse

    assert m.specification.constraints == (parse("!(p1 & p2)"),)


def test_model_params_and_entry_point():
    m = _load(DI.replace("{model: double_integrator_2d}", "{model: double_integrator_2d, params: {damping: 0.5}}")
              + "trajectories: {z1: {type: constant, point: [0, 0, 0, 0]}}\n" + TAIL)
    np.testing.assert_allclose(m.system.f(np.array([0, 0, 1.0, 2.0])), [1.0, 2.0, -0.5, -1.0])
    text = ("system:\n  entry_point: ltlplan.systems.models:get_model\n  allow_python: true\n"
            "  params: {name: paper}\ninitial_state: [0, 0]\n" + Z1 + TAIL)
    m = _load(text)
    assert m.system.n == 2 and m.system.m == 1


def test_controller_params_become_arrays():
    m = _load(HEAD + Z1 + TAIL + "controller: {params: {Q: [[800, 0], [0, 800]], input_bound: 5, rtol: 1e-4}}\n")
    assert m.controller.params["rtol"] == 1e-4  # PyYAML reads 1e-4 as a string
    Q = m.controller.params["Q"]
    assert isinstance(Q, np.ndarray) and Q.shape == (2, 2) and not Q.flags.writeable
    assert m.controller.name == "barrier-actor-critic"
    assert m.controller.build().input_bound == 5


def test_simulation_defaults_and_values():
    m = _load(HEAD + Z1 + TAIL + "simulation: {stage_time: 10, max_step: 0.01, seed: null}\n")
    s = m.simulation
    assert (s.stage_time, s.max_step, s.seed, s.total_time) == (10.0, 0.01, None, 300.0)


def test_every_scalar_location_points_at_its_text():
    path = ROOT / "missions" / "search_and_rescue.yaml"
    text = path.read_text()
    lines = text.splitlines()
    m = ltlplan.load_mission(path)
    data = yaml.safe_load(text)

    def walk(value, key):
        if isinstance(value, dict):
            for k, v in value.items():
                yield from walk(v, f"{key}.{k}" if key else k)
        elif isinstance(value, list):
            for i, v in enumerate(value):
                yield from walk(v, f"{key}[{i}]")
        else:
            yield key, value

    count = 0
    for key, value in walk(data, ""):
        line, col = m.where(key)
        source = lines[line - 1][col - 1:]
        expected = str(value) if not isinstance(value, bool) else str(value).lower()
        if isinstance(value, float):
            expected = expected.rstrip("0").rstrip(".") if "." in expected else expected
        assert source.startswith(expected) or source.startswith(f'"{value}') or source.startswith(f"'{value}"), \
            (key, source, value)
        count += 1
    assert count > 30


def test_description_and_name():
    m = ltlplan.load_mission(ROOT / "missions" / "search_and_rescue.yaml")
    assert m.name == "search_and_rescue"
    assert m.description.startswith("Search orbit")
