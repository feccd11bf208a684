"""Property: the verdict agrees with an independent dense re-simulation of the recorded run.

Random missions: a random linear plant ``x' = A x + b u``, a goal to track, and a thin band
(width 0.002 to 0.02, across ``x1`` or ``x2``) across the way, forbidden by ``G (safe_box & !obs)``.
Each run's ``trace.csv`` data (states and held inputs at every sample) is re-simulated with
scipy's ``solve_ivp`` from every recorded state over the interval to the next sample, on a fine
grid, with the plant written here in numpy (not the mission's compiled expressions).  Then:

* a run whose re-simulation enters the band (or leaves the box) is reported as a violation;
* no satisfied run does either;
* a reported violation is real: the re-simulated state at its time is the reported state;
* ``|u| <= lambda`` and at most ``total_time + hold_time`` is simulated.

The inputs are held between samples because exploration is off and the inputs are event-sampled
(held between events; every event is a sample).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, event, given, settings
from hypothesis import strategies as st
from scipy.integrate import solve_ivp

import ltlplan
from ltlplan.errors import LtlplanError
from tiers import examples

MISSION = """\
name: prop
system:
  states: [x1, x2]
  inputs: [u]
  f: ["{a11}*x1 + {a12}*x2", "{a21}*x1 + {a22}*x2"]
  g: [["{b1}"], ["{b2}"]]
initial_state: [{x01}, {x02}]
trajectories:
  z1: {{type: constant, point: [{z1}, {z2}]}}
regions:
  box: {{type: box, bounds: {{x1: [-3, 3], x2: [-3, 3]}}}}
  band: {{type: box, bounds: {{x{axis}: [{lo}, {hi}]}}}}
predicates:
  p: {{track: z1, epsilon: 0.25}}
  safe_box: {{inside: box}}
  obs: {{inside: band}}
specification:
  cosafe: F p
  safe: G (safe_box & !obs)
controller:
  name: barrier-actor-critic
  params: {{Q: 100, exploration: null}}
simulation: {{stage_time: 3, total_time: 3, hold_time: 0.5, horizon: 5, seed: 0}}
"""

coef = st.floats(-1.0, 1.0).map(lambda v: round(v, 2))
pos = st.floats(-1.2, 1.2).map(lambda v: round(v, 2))


@st.composite
def missions(draw):
    A = [[draw(coef), draw(coef)], [draw(coef), draw(coef)]]
    b = [draw(st.floats(-1.5, 1.5).map(lambda v: round(v, 2))) for _ in range(2)]
    assume(math.hypot(*b) >= 0.5)
    x0 = [draw(pos), draw(pos)]
    z = [draw(pos), draw(pos)]
    assume(math.dist(x0, z) >= 0.8)
    # across one axis (a band over one state is monitored, not planned around: a region over
    # both position states kept false by G !obs would become an obstacle of the workspace)
    axis = draw(st.sampled_from([1, 2]))
    n = [1.0, 0.0] if axis == 1 else [0.0, 1.0]
    width = draw(st.floats(0.002, 0.02))
    # through a point on the line from the start to the goal
    w = draw(st.floats(0.2, 1.5))  # mostly across the way, sometimes not (satisfied runs)
    mid = [x0[0] + w * (z[0] - x0[0]), x0[1] + w * (z[1] - x0[1])]
    c = n[0] * mid[0] + n[1] * mid[1]
    lo, hi = round(c - width / 2, 5), round(c + width / 2, 5)
    assume(not (lo <= n[0] * x0[0] + n[1] * x0[1] <= hi))
    return dict(A=np.array(A), b=np.array(b), n=np.array(n), lo=lo, hi=hi, text=MISSION.format(
        a11=A[0][0], a12=A[0][1], a21=A[1][0], a22=A[1][1], b1=b[0], b2=b[1], x01=x0[0],
        x02=x0[1], z1=z[0], z2=z[1], axis=axis, lo=lo, hi=hi))


def resimulate(A, b, t, x, u, seg, points: int = 24):
    """Fine-grid states ``(K, 2)`` (with times) of the recorded run, interval by interval."""
    T, X = [], []
    for i in range(len(t) - 1):
        if seg[i] != seg[i + 1] or not t[i + 1] > t[i]:
            continue  # a segment boundary (the sample appears twice)
        ui = float(u[i, 0])
        sol = solve_ivp(lambda _t, y: A @ y + b * ui, (t[i], t[i + 1]), x[i], method="DOP853",
                        rtol=1e-10, atol=1e-12, dense_output=True)
        ts = np.linspace(t[i], t[i + 1], points)
        T.append(ts)
        X.append(sol.sol(ts).T)
    if not T:
        return np.zeros(0), np.zeros((0, 2))
    return np.concatenate(T), np.concatenate(X)


@pytest.mark.slow
@settings(max_examples=examples(10), deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@given(missions())
def test_verdict_agrees_with_dense_resimulation(tmp_path_factory, m):
    path = tmp_path_factory.mktemp("prop") / "m.yaml"
    path.write_text(m["text"], encoding="utf-8")
    try:
        res = ltlplan.run(str(path))
    except LtlplanError:  # refused by the planner (e.g. the goal in the band): no run to check
        assume(False)
        return
    tr = res.trace()
    t, x, u, seg = tr["t"], tr["x"], tr["u"], tr["segment"]
    assume(len(t) > 1 and np.all(np.isfinite(u)))
    T, X = resimulate(m["A"], m["b"], t, x, u, seg)
    q = X @ m["n"]
    in_band = np.minimum(q - m["lo"], m["hi"] - q)  # >= 0 inside
    out_box = 3.0 - np.abs(X).max(axis=1)          # < 0 outside
    entered = bool(np.any(in_band > 1e-7)) or bool(np.any(out_box < -1e-7))
    qs = x[:-1] @ m["n"]  # the solver's samples (the last row is the violation, when one)
    jumped = not np.any((qs >= m["lo"]) & (qs <= m["hi"]))
    event(f"{res.reason}" + (" (the solver's samples jump over the band)"
                             if res.reason == "violation" and jumped else ""))
    if entered:
        assert not res.satisfied and res.violation is not None, (
            f"re-simulation enters the band at t = {T[np.argmax(in_band > 1e-7)]:.6f} s, "
            f"but the verdict is {res.verdict}")
    if res.satisfied:
        assert not entered
    if res.violation is not None and res.violation.automaton == "safe":
        tv = res.violation.t
        i = int(np.argmin(np.abs(T - tv)))
        # the reported state is where the independent simulation is at that time
        assert np.linalg.norm(X[i] - np.array(res.violation.x)) < 2e-3 + 2.0 * abs(T[i] - tv)
        assert res.segments[-1].t_final == pytest.approx(tv)
        # and it is on the band's boundary: entered just then, not before (entered is False)
        assert abs(in_band[i]) < 2e-3 + 2.0 * abs(T[i] - tv) or out_box[i] < 2e-3
    if res.input_bound is not None:
        assert np.abs(u).max() <= res.input_bound
    sim = res.mission.simulation
    assert t[-1] - t[0] <= sim.total_time + sim.hold_time + 1e-9
