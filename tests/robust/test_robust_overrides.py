"""``--set`` goes through the file's checks, takes nested keys and YAML mappings; ``--seed``."""

from __future__ import annotations

import argparse

import pytest

from ltlplan.errors import MissionError
from ltlplan.execute import apply_overrides
from ltlplan.mission.loader import load_mission
from ltlplan.mission.overrides import apply_to_data, parse_override, split_key

from .robust_fixtures import PAPER, QUICK, cli, report


@pytest.mark.parametrize("setting, words", [
    ("simulation.stage_time=abc", ["--set simulation.stage_time", "unknown name `abc`"]),
    ("simulation.hold_time=-1", ["--set simulation.hold_time", "must be >= 0, got -1"]),
    ("simulation.total_time=-1", ["--set simulation.total_time", "must be > 0"]),
    ("simulation.stage_time=.inf", ["--set simulation.stage_time", "not a finite number"]),
    ("simulation.stage_time=1e400", ["--set simulation.stage_time", "too large"]),
    ("simulation.warm_start=maybe", ["--set simulation.warm_start", "expected true or false"]),
    ("simulation.horizon=-3", ["--set simulation.horizon", "must be > 0"]),
    ("simulation.stage_time=2024-01-01", ["--set simulation.stage_time", "date"]),
    ("simulation.nosuch=1", ["--set simulation.nosuch", "unknown key `nosuch`"]),
    ("controller.params.nosuch=1", ["--set controller.params.nosuch", "has no parameter `nosuch`"]),
    ("controller.params.exploration={amplitude: 1, until: 50, seed: -3}",
     ["--set controller.params.exploration", "exploration.seed must be an integer >= 0"]),
    ("controller.params.exploration={amplitude: 1, until: 50, seed: abc}",
     ["--set controller.params.exploration", "exploration.seed", "'abc'"]),
    ("controller.params.exploration.seed=-1", ["controller.params.exploration", "exploration.seed"]),
    ("controller.params.input_bound=1e-300", ["controller.params.input_bound", "divide by zero"]),
    ("controller.params.lipschitz=1e-300", ["controller.params.lipschitz", "denominator"]),
    ("controller.params.lipschitz=1e200", ["controller.params.lipschitz", "denominator"]),
    ("controller.name=nosuch", ["--set controller.name", "unknown controller `nosuch`"]),
    ("nosuch.key=1", ["--set nosuch", "unknown key `nosuch`"]),
    ("simulation..stage_time=1", ["not a key path"]),
    ("simulation.stage_time", ["expects KEY=VALUE"]),
    ("initial_state[5]=1", ["initial_state", "no entry [5]"]),
    ("simulation.stage_time.x=1", ["not a mapping"]),
])
def test_bad_set_is_exit_2_with_the_key(tmp_path, capsys, setting, words):
    code, out, err = cli(capsys, PAPER, "--out", tmp_path, "--no-plots", "-q", "--set", setting)
    assert code == 2, err
    assert err.startswith("ltlplan: error: "), err
    for w in words:
        assert w in err, (w, err)
    rep = report(tmp_path)  # the folder existed: its report says why nothing ran
    assert rep["complete"] is False and rep["reason"] == "error"


def test_set_values_reach_the_mission():
    m = load_mission(PAPER, overrides=[
        ("controller.params.exploration", {"amplitude": 1, "until": 50, "seed": 3}),
        ("simulation.stage_time", 5), ("predicates.p1.epsilon", 0.3)])
    assert m.controller.params["exploration"] == {"amplitude": 1, "until": 50, "seed": 3}
    assert m.simulation.stage_time == 5.0 and m.predicates["p1"].epsilon == 0.3
    m = load_mission(PAPER, overrides={"controller.params.exploration.seed": 3})
    assert m.controller.params["exploration"] == {"amplitude": 1, "until": 50, "seed": 3}
    assert m.location_free if hasattr(m, "location_free") else True


def test_nested_set_through_the_cli(tmp_path, capsys):
    code, out, err = cli(capsys, "check", PAPER, "--set", "controller.params.exploration.seed=3",
                         "--set", "controller.params.exploration={amplitude: 2, until: 5, seed: 4}")
    assert code == 0, err
    assert "'amplitude': 2" in out and "'seed': 4" in out


def test_changing_the_controller_drops_its_parameters_by_name(tmp_path, capsys):
    code, out, err = cli(capsys, "check", PAPER, "--set", "controller.name=barrier-lqr")
    assert code == 0, err
    assert "dropped the parameters beta, lipschitz" in err and "barrier-actor-critic" in err
    m = load_mission(PAPER, overrides={"controller.name": "barrier-lqr"})
    assert "beta" not in m.controller.params and m.controller.params["Q"] == 800
    # a parameter given explicitly with the new name is refused by name, not dropped
    code, out, err = cli(capsys, "check", PAPER, "--set", "controller.name=barrier-lqr",
                         "--set", "controller.params.beta=0.3")
    assert code == 2 and "controller.params.beta" in err and "no parameter `beta`" in err


