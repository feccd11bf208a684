"""bench/events.py --hold-model-error: the wrong-model patch reaches the hold's prediction."""

import importlib.util
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def events():
    spec = importlib.util.spec_from_file_location("bench_events", ROOT / "bench" / "events.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@pytest.mark.slow
def test_hold_model_error_samples_more_with_a_wrong_model_and_keeps_the_set(events):
    rows = events.hold_model_error_rows([0.0, 0.3], learn=5.0, hold=5.0, kinds=("gain",),
                                        situations=("paper example (circle, eps 0.6)",))
    exact, wrong = rows
    assert exact["err"] == 0.0 and wrong["err"] == 0.3 and wrong["kind"] == "gain"
    assert exact["rules"] == ["predict"] and exact["events"] <= 2
    assert wrong["events"] >= exact["events"] + 3     # the tube fires: the error was applied
    assert exact["kept"] and wrong["kept"] and wrong["margin"] > 0


def test_wrong_prediction_changes_only_the_prediction(events):
    import numpy as np

    calls = []

    def other(t, w):
        calls.append(t)
        return -w
    wrong = events._wrong_prediction("drift", 0.1)
    sol = wrong(other, (0.0, 1.0), np.array([1.0]))
    assert calls and wrong.patched == 0 and abs(sol.y[0, -1] - np.exp(-1.0)) < 1e-3


@pytest.mark.slow
def test_chatter_table_compares_the_sliding_hold_with_its_peers_in_one_run(events):
    (row,) = events.chatter_rows(starts=((0.3, 0.2),))
    off, on = row[False], row[True]
    assert off[0] >= 0.9 * off[1] and on[0] < 0.5 * on[1] and on[0] <= 0.1 * off[0]
    assert on[2] <= off[2]
    n_per, period, cost_per = row["periodic"]
    assert n_per is not None and cost_per <= 1.01 * on[2] and period > 0
    assert row["continuous"][0] > on[1]
