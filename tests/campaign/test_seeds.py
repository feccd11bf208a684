"""Seeds that work: ``--seed`` / ``simulation.seed`` seed everything random in a run.

Same seed: byte-identical trace.csv and report.json (but for the wall time); different seeds:
different traces -- through the command line, ``ltlplan.run``, an explicit ``exploration.seed``
in the file, ``simulation.seed: null`` (fresh entropy, recorded), and a third-party controller
that receives its seed through the registry's seed protocol.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import ltlplan
from ltlplan.cli import main
from ltlplan.control import base, get, register, seeded_params, takes_seed
from ltlplan.execute import apply_overrides
from ltlplan.execute.controllers import build_controller as _build_controller
from ltlplan.mission.loader import load_mission_text

ROOT = Path(__file__).resolve().parents[2]
PAPER = ROOT / "missions" / "paper_example.yaml"
FAST = ["--set", "controller.params.rtol=1e-4", "--set", "controller.params.atol=1e-6", "--no-plots", "-q"]


def _cli(tmp_path, name, *args):
    out = tmp_path / name
    assert main([str(PAPER), "--out", str(out), *FAST, *args]) == 0
    rep = json.loads((out / "report.json").read_text())
    rep.pop("wall_time", None)
    return (out / "trace.csv").read_bytes(), rep


@pytest.mark.slow
def test_same_seed_byte_identical_different_seed_different(tmp_path, capsys):
    a_trace, a_rep = _cli(tmp_path, "a", "--seed", "3")
    b_trace, b_rep = _cli(tmp_path, "b", "--seed", "3")
    c_trace, c_rep = _cli(tmp_path, "c", "--seed", "4")
    assert a_trace == b_trace
    assert a_rep == b_rep
    assert a_trace != c_trace
    assert a_rep["settings"]["simulation"]["seed"] == 3 and c_rep["settings"]["simulation"]["seed"] == 4
    # simulation.seed through --set is the same thing as --seed here (no seed in the file's params)
    d_trace, _ = _cli(tmp_path, "d", "--set", "simulation.seed=4")
    assert d_trace == c_trace


def _paper_text(**replace: str) -> str:
    text = PAPER.read_text()
    for old, new in replace.items():
        assert old in text
        text = text.replace(old, new)
    return text


def _u(result) -> np.ndarray:
    return np.concatenate([s.u for s in result.segments if len(s.u)])


@pytest.mark.slow
def test_explicit_exploration_seed_is_replaced_by_the_run_seed():
    text = _paper_text(**{"exploration: {amplitude: 1, until: 50}":
                          "exploration: {amplitude: 1, until: 50, seed: 11}"})
    m = load_mission_text(text, name="paper")
    fast = {"controller.params.rtol": 1e-4, "controller.params.atol": 1e-6}
    # without --seed the file's exploration seed holds: simulation.seed alone changes nothing
    # that the exploration draws ...
    assert apply_overrides(m, {"simulation.seed": 5}).controller.params["exploration"]["seed"] == 11
    # ... while --seed replaces it, so two --seed values give two runs
    r1 = ltlplan.run(m, seed=1, overrides=fast)
    r2 = ltlplan.run(m, seed=2, overrides=fast)
    r1b = ltlplan.run(m, seed=1, overrides=fast)
    assert r1.mission.controller.params["exploration"]["seed"] == 1
    assert np.array_equal(_u(r1), _u(r1b))
    assert not np.array_equal(_u(r1), _u(r2))


@pytest.mark.slow
def test_null_seed_draws_a_fresh_seed_and_records_it():
    m = load_mission_text(_paper_text(**{"  seed: 0": "  seed: null"}), name="paper")
    fast = {"controller.params.rtol": 1e-4, "controller.params.atol": 1e-6, "simulation.hold_time": 0}
    r1, r2 = ltlplan.run(m, overrides=fast), ltlplan.run(m, overrides=fast)
    s1, s2 = r1.mission.simulation.seed, r2.mission.simulation.seed
    assert isinstance(s1, int) and isinstance(s2, int) and s1 != s2
    assert r1.to_dict()["settings"]["simulation"]["seed"] == s1
    # the recorded seed reproduces the run
    r3 = ltlplan.run(m, overrides=fast, seed=s1)
    assert np.array_equal(_u(r1), _u(r3))


def test_exploration_phases_follow_the_controller_seed():
    from ltlplan.control.actor_critic import Exploration

    e = Exploration(amplitude=1.0)
    s0, s0b, s1 = e.compile(1, 0.0, 0), e.compile(1, 0.0, 0), e.compile(1, 0.0, 1)
    assert np.array_equal(s0(0.3), s0b(0.3)) and not np.array_equal(s0(0.3), s1(0.3))
    fixed = Exploration(amplitude=1.0, seed=5)
    assert np.array_equal(fixed.compile(1, 0.0, 0)(0.3), fixed.compile(1, 0.0, 1)(0.3))


class _Seeded(base.ParamsMixin):
    """A third-party controller that draws random numbers (only its constructor matters here)."""

    def __init__(self, *, gain: float = 1.0, seed: int = 0) -> None:
        self.gain = gain
        self.seed = seed

    def check_params(self) -> None:
        pass


class _NoDraws(base.ParamsMixin):
    def __init__(self, *, gain: float = 1.0) -> None:
        self.gain = gain

    def check_params(self) -> None:
        pass


@pytest.fixture
def third_party():
    register("test-seeded")(_Seeded)
    register("test-no-draws")(_NoDraws)
    yield
    base._REGISTRY.pop("test-seeded", None)
    base._REGISTRY.pop("test-no-draws", None)


MINI = ("system: {model: paper}\ninitial_state: [0, 0]\n"
        "trajectories: {z: {type: constant, point: [1, 0]}}\n"
        "predicates: {p: {track: z, epsilon: 0.5}}\nspecification: {cosafe: F p}\n")


def test_third_party_controller_gets_the_run_seed(third_party):
    assert takes_seed(_Seeded) and not takes_seed(_NoDraws)
    m = load_mission_text(MINI + "controller: {name: test-seeded}\nsimulation: {seed: 9}\n")
    assert _build_controller(m).seed == 9
    assert _build_controller(apply_overrides(m, seed=21)).seed == 21
    # a seed in the file's parameters wins over simulation.seed, --seed wins over both
    m2 = load_mission_text(MINI + "controller: {name: test-seeded, params: {seed: 4}}\n"
                                  "simulation: {seed: 9}\n")
    assert _build_controller(m2).seed == 4
    assert _build_controller(apply_overrides(m2, seed=21)).seed == 21
    # a controller without a seed parameter is built without one
    m3 = load_mission_text(MINI + "controller: {name: test-no-draws}\n")
    assert isinstance(_build_controller(m3), _NoDraws)
    assert seeded_params(_NoDraws, {"gain": 2.0}, 5) == {"gain": 2.0}


def test_builtin_controller_gets_the_run_seed():
    m = load_mission_text(MINI + "simulation: {seed: 13}\n")
    assert _build_controller(m).seed == 13
    assert get(m.controller.name).__name__ == "BarrierActorCritic"


def test_initial_state_override_by_name():
    m = load_mission_text(MINI)
    m2 = apply_overrides(m, {"initial_state.x2": 0.25})
    assert m2.initial_state.tolist() == [0.0, 0.25] and m.initial_state.tolist() == [0.0, 0.0]
    with pytest.raises(ltlplan.MissionError, match="the states are x1, x2"):
        apply_overrides(m, {"initial_state.x3": 1.0})
    with pytest.raises(ltlplan.MissionError, match=r"initial_state.x1.*: expected a (finite )?number"):
        apply_overrides(m, {"initial_state.x1": "abc"})


@pytest.mark.slow
def test_initial_state_on_the_command_line(tmp_path, capsys):
    out = tmp_path / "o"
    code = main([str(PAPER), "--out", str(out), *FAST, "--set", "initial_state.x1=0.5",
                 "--set", "simulation.hold_time=0"])
    rep = json.loads((out / "report.json").read_text())
    assert code == 0
    assert rep["automaton_run"][0]["x"] == [0.5, -1.0]
