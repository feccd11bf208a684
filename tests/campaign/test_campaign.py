"""Campaign files: loading, the runs they define, validation errors with positions, the schema,
one run as a pure task, the reproduce command, results files (no Dask here)."""

from __future__ import annotations

import importlib.util
import json
import math
import os
from pathlib import Path

import numpy as np
import pytest

import ltlplan
from ltlplan.campaign import (CAMPAIGN, campaign_json_schema, is_campaign_file, load_campaign,
                              load_campaign_text)
from ltlplan.campaign.results import (RowWriter, columns, plot_histograms, plot_satisfaction_map,
                                      read_rows, summarize, wilson_interval)
from ltlplan.campaign.task import reproduce_args, run_row
from ltlplan.cli import main

ROOT = Path(__file__).resolve().parents[2]
MISSIONS = ROOT / "missions"
PAPER = MISSIONS / "paper_example.yaml"
SHIPPED = sorted(p for p in MISSIONS.rglob("*.yaml") if is_campaign_file(p))
FAST = "set: {controller.params.rtol: 1.0e-4, controller.params.atol: 1.0e-6}\n"


def _load(text: str, tmp_path: Path, validate: bool = True):
    p = tmp_path / "c.yaml"
    p.write_text(f"mission: {PAPER}\n" + text)
    return load_campaign(p, validate=validate), p


