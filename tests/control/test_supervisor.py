"""The Simplex supervisor (ltlplan.control.supervisor) as a part: the certificate by hand, the
switch's hysteresis and margins, the performance check and its cache, the deployment decision;
a fake critic engine (no ODE is integrated)."""

import math
from types import SimpleNamespace

import numpy as np
import pytest

from ltlplan.control.state import Held
from ltlplan.control.supervisor import SimplexSupervisor


class FakeEngine:
    """Bellman residuals ``d = om @ th_c + r`` with ``om = rel r`` (3 points; ``th_c = [1]``):
    ``d = (1 + rel) r``; the rollout costs are given."""

    def __init__(self, rel=0.0, r=(1.0, 2.0, 3.0), Ja=(1.0, 1.0), Jb=(2.0, 2.0)):
        self.rel, self.r, self.Ja, self.Jb, self.rollouts = rel, np.array(r), np.array(Ja), np.array(Jb), 0

    def points(self, X):
        return np.zeros((self.r.size, X.size))

    def evaluate(self, Xp, th_u, th_c=None, policy="actor"):
        om = self.rel * self.r[:, None]
        return om, self.r, None, None

    def rollout_cost(self, Xp, weights, horizon):
        self.rollouts += 1
        return self.Ja, self.Jb


def _sup(eng, horizon=0.0, mode="backup", s=0.0):
    held = Held.initial(np.zeros(1), 1, 1, lam=3.0, t0=0.0, th_backup=np.ones(1))
    held.mode = mode
    return SimplexSupervisor(eng, np.ones(1), held, certify_tol=0.1, horizon=horizon, s_back=3.0,
                             identity=False, sbar_max=lambda y: s), held


def test_certificate_by_hand():
    # d = rel r + r = (1 + rel) r with th_c = [1]: rel RMS = |1 + rel|, max d / r = 1 + rel
    sup, _ = _sup(FakeEngine(rel=-0.95))
    rel_a, rel_g, dec = sup.certificate(np.zeros(2), np.zeros(1), np.ones(1))
    assert rel_a == pytest.approx(0.05) and rel_g == pytest.approx(0.05) and dec == pytest.approx(0.05)
    zero = FakeEngine(r=(0.0, 0.0, 0.0))
    assert _sup(zero)[0].certificate(np.zeros(2), np.zeros(1), np.ones(1)) == (math.inf,) * 3


@pytest.mark.parametrize("rel, mode, after", [
    (-0.95, "backup", "learned"),   # rel RMS 0.05 <= 0.1, dec 0.05 <= 0.5: switch on
    (-0.85, "backup", "backup"),    # 0.15 > 0.1: not certified to switch on
    (-0.85, "learned", "learned"),  # 0.15 <= 2 * 0.1: certified to stay on
    (-0.75, "learned", "backup"),   # 0.25 > 0.2: hand back
])
def test_switch_hysteresis(rel, mode, after):
    sup, held = _sup(FakeEngine(rel=rel), mode=mode)
    sup.switch(1.0, np.zeros(2), np.zeros(2), np.zeros(1), np.ones(1))
    assert held.mode == after
    assert len(sup.log) == (mode != after)
    if sup.log:
        assert sup.log[0][:2] == (1.0, after) and "relative Bellman RMS" in sup.log[0][2]


def test_near_a_face_and_non_finite_weights_hand_back():
    sup, held = _sup(FakeEngine(rel=-1.0), mode="learned", s=3.0)
    sup.switch(0.0, np.zeros(2), np.zeros(2), np.zeros(1), np.ones(1))
    assert held.mode == "backup" and sup.log[-1][2].endswith("|s| >= 3")
    sup, held = _sup(FakeEngine(rel=-1.0), mode="learned")
    sup.switch(0.0, np.zeros(2), np.zeros(2), np.array([math.nan]), np.ones(1))
    assert held.mode == "backup" and sup.log[-1][2] == "non-finite weights"


@pytest.mark.parametrize("Ja, keep, ok", [
    ((0.998, 0.998), False, True),    # 0.1 % cheaper in total: switch on
    ((0.9995, 0.9995), False, False),  # not by 0.1 %
    ((1.0015, 1.0015), True, True),   # within 0.2 %: stay on
    ((1.003, 1.003), True, False),
])
def test_performance_check_margins(Ja, keep, ok):
    sup, _ = _sup(FakeEngine(Ja=Ja, Jb=(1.0, 1.0)), horizon=3.0)
    assert sup.cheaper(0.0, np.zeros(2), np.zeros(1), keep)[0] is ok


def test_performance_check_is_cached_for_half_a_second_per_mode():
    eng = FakeEngine(Ja=(0.5, 0.5), Jb=(1.0, 1.0))
    sup, _ = _sup(eng, horizon=3.0)
    assert sup.cheaper(0.0, np.zeros(2), np.zeros(1), False)[0]
    assert sup.cheaper(0.4, np.zeros(2), np.zeros(1), True)[0]   # a pass to switch on serves to stay on
    assert eng.rollouts == 1 and sup.n_checks == 1
    sup.cheaper(0.6, np.zeros(2), np.zeros(1), True)
    assert eng.rollouts == 2
    nan = FakeEngine(Jb=(math.inf, 1.0))
    assert _sup(nan, horizon=3.0)[0].cheaper(0.0, np.zeros(2), np.zeros(1), True) == (True, "backup's cost not finite")


def test_switch_on_needs_the_performance_check_too():
    sup, held = _sup(FakeEngine(rel=-1.0, Ja=(2.0, 2.0), Jb=(1.0, 1.0)), horizon=3.0)
    sup.switch(0.0, np.zeros(2), np.zeros(2), np.zeros(1), np.ones(1))
    assert held.mode == "backup" and not sup.log      # certified but dearer than the backup


def test_deploy_decision():
    sup, _ = _sup(FakeEngine(rel=-0.5, Ja=(0.5, 0.5), Jb=(1.0, 1.0)), horizon=3.0)
    calls = []
    y = np.zeros(3)
    dep, note = sup.deploy(5.0, y, lambda: calls.append(1) or np.zeros(2), np.zeros(1), np.ones(1), False)
    assert dep == "learned" and note.startswith("simplex: deployed after the run: the learned actor (max delta/r 0.5")
    dep, note = sup.deploy(5.0, y, lambda: calls.append(1) or np.zeros(2), np.zeros(1), np.ones(1), True)
    assert dep == "backup" and "safety stop" in note and calls == [1]   # not evaluated after a safety stop
    sup2, _ = _sup(FakeEngine(rel=0.5), horizon=0.0)
    assert sup2.deploy(0.0, y, lambda: np.zeros(2), np.zeros(1), np.ones(1), False)[0] == "backup"  # dec 1.5


def test_held_mode_namespace_is_enough():
    """The supervisor needs only ``held.mode`` of the held state."""
    held = SimpleNamespace(mode="backup")
    sup = SimplexSupervisor(FakeEngine(rel=-1.0), np.ones(1), held, certify_tol=0.1, horizon=0.0,
                            s_back=3.0, identity=True, sbar_max=None)
    sup.switch(0.0, None, np.zeros(2), np.zeros(1), np.ones(1))
    assert held.mode == "learned"
