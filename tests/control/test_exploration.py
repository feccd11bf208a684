"""The probing signal (ltlplan.control.exploration) as a part: its formula by hand, switch-off,
seeds, validation; no ODE."""

import math

import numpy as np
import pytest

from ltlplan.control.exploration import Exploration
from ltlplan.errors import ControllerError


def test_signal_is_the_sum_of_sines_by_hand():
    e = Exploration(amplitude=2.0, frequencies=(1.0, 3.0), until=5.0, seed=4)
    sig = e.compile(2, t0=10.0)
    ph = np.random.default_rng(4).uniform(0, 2 * np.pi, size=(2, 2))
    t = 11.3
    expect = 1.0 * (np.sin(1.0 * 1.3 + ph[:, 0]) + np.sin(3.0 * 1.3 + ph[:, 1]))   # amplitude / N = 1
    assert np.allclose(sig(t), expect, rtol=1e-14)
    assert np.all(sig(15.0) == 0.0) and np.all(sig(14.999) != 0.0)      # off at t0 + until
    assert max(float(np.abs(sig(t_)).max()) for t_ in np.linspace(10, 15, 501)) <= 2.0


def test_seed_from_the_controller_unless_its_own():
    e = Exploration()
    assert np.array_equal(e.compile(1, 0.0, seed=3)(0.7), e.compile(1, 0.0, seed=3)(0.7))
    assert not np.array_equal(e.compile(1, 0.0, seed=3)(0.7), e.compile(1, 0.0, seed=4)(0.7))
    own = Exploration(seed=9)
    assert np.array_equal(own.compile(1, 0.0, seed=3)(0.7), own.compile(1, 0.0, seed=4)(0.7))
    assert np.all(Exploration(amplitude=0.0).compile(2, 0.0)(1.0) == 0.0)


def test_from_spec_and_check():
    assert Exploration.from_spec(None) is None and Exploration.from_spec(False) is None
    e = Exploration.from_spec({"amplitude": 1.5, "frequencies": [1, 2]})
    assert e.frequencies == (1.0, 2.0) and e.until == math.inf
    with pytest.raises(ControllerError, match=r"exploration: unknown keys \['amp'\]"):
        Exploration.from_spec({"amp": 1})
    with pytest.raises(ControllerError, match="exploration.frequencies must be a list of numbers"):
        Exploration.from_spec({"frequencies": "fast"})
    for bad, msg in [(dict(amplitude=-1.0), "amplitude must be finite and >= 0"),
                     (dict(frequencies=(0.0,)), "frequencies must be positive finite numbers"),
                     (dict(until=-1.0), "until must be >= 0"), (dict(seed=-2), "seed must be an integer >= 0")]:
        with pytest.raises(ControllerError, match=msg):
            Exploration(**bad).check()