@pytest.mark.parametrize("seed, code_words", [("-5", (2, "--seed -5: must be >= 0")),
                                              ("abc", (2, "invalid int value")),
                                              ("1.5", (2, "invalid int value"))])
def test_bad_seed(tmp_path, capsys, seed, code_words):
    code, out, err = cli(capsys, QUICK, "--out", tmp_path, "--no-plots", "-q", "--seed", seed)
    assert code == code_words[0] and code_words[1] in err, err


def test_apply_overrides_validates_like_the_file():
    m = load_mission(PAPER)
    with pytest.raises(MissionError, match="hold_time: must be >= 0"):
        apply_overrides(m, {"simulation.hold_time": -1})
    with pytest.raises(MissionError, match="has no parameter"):
        apply_overrides(m, {"controller.params.nosuch": 1})
    m2 = apply_overrides(m, {"simulation": {"stage_time": 7}}, seed=4)
    assert m2.simulation.stage_time == 7 and m2.simulation.seed == 4 and m.simulation.seed == 0
    with pytest.raises(TypeError):
        apply_overrides(m, ["simulation.stage_time=3"])
    with pytest.raises(TypeError):
        apply_overrides(m, {}, seed="3")


def test_parse_override_and_keys():
    assert parse_override("a.b=[1, 2]") == ("a.b", [1, 2])
    assert parse_override("a=1e-4") == ("a", 1e-4)
    assert parse_override("a=") == ("a", None)
    assert split_key("a.b[0][1].c") == ["a", "b", 0, 1, "c"]
    for bad in ("a.", ".a", "a[x]", "a b", "a[-1]"):
        with pytest.raises(MissionError):
            split_key(bad)
    with pytest.raises(MissionError, match="not a finite number"):
        parse_override("a=.nan")
    with pytest.raises(MissionError, match="tag"):
        parse_override("a=!!python/object:os.system x")
    data = {"x": [1, 2]}
    new, _ = apply_to_data(data, {"x[1]": 5})
    assert new == {"x": [1, 5]} and data == {"x": [1, 2]}


def test_check_runs_the_checks_of_run(tmp_path, capsys):
    # valid as a file, but the start is outside the first stage's safety set: `run` refuses it
    # as bad input before simulating, so `check` must too (it said "valid" before)
    from .robust_fixtures import QUICK_TEXT, write_mission

    m = write_mission(tmp_path, QUICK_TEXT.replace("initial_state: [0.0, 0.0]", "initial_state: [9.0, 0.0]"))
    code_check, _, err_check = cli(capsys, "check", m)
    code_run, _, err_run = cli(capsys, m, "--out", tmp_path / "out", "-q", "--no-plots")
    assert code_check == code_run == 2
    assert "initial" in err_check and "not strictly inside" in err_check
    assert err_check.splitlines()[0] == err_run.splitlines()[0]
    # and the same with --set on the command line
    code, _, err = cli(capsys, "check", QUICK, "--set", "initial_state[0]=9")
    assert code == 2 and "not strictly inside" in err


def test_plan_takes_set(capsys):
    code, out, err = cli(capsys, "plan", QUICK, "--set", "simulation.horizon=-1")
    assert code == 2 and "--set simulation.horizon: must be > 0" in err
    code, out, err = cli(capsys, "plan", QUICK, "--set", "predicates.p2.epsilon=0.1")
    assert code == 0, err


def test_set_with_a_mapping_replaces_the_whole_value(tmp_path, capsys):
    # main: `--set simulation={stage_time: 7}` merged into the file's simulation section (its
    # hold_time and the rest stayed) although the docs say a mapping replaces a whole value
    from ltlplan.cli.options import load_with_overrides
    from ltlplan.mission.model import SimulationSpec

    filed = load_mission(PAPER)
    assert filed.simulation.total_time != SimulationSpec().total_time  # the file sets its own
    args = argparse.Namespace(mission=str(PAPER), overrides=["simulation={stage_time: 7}"], seed=None)
    m = load_with_overrides(args)
    assert m.simulation.stage_time == 7
    assert m.simulation.total_time == SimulationSpec().total_time  # the file's value is gone
    # the library's nested mapping still sets only the keys it names
    m2 = load_mission(PAPER, overrides={"simulation": {"stage_time": 7}})
    assert m2.simulation.stage_time == 7 and m2.simulation.total_time == filed.simulation.total_time