@pytest.mark.slow
def test_shipped_campaigns_load_and_fit_the_schema():
    assert any(p.name == "paper_example_sweep.yaml" for p in SHIPPED)
    spec = importlib.util.spec_from_file_location("_schema_test", ROOT / "tests" / "mission" /
                                                  "test_mission_schema.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    import yaml

    for p in SHIPPED:
        c = load_campaign(p)
        assert c.n_runs >= 1 and c.mission_path.exists()
        assert mod.validate(yaml.safe_load(p.read_text()), campaign_json_schema()) == []
    c = load_campaign(MISSIONS / "campaigns" / "paper_example_sweep.yaml")
    assert c.n_runs == 400 and c.keys == ("initial_state.x1", "initial_state.x2")
    # the schema also rejects what the loader rejects
    assert mod.validate({"mission": "m.yaml", "vary": {"x y": {"grid": [0, 1, 2]}}},
                        campaign_json_schema()) != []
    assert mod.validate({"mission": "m.yaml", "vary": {"x": {"gird": [0, 1, 2]}}},
                        campaign_json_schema()) != []
    assert mod.validate({"mission": "m.yaml", "vary": {}, "typo": 1}, campaign_json_schema()) != []


def test_schema_command(capsys):
    assert main(["schema", "--campaign"]) == 0
    s = json.loads(capsys.readouterr().out)
    assert s == campaign_json_schema()
    assert set(s["properties"]) == set(CAMPAIGN.fields) and s["required"] == ["mission", "vary"]
    assert main(["schema"]) == 0
    assert json.loads(capsys.readouterr().out)["title"] == "ltlplan mission"


def test_runs_product_order_and_draws(tmp_path):
    c, _ = _load("seed: 5\nsamples: 3\nvary:\n"
                 "  initial_state.x1: {grid: [-1, 1, 3]}\n"
                 "  controller.params.init: {values: [lqr, random]}\n"
                 "  controller.params.beta: {uniform: [0.1, 0.6]}\n"
                 "  controller.params.exploration: {choice: [null, false]}\n"
                 "  simulation.hold_time: {integers: [1, 4]}\n", tmp_path)
    assert c.n_points == 6 and c.n_runs == 18
    runs = list(c.runs())
    assert [r.run_id for r in runs] == list(range(18))
    # grid points: the last key varies fastest; samples of one point are consecutive
    pts = [(r.values["initial_state.x1"], r.values["controller.params.init"]) for r in runs[::3]]
    assert pts == [(-1.0, "lqr"), (-1.0, "random"), (0.0, "lqr"), (0.0, "random"), (1.0, "lqr"),
                   (1.0, "random")]
    betas = np.array([r.values["controller.params.beta"] for r in runs])
    assert np.all((betas >= 0.1) & (betas < 0.6)) and len(set(betas.tolist())) == 18
    assert {r.values["simulation.hold_time"] for r in runs} <= {1, 2, 3}
    assert {r.values["controller.params.exploration"] for r in runs} == {None, False}
    assert len({r.seed for r in runs}) == 18
    # a run depends only on (seed, run id): same again, different with another campaign seed
    assert c.run(7) == runs[7]
    c2, _ = _load("seed: 6\nsamples: 3\nvary:\n  initial_state.x1: {grid: [-1, 1, 3]}\n"
                  "  controller.params.init: {values: [lqr, random]}\n"
                  "  controller.params.beta: {uniform: [0.1, 0.6]}\n", tmp_path)
    assert c2.run(7).values["controller.params.beta"] != runs[7].values["controller.params.beta"]


def test_any_key_path_of_the_mission_file(tmp_path):
    c, _ = _load(FAST + "vary:\n  predicates.p1.epsilon: {values: [0.3, 0.6]}\n", tmp_path)
    r = c.run(1)
    from ltlplan.campaign.task import prepare

    m = prepare(c.load_mission(), r.overrides(c.fixed), r.seed)
    assert m.predicates["p1"].epsilon == 0.6 and m.simulation.seed == r.seed


def test_varied_or_set_simulation_seed_is_the_run_seed(tmp_path):
    c, _ = _load("vary:\n  simulation.seed: {integers: [0, 1000]}\n  initial_state.x1: {grid: [0, 1, 2]}\n",
                 tmp_path)
    assert all(r.seed == r.values["simulation.seed"] for r in c.runs())
    c, _ = _load("set: {simulation.seed: 42}\nvary:\n  initial_state.x1: {grid: [0, 1, 2]}\n", tmp_path)
    assert [r.seed for r in c.runs()] == [42, 42]


BAD = [
    ("vary:\n  controller.params.betta: {uniform: [0.1, 0.6]}\n", 3, 3,
     "vary.controller.params.betta", "has no parameter `betta`"),
    ("vary:\n  initial_state.x1: {grid: [-1, 1, 3]}\n  initial_state.x9: {grid: [0, 1, 2]}\n", 4, 3,
     "vary.initial_state.x9", "the states are x1, x2"),
    ("vary:\n  simulation.stage_time: {grid: [-5, 5, 3]}\n", 3, 33, "vary.simulation.stage_time.grid",
     "must be > 0"),
    ("vary:\n  controller.params.init: {choice: [lqr, warm]}\n", 3, 42,
     "vary.controller.params.init.choice[1]", "init must be one of ['lqr', 'random', 'zero']"),
    ("vary:\n  controller.params.beta: {uniform: [0.6, 0.1]}\n", 3, 37, "vary.controller.params.beta.uniform",
     "low < high"),
    ("vary:\n  initial_state.x1: {grid: [0, 1, 2.5]}\n", 3, 35, "vary.initial_state.x1.grid[2]",
     "whole number"),
    ("vary:\n  initial_state.x1: {gird: [0, 1, 2]}\n", 3, 21, "vary.initial_state.x1",
     "expected one of the keys"),
    ("vary:\n  x1: {grid: [0, 1, 2]}\n", 3, 3, "vary.x1", "unknown key `x1`"),
    ("vary:\n  predicates.p1.epsilon: {values: [0.3, -1]}\n", 3, 41, "vary.predicates.p1.epsilon.values[1]",
     "must be > 0"),
    ("vary:\n  a b: {values: [1]}\n", 3, 3, "vary.a b", "is not a key path"),
    ("samples: 0\nvary: {}\n", 2, 10, "samples", "must be >= 1"),
    ("vary: {initial_state.x1: {grid: [0, 1, 2]}}\nextra: 1\n", 3, 1, "extra", "unknown key `extra`"),
    ("set: {simulation.hold_time: -1}\nvary: {initial_state.x1: {grid: [0, 1, 2]}}\n", 2, 29,
     "set.simulation.hold_time", "must be >= 0"),
]


@pytest.mark.parametrize("text, line, column, key, words", BAD, ids=[b[3] for b in BAD])
def test_bad_campaign_is_exit_2_with_file_line_column(text, line, column, key, words, tmp_path, capsys):
    with pytest.raises(ltlplan.MissionError) as info:
        _load(text, tmp_path)
    e = info.value
    assert words in str(e)
    assert (e.path, e.line, e.column, e.key) == (str(tmp_path / "c.yaml"), line, column, key), str(e)
    # the command line: exit 2, FILE:LINE:COLUMN, no traceback, nothing run
    code = main(["sweep", str(tmp_path / "c.yaml"), "--out", str(tmp_path / "out"), "-q"])
    err = capsys.readouterr().err
    assert code == 2
    assert f"{tmp_path / 'c.yaml'}:{line}:{column}" in err and "Traceback" not in err
    assert not (tmp_path / "out").exists()


def test_missing_mission_and_bad_yaml(tmp_path, capsys):
    p = tmp_path / "c.yaml"
    p.write_text("mission: nowhere.yaml\nvary: {initial_state.x1: {grid: [0, 1, 2]}}\n")
    with pytest.raises(ltlplan.MissionError, match="cannot read the mission file") as info:
        load_campaign(p)
    assert info.value.line == 1
    p.write_text("mission: m.yaml\nvary: {a: !!python/object:os.system [ls]}\n")
    assert main(["sweep", str(p), "-q"]) == 2
    assert "not allowed" in capsys.readouterr().err


@pytest.mark.slow
def test_run_row_is_pure_and_reproducible_from_the_command_line(tmp_path, capsys):
    c, _ = _load(FAST + "vary:\n  initial_state.x1: {grid: [-1.3, 0.9, 2]}\n"
                 "  controller.params.beta: {uniform: [0.1, 0.6]}\n", tmp_path)
    spec = c.run(1)
    args = (c.mission_text, c.mission_path.stem, str(c.mission_path), spec.run_id, spec.values,
            spec.seed, c.fixed)
    a, b = run_row(*args), run_row(*args)
    a.pop("wall_s"), b.pop("wall_s")
    assert a == b
    assert a["exit_code"] == 0 and a["satisfied"] is True and a["t_accept"] > 0 and a["events"] > 0
    # the reproduce command gives the same run
    cmd = reproduce_args(str(c.mission_path), spec.values, c.fixed, spec.seed)
    out = tmp_path / "rep"
    assert main([*cmd[1:], "--out", str(out), "--no-plots", "-q"]) == 0
    rep = json.loads((out / "report.json").read_text())
    assert rep["verdict"] == a["verdict"]
    assert rep["totals"]["events"] == a["events"] and rep["totals"]["min_safety_margin"] == a["min_margin"]
    # another seed: another run
    other = run_row(*args[:5], spec.seed + 1, c.fixed)
    assert other["verdict"] != a["verdict"] or other["events"] != a["events"]


def test_run_row_never_raises(tmp_path):
    c, _ = _load("vary:\n  initial_state.x1: {grid: [0, 1, 2]}\n", tmp_path, validate=False)
    bad = run_row(c.mission_text, "m", None, 0, {"controller.params.beta": 5.0}, 0, {})
    assert bad["exit_code"] == 2 and bad["reason"] == "bad-input" and bad["verdict"].startswith("ERROR:")
    # an initial state inside p2's ball: the formula is already violated, no plan
    nop = run_row(c.mission_text, "m", None, 1, {"initial_state.x1": -1.0985, "initial_state.x2": -1.0985},
                  0, {})
    assert nop["reason"] == "initial-state" and nop["satisfied"] is False and nop["exit_code"] == 2
    assert "already makes the co-safe formula" in nop["verdict"]


def test_reproduce_args_round_trip():
    from ltlplan.mission.overrides import parse_override

    values = {"a.b": 0.1 + 0.2, "c.d": 1e-5, "e.f": -2.0, "g.h": "lqr", "i.j": True, "k.l": 7,
              "m.n": "yes", "o.p": None}
    args = reproduce_args("m.yaml", values, {}, 3)
    sets = [args[i + 1] for i, a in enumerate(args) if a == "--set"]
    back = dict(parse_override(s) for s in sets)
    assert back == values


@pytest.mark.slow
def test_wilson_interval_known_values():
    # Wilson (1927) / Newcombe (1998) table: 81/263 -> 0.2553 .. 0.3662
    lo, hi = wilson_interval(81, 263)
    assert (round(lo, 4), round(hi, 4)) == (0.2553, 0.3662)
    lo, hi = wilson_interval(0, 10)
    assert lo == 0.0 and hi == pytest.approx(0.2775, abs=1e-4)
    assert wilson_interval(10, 10)[1] == 1.0
    # against scipy's Wilson interval (without continuity correction)
    from scipy.stats import binomtest

    for k, n in [(0, 5), (3, 7), (40, 40), (381, 400), (1, 1000)]:
        ci = binomtest(k, n).proportion_ci(confidence_level=0.95, method="wilson")
        assert wilson_interval(k, n) == pytest.approx((ci.low, ci.high), abs=1e-12)


@pytest.mark.slow
def test_rows_file_whole_rows_only_and_summary(tmp_path):
    c, _ = _load("samples: 2\nvary:\n  initial_state.x1: {grid: [-1, 1, 3]}\n"
                 "  initial_state.x2: {grid: [-1, 1, 2]}\n", tmp_path, validate=False)
    header = columns(c.keys)
    p = tmp_path / "runs.csv"
    w = RowWriter(p, header, append=False)
    rows = []
    for spec in c.runs():
        ok = spec.run_id % 4 != 3
        row = {"run_id": spec.run_id, **spec.values, "seed": spec.seed, "exit_code": 0 if ok else 1,
               "satisfied": ok, "verdict": "SATISFIED: x, y" if ok else 'NOT SATISFIED: "q"',
               "reason": "satisfied" if ok else ("violation" if spec.run_id % 8 == 3 else "timeout"),
               "t_accept": 1.5 + spec.run_id if ok else None, "min_margin": 28.0 - spec.run_id / 3,
               "max_abs_u": 2.0, "events": 10 + spec.run_id, "solver_steps": 40, "wall_s": 0.1}
        w.write(row)
        rows.append(row)
    w.close()
    with open(p, "a") as fh:  # a torn last line (a crash mid-write)
        fh.write("12,0.5,0.5,1,0,tr")
    back = read_rows(p, c.keys)
    assert back == rows
    RowWriter(p, header, append=True).close()  # appending cuts the torn line
    assert p.read_text().endswith("\n") and len(read_rows(p, c.keys)) == 12
    s = summarize(c, back, complete=True)
    assert (s["runs"], s["satisfied"], s["complete"]) == (12, 9, True)
    assert s["rate_wilson95"] == list(wilson_interval(9, 12))
    assert s["failures"] == {"violation": 2, "timeout": 1}
    assert [w["run_id"] for w in s["worst"][:3]] == [11, 3, 7]  # violations first, smallest margin first
    assert s["worst"][0]["reproduce"].startswith("ltlplan ") and "--seed" in s["worst"][0]["reproduce"]
    assert plot_satisfaction_map(c, back, tmp_path / "map.png")
    assert plot_histograms(back, tmp_path / "hist.png")
    assert (tmp_path / "map.png").stat().st_size > 10_000
    # no map without two initial-state coordinates
    c1, _ = _load("vary:\n  controller.params.beta: {uniform: [0.1, 0.6]}\n", tmp_path, validate=False)
    assert not plot_satisfaction_map(c1, back, tmp_path / "none.png")
    assert not (tmp_path / "none.png").exists()


def test_a_second_sweep_into_a_locked_folder_is_refused(tmp_path, capsys):
    # the lock is taken before any Dask cluster starts: no cluster here
    from ltlplan.campaign.engine import LOCK_NAME
    from ltlplan.report.files import FolderLock

    _, path = _load("vary: {initial_state.x1: {grid: [-1, 1, 2]}}\n", tmp_path)
    out = tmp_path / "out"
    out.mkdir()
    with FolderLock(out / LOCK_NAME, "sweep"):
        assert main(["sweep", str(path), "--out", str(out), "-q"]) == 2
        err = capsys.readouterr().err
        assert "another ltlplan sweep" in err and f"pid {os.getpid()}" in err
        assert not (out / "runs.csv").exists()
    assert not (out / LOCK_NAME).exists()
    # a stale lock (its process is gone) is taken over: the sweep then holds the folder
    (out / LOCK_NAME).write_text(json.dumps({"pid": 2 ** 22 + 12345, "host": os.uname().nodename}))
    lock = FolderLock(out / LOCK_NAME, "sweep")
    lock.acquire()
    assert json.loads((out / LOCK_NAME).read_text())["pid"] == os.getpid()
    lock.release()
    assert not (out / LOCK_NAME).exists()


@pytest.mark.slow
def test_a_worker_without_blas_settings_gets_one_blas_thread():
    # as in a worker started without OPENBLAS_NUM_THREADS (`dask worker --no-nanny`): the first
    # task limits the loaded OpenBLAS libraries to one thread; a user's setting is left alone
    import subprocess
    import sys

    code = """
import ctypes, sys
from ltlplan.campaign.task import one_blas_thread
changed = one_blas_thread()
def threads(path):
    lib = ctypes.CDLL(path)
    for n in ("openblas_get_num_threads", "openblas_get_num_threads64_",
              "scipy_openblas_get_num_threads", "scipy_openblas_get_num_threads64_"):
        if hasattr(lib, n):
            return getattr(lib, n)()
import json
print(json.dumps([len(changed), sorted({threads(p) for p in changed}), one_blas_thread()]))
"""
    env = {k: v for k, v in os.environ.items() if k not in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS",
                                                             "MKL_NUM_THREADS")}
    env["PYTHONPATH"] = str(ROOT)
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                         timeout=120)
    assert out.returncode == 0, out.stderr
    n, threads, again = json.loads(out.stdout)
    if n == 0:
        pytest.skip("no OpenBLAS library found in /proc/self/maps (not Linux, or another BLAS)")
    assert threads == [1] and again == []  # every library changed has one thread; once per process
    env["OPENBLAS_NUM_THREADS"] = "2"
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                         timeout=120)
    assert json.loads(out.stdout)[0] == 0  # the user's setting wins
