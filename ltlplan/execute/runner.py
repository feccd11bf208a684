"""The run: plan, execute the stages one after the other, monitor, hold (see :mod:`ltlplan.execute`)."""

from __future__ import annotations

import dataclasses
import logging
import math
import time
from typing import TYPE_CHECKING, Any, Callable, Mapping

import numpy as np

from ..budget import BudgetExceeded, wall_clock
from ..errors import ControllerDivergedError, ControllerError, LtlplanError
from .monitor import _Monitor
from .overrides import apply_overrides
from .results import (AutomatonStep, MissionInterrupted, MissionResult, Progress, Replan, Segment,
                      Violation, verdict_line)
from .signals import Terminated, acknowledge, deferred, handle_signals, raise_pending
from .stats import _stage_goal, segment_stats

if TYPE_CHECKING:
    from ..automata.automaton import Automaton

_log = logging.getLogger("ltlplan.execute")
_control_log = logging.getLogger("ltlplan.control")

__all__ = ["run", "MAX_REPLANS"]

#: replanning more often than this stops the mission (not satisfied): the plan keeps failing
MAX_REPLANS = 20


# ---------------------------------------------------------------------------------------------
# hooks (tests replace these with small fakes)
# ---------------------------------------------------------------------------------------------
def _plan(mission, **kwargs):
    from ..planning.planner import plan

    return plan(mission, **kwargs)


def _tracking_problem(system, reference, safe_set, tolerance=None):
    from ..control import TrackingProblem

    return TrackingProblem(system, reference, safe_set, tolerance)


def _stage_tolerance(stage, mission) -> float | None:
    """The stage's goal ``eps`` (the trigger's practical floor is a fraction of it), or None."""
    from .stats import _stage_epsilon

    try:
        eps = _stage_epsilon(stage, mission)
    except (AttributeError, KeyError, TypeError, ValueError):
        return None
    return eps if eps is not None and math.isfinite(eps) and eps > 0 else None


# ---------------------------------------------------------------------------------------------
# the run
# ---------------------------------------------------------------------------------------------
class _Stop(Exception):
    """Internal: the mission ends (reason, detail)."""

    def __init__(self, reason: str, detail: str) -> None:
        super().__init__(detail)
        self.reason = reason
        self.detail = detail



class _Runner:
    def __init__(self, mission, progress: Callable[[Progress], None] | None) -> None:
        self.mission = mission
        self.sim = mission.simulation
        self.progress = progress
        self.cosafe: Automaton | None = None
        self.safe: Automaton | None = None
        self.q: Any = None
        self.qs: Any = None
        self.letter: frozenset[str] | None = None
        self.steps: list[AutomatonStep] = []
        self.segments: list[Segment] = []
        self.replans: list[Replan] = []
        self.violation: Violation | None = None
        self.face_message: str | None = None  # a stop on a bound the planner made
        self.accepted = False
        self.plan = None
        self.warnings: list[str] = []
        self.input_bound: float | None = None
        self.t = 0.0
        self.x = np.array(mission.initial_state, dtype=float)
        self._current: _Monitor | None = None
        self._current_ctrl = None

    def violation_stop(self) -> _Stop:
        """The end of the run after a violation outcome, with the violation's message."""
        if self.violation is None:  # pragma: no cover - read() records the violation first
            raise RuntimeError("internal: a violation outcome without a recorded violation")
        return _Stop("violation", self.violation.message)

    # -------------------------------------------------------------- automata
    def _step_safe(self, qs, letter):
        if self.safe is None:
            return None
        return self.safe.step(qs, _restrict(letter, self.safe))

    def read(self, t: float, x: np.ndarray, letter: frozenset[str], segment: int, stage,
             phase: str, *, initial: bool = False) -> str | None:
        """Step both automata on ``letter``; return the segment's outcome if it must stop."""
        prev_letter = self.letter if self.letter is not None else frozenset()
        q, qs = self.q, self.qs
        cosafe = self.cosafe
        if cosafe is None:  # pragma: no cover - _execute sets the automata first
            raise RuntimeError("internal: a letter was read before the plan set the automata")
        q2 = cosafe.step(q, _restrict(letter, cosafe))
        qs2 = self._step_safe(qs, letter)
        self.letter = letter
        self.q, self.qs = q2, qs2
        outcome: str | None = None
        if self.safe is not None and qs2 in self.safe.accepting:
            kind, outcome = "violation", "violation"
            self._violation(t, x, letter, prev_letter, "safe", qs, qs2, self.safe)
        elif q2 in cosafe.accepting:
            kind = "stay" if q2 == q else "accept"
            if not self.accepted:
                self.accepted = True
                outcome = "accepted"
        elif cosafe.is_sink(q2):
            kind, outcome = "violation", "violation"
            self._violation(t, x, letter, prev_letter, "cosafe", q, q2, cosafe)
        elif q2 == q:
            kind = "stay"
        elif stage is not None and q2 == stage.target:
            # a workspace move is complete at its waypoint (the monitor checks it), so that the
            # next stage starts strictly inside its safe set
            kind = "planned"
            outcome = None if getattr(stage, "arrival_radius", None) is not None else "reached"
        else:
            kind, outcome = "unplanned", "unplanned"
        if initial:
            kind = "initial" if kind in ("stay", "unplanned") else kind
        self.steps.append(AutomatonStep(
            t=t, x=tuple(float(v) for v in x), letter=letter, cosafe=(q, q2),
            safe=(qs, qs2) if self.safe is not None else None, kind=kind, segment=segment))
        if initial and outcome == "unplanned":
            outcome = None
        return outcome

    def _violation(self, t, x, letter, prev, which, src, dst, automaton) -> None:
        became_true = tuple(sorted(letter - prev))
        became_false = tuple(sorted(prev - letter))
        guard = None
        for meth in ("label", "guard"):
            try:
                g = getattr(automaton, meth)(src, dst)
                if g is not None and not isinstance(g, str):
                    from ..report.files import formula_text

                    g = formula_text(g)
                guard = g
                break
            except Exception:  # noqa: BLE001 - a guard we cannot print is not an error
                continue
        cause = []
        if became_true:
            cause.append(f"{', '.join(became_true)} became true")
        if became_false:
            cause.append(f"{', '.join(became_false)} became false")
        if not cause:
            cause.append(f"letter {_fmt_letter(letter)}")
        what = ("the safe part was violated (bad prefix)" if which == "safe"
                else "the co-safe part can no longer be satisfied (rejecting sink)")
        msg = (f"{' and '.join(cause)} at t = {t:.3f} s, x = {_fmt_vec(x)}: {what}; "
               f"{which} automaton {src} -> {dst}")
        self.violation = Violation(t=t, x=tuple(float(v) for v in x), letter=letter, automaton=which,
                                   source=src, target=dst, became_true=became_true,
                                   became_false=became_false, guard=guard, message=msg)

    def _face_violation(self, result, stage, index: int, phase: str) -> str:
        """The controller stopped on a face of the stage's safe set.

        When the face is a row of a region of the mission (an inside predicate kept during the
        stage), record which predicate became false, when and where, as a violation of the safe
        part and return ``"violation"``.  When it is a row the planner made (a workspace cell or
        corridor edge, a ``free_state_bound`` row), no predicate of the mission became false:
        record the stop in ``self.face_message`` and return ``"stage-face"``."""
        info = getattr(result, "safety_violation", None) or {}
        t = float(info.get("time", getattr(result, "t_final", self.t)))
        x = tuple(float(v) for v in info.get("state", getattr(result, "x_final", self.x)))
        row = info.get("row")
        side = info.get("side", "")
        safe_names = list(getattr(getattr(stage, "safe_set", None), "names", None) or ())
        name = info.get("name") or (safe_names[row] if row is not None and row < len(safe_names)
                                    else None)
        pred = None
        mission_row = True
        if row is not None:
            inside = sorted(getattr(stage, "inside", ()) or ())
            if name is not None and safe_names:
                # the row's name says whose it is: a region's rows keep the region's names
                # (`box.x1`); the planner's own rows are `cell edge i`, `free bound on x`
                mission_row = False
                for p in inside:
                    try:
                        names = self.mission.regions[self.mission.predicates[p].region].names
                    except (KeyError, AttributeError):
                        continue
                    if name in tuple(names or ()):
                        pred, mission_row = p, True
                        break
            else:
                off = 0  # no names: the planner stacks the inside predicates' regions in order
                for p in inside:
                    try:
                        k = int(self.mission.regions[self.mission.predicates[p].region].k)
                    except (KeyError, AttributeError):
                        break
                    if row < off + k:
                        pred = p
                        break
                    off += k
        if name is None:
            name = f"row {row + 1}" if row is not None else "a face"
        umax, lam = getattr(result, "max_abs_u", None), self.input_bound
        used = ""
        if umax is not None and lam is not None and np.isfinite(umax):
            used = f"; the largest |u| in this {phase} was {float(umax):.3g}, input_bound {lam:g}"
        row_txt = f"row {row + 1} ({name})" if row is not None else str(name)
        face = f"the {side + ' ' if side else ''}face {row_txt} of the safe set of {phase} {index}"
        if not mission_row:
            self.face_message = (
                f"{phase} {index} stopped at t = {t:.3f} s, x = {_fmt_vec(x)}: the state reached "
                f"{face}, a bound the planner made (not a region of the mission: no predicate "
                "became false, the safe part held), and the controller did not keep it inside "
                f"(the barrier coordinates blow up there{used})")
            return "stage-face"
        letter = self.letter or frozenset()
        new_letter = letter - {pred} if pred is not None else letter
        target = self._step_safe(self.qs, new_letter) if pred is not None else self.qs
        what = (f"{pred} became false" if pred is not None
                else f"the state reached the bound '{name}'")
        msg = (f"safety violation at t = {t:.3f} s, x = {_fmt_vec(x)}: {what}; the state reached "
               f"{face}: the controller did not keep it inside (the barrier coordinates blow up "
               f"there{used})")
        self.violation = Violation(t=t, x=x, letter=new_letter, automaton="safe", source=self.qs,
                                   target=target, became_true=(),
                                   became_false=(pred,) if pred is not None else (), guard=None,
                                   message=msg)
        return "violation"

    # -------------------------------------------------------------- progress
    def report_progress(self, mon: _Monitor, t: float, phase: str | None = None, *,
                        events: int | None = None, outcome: str | None = None) -> None:
        if self.progress is None:
            return
        try:
            self.progress(Progress(segment=mon.segment, phase=phase or mon.phase, stage=mon.stage,
                                   t=t, t_segment=t - mon.t0, duration=mon.duration,
                                   checks=mon.checks, letter=self.letter or frozenset(),
                                   cosafe_state=self.q, safe_state=self.qs,
                                   events=mon.events if events is None else events,
                                   outcome=outcome, segment_phase=mon.phase))
        except Exception:  # noqa: BLE001 - a broken progress display must not end the mission
            self.progress = None

    # -------------------------------------------------------------- planning
    def make_plan(self, *, first: bool, reason: str = "", expected=None):
        kw: dict[str, Any] = {}
        if not first:
            kw = {"start": (self.q, self.qs), "x0": self.x.copy(), "t0": self.t,
                  "letter": self.letter}
        try:
            p = _plan(self.mission, **kw)
        except LtlplanError as exc:
            if first:
                raise
            raise _Stop("no-plan", f"replanning from co-safe state {self.q} at t = {self.t:.3f} s "
                                   f"failed ({reason}): {exc}") from exc
        for w in getattr(p, "warnings", ()) or ():
            self.warn(str(w))
        if first:
            self.plan = p
        else:
            if len(self.replans) >= MAX_REPLANS:
                raise _Stop("too-many-replans",
                            f"replanned {len(self.replans)} times; last at t = {self.t:.3f} s from "
                            f"{self.q} ({reason})")
            self.replans.append(Replan(t=self.t, x=tuple(float(v) for v in self.x),
                                       cosafe_state=self.q, safe_state=self.qs, reason=reason,
                                       expected=expected, plan=p))
        return p

    # -------------------------------------------------------------- segments
    def run_segment(self, stage, phase: str, duration: float, ctrl, *, learning: bool,
                    warm: tuple[np.ndarray, np.ndarray] | None, predict=None,
                    warm_start: bool = False):
        index = len(self.segments) + 1
        t0 = self.t
        mon = _Monitor(self, index, phase, stage, t0, duration)
        self._current, self._current_ctrl = mon, ctrl
        result = None
        outcome = "interrupted"
        try:
            problem = _tracking_problem(self.mission.system, stage.reference, stage.safe_set,
                                        _stage_tolerance(stage, self.mission))
            mon(t0, self.x)  # the start of a segment is checked too (same letter: no step)
            if learning:
                kwargs: dict[str, Any] = {"monitor": mon}
                if warm is not None:
                    kwargs["initial_weights"] = warm
                result = ctrl.learn(problem, self.x.copy(), duration, t0=t0, **kwargs)
            else:
                kw: dict[str, Any] = {"predict": predict} if predict is not None else {}
                if warm_start:
                    kw["warm_start"] = True
                result = ctrl.run(problem, self.x.copy(), duration, t0=t0, monitor=mon, **kw)
        except ControllerDivergedError as exc:
            outcome = "diverged"
            # the controller's record up to the divergence (inputs, events) when it gives one
            self._finish_segment(index, phase, stage, t0, duration, mon, None, outcome, learning,
                                 partial=getattr(exc, "partial", None))
            where = f" at t = {exc.time:.3f} s" if exc.time is not None else ""
            raise _Stop("diverged", f"the controller diverged in stage {index}{where}: {exc}") from exc
        except KeyboardInterrupt as exc:
            acknowledge()
            with deferred(reraise=False):
                self._finish_segment(index, phase, stage, t0, duration, mon, None,
                                     _stopped_by(exc)[0], learning,
                                     partial=getattr(exc, "partial", None))
            raise
        except ControllerError as exc:
            if not self.segments:  # nothing ran yet: bad settings or a bad first sub-problem
                raise
            self._finish_segment(index, phase, stage, t0, duration, mon, None, "error", learning)
            raise _Stop("controller-error", f"the controller refused {phase} {index} at "
                                            f"t = {t0:.3f} s: {exc}") from exc
        if mon.outcome is not None:
            outcome = mon.outcome
        elif getattr(result, "stop_reason", "duration") in ("safety", "wall"):
            # the state reached a face of the safe set: a safety violation (a region of the
            # mission) or a stop on a bound the planner made, never a quiet stop
            outcome = self._face_violation(result, stage, index, phase)
        else:
            outcome = "held" if phase == "hold" else "timeout"
        seg = self._finish_segment(index, phase, stage, t0, duration, mon, result, outcome, learning)
        self._chatter_warning(seg, index, phase)
        self._current = None
        self.report_progress(mon, seg.t_final, "done", events=seg.stats.get("events"),
                             outcome=outcome)
        return seg

    def _chatter_warning(self, seg, index: int, phase: str) -> None:
        """Warn where a segment's held input chattered: at least 20 events, on at least half of
        the solver steps, with the input at its bound.  That is a policy that is nearly
        bang-bang (a gain far above ``input_bound`` over the tolerance), whose held input
        overshoots the switching surface at every sample (README "Events that chatter")."""
        st = seg.stats
        ev, steps, umax = st.get("events"), st.get("solver_steps"), st.get("max_abs_u")
        lam = self.input_bound
        if not (ev and steps and umax is not None and lam is not None and np.isfinite(lam)):
            return
        if ev < 20 or ev < 0.5 * steps or umax < 0.99 * lam:
            return
        mean = st.get("mean_inter_event_time")
        apart = f" ({1e3 * mean:.3g} ms apart on average)" if mean else ""
        w = (f"{phase} {index}: {ev} of its {steps} solver steps are events{apart} and the input "
             f"reaches its bound {lam:g}: the held input chatters, the policy is nearly bang-bang "
             "(its gain is high for this safe set: Q weighs the barrier coordinates, which "
             "stretch as the set shrinks); lower controller.params.Q or raise input_bound "
             "(README, \"Events that chatter\")")
        self.warn(w)

    def warn(self, w: str) -> None:
        """Record a warning of the run once (``report.json``, the log)."""
        if w not in self.warnings:
            self.warnings.append(w)
            _log.warning("%s", w)

    def _finish_segment(self, index, phase, stage, t0, duration, mon, result, outcome, learning,
                        partial=None):
        n, m = len(self.x), self.mission.system.m
        if result is None and partial is not None and len(partial.get("t", ())):
            # a diverged run: what the controller recorded before it stopped (inputs, events)
            t = np.asarray(partial["t"], float).reshape(-1)
            x = np.asarray(partial["x"], float).reshape(len(t), -1)
            z = np.asarray(partial["z"], float).reshape(len(t), -1)
            u = np.asarray(partial["u"], float).reshape(len(t), -1)
            ev = np.asarray(partial.get("event_times", ()), float).reshape(-1)
            err = np.linalg.norm(x - z, axis=1)
            critic, critic_t, labels = None, None, ()
            t_final, x_final = float(t[-1]), x[-1]
        elif result is not None:
            t = np.asarray(result.t, float).reshape(-1)
            x = np.asarray(result.x, float).reshape(len(t), -1)
            z_given = getattr(result, "z", None)  # optional for third-party controllers
            z = (np.asarray(z_given, float).reshape(len(t), -1) if z_given is not None
                 else np.atleast_2d(stage.reference.sample(t)).reshape(len(t), -1)
                 if stage is not None and len(t) else np.full_like(x, np.nan))
            u = np.asarray(result.u, float).reshape(len(t), -1)
            ev = np.asarray(getattr(result, "event_times", ()), float).reshape(-1)
            err_given = getattr(result, "tracking_error", None)
            err = (np.asarray(err_given, float).reshape(-1) if err_given is not None
                   else np.linalg.norm(x - z, axis=1))
            ch = getattr(result, "critic_history", None)
            critic, critic_t = _history(ch, t)
            labels = tuple(getattr(result, "basis_labels", ()) or ())
            t_final = float(getattr(result, "t_final", t[-1] if len(t) else t0))
            x_final = np.asarray(getattr(result, "x_final", x[-1] if len(t) else self.x), float)
        else:
            t = np.array(mon.samples_t, float)
            x = np.array(mon.samples_x, float).reshape(len(t), n)
            z = (np.atleast_2d(stage.reference.sample(t)).reshape(len(t), -1) if len(t)
                 else np.zeros((0, n)))
            u = np.full((len(t), m), np.nan)
            ev = np.zeros(0)
            err = np.linalg.norm(x - z, axis=1) if len(t) else np.zeros(0)
            critic, critic_t, labels = None, None, ()
            t_final = float(t[-1]) if len(t) else t0
            x_final = x[-1] if len(t) else self.x
        if mon.cut is not None and len(t) and mon.cut[0] < t[-1]:
            # a violation inside the last solver step: the trace ends there (the input held
            # since the last sample; the state from the step's dense output)
            tc, xc = mon.cut
            keep = t < tc
            zc = np.atleast_2d(stage.reference.sample(np.array([tc]))).reshape(1, -1) \
                if stage is not None else x[-1:]
            t = np.append(t[keep], tc)
            x = np.vstack([x[keep], xc[None, :]])
            z = np.vstack([z[keep], zc.reshape(1, -1)[:, :z.shape[1]]])
            u = np.vstack([u[keep], u[keep][-1:] if keep.any() else np.full((1, u.shape[1]), np.nan)])
            err = np.append(err[keep], float(np.linalg.norm(xc - z[-1])))
            ev = ev[ev <= tc]
            if critic is not None and critic_t is not None and len(critic_t) == len(keep):
                critic, critic_t = critic[keep], critic_t[keep]
            t_final, x_final = float(tc), xc
        seg = Segment(index=index, phase=phase, stage=stage, t0=t0, t_final=t_final,
                      duration_limit=duration, outcome=outcome, t=t, x=x, z=z, u=u, event_times=ev,
                      tracking_error=err, critic_history=critic, critic_t=critic_t,
                      basis_labels=labels, result=result, stats={}, learning=learning)
        stats = segment_stats(seg, self.mission)
        stats["monitor"] = {"dense_steps": mon.dense_steps, "chord_steps": mon.chord_steps,
                            "uncertified_time": mon.uncertified}
        seg = dataclasses.replace(seg, stats=stats)
        self.segments.append(seg)
        for note in getattr(result, "notes", ()) or ():
            _control_log.info("segment %d (%s): %s", index, phase, note)
        self.t, self.x = t_final, np.array(x_final, float).reshape(-1)
        return seg


def _history(ch, t: np.ndarray):
    """critic_history as (times (K,), weights (K, N)) whatever form the controller gives."""
    if ch is None:
        return None, None
    if isinstance(ch, tuple) and len(ch) == 2:
        ht, hw = np.asarray(ch[0], float).reshape(-1), np.asarray(ch[1], float)
        return hw.reshape(len(ht), -1), ht
    hw = np.asarray(ch, float)
    if hw.ndim == 1:
        hw = hw[:, None]
    if hw.shape[0] == len(t):
        return hw, t
    if hw.ndim == 2 and hw.shape[1] == len(t):
        return hw.T, t
    return hw, None


def _restrict(letter: frozenset[str], automaton) -> frozenset[str]:
    atoms = getattr(automaton, "atoms", None)
    if not atoms:
        return letter
    return frozenset(letter & set(atoms))


def _fmt_vec(x) -> str:
    return "[" + ", ".join(f"{float(v):.4g}" for v in np.asarray(x).reshape(-1)) + "]"


def _fmt_letter(letter) -> str:
    return "{" + ", ".join(sorted(letter)) + "}"




def _warm_weights(result, ctrl) -> tuple[np.ndarray, np.ndarray] | None:
    """``(critic_weights, actor_weights)`` of the previous stage as a warm start."""
    if result is None:
        return None
    wc = getattr(result, "critic_weights", None)
    wa = getattr(result, "actor_weights", None)
    if wc is None or wa is None:
        return None
    return np.array(wc, float), np.array(wa, float)


def _same_safe_set(a, b) -> bool:
    """Whether two safety sets define the same barrier transformation: both None, or polytopes
    with equal ``A``, ``lower`` and ``upper`` (relative tolerance 1e-12)."""
    if a is None or b is None:
        return a is None and b is None
    A1, A2 = np.asarray(a.A, float), np.asarray(b.A, float)
    if A1.shape != A2.shape:
        return False
    scale = max(1.0, float(np.max(np.abs(A1))), float(np.max(np.abs(a.upper))),
                float(np.max(np.abs(a.lower))))
    tol = 1e-12 * scale
    return bool(np.allclose(A1, A2, rtol=0, atol=tol)
                and np.allclose(a.lower, b.lower, rtol=0, atol=tol)
                and np.allclose(a.upper, b.upper, rtol=0, atol=tol))


def _warm_compatible(prev_seg: Segment | None, stage) -> bool:
    """Whether the previous segment's learned weights may start ``stage`` (``warm_start``).

    The critic and the actor are functions of ``X = [e_s; z_s]`` in the barrier coordinates
    ``s = b(A x + r)`` of the stage's safety set, so weights learned under one barrier mean
    something else under another, even with the same number of rows (the cells of a workspace:
    same row count, other bounds).  They are reused only when the safety sets are equal (same
    ``A``, ``lower``, ``upper``, hence the same ``r``, ``c``, ``C``); the plant, the cost and
    the bases come from the same mission and controller settings.  The reference may differ:
    its point ``z_s`` is an argument of the learned functions, which is what the paper's
    example relies on (a circle, then a point, in one box).  Otherwise the stage starts from
    the controller's own initialisation (the LQR warm start by default)."""
    if prev_seg is None or prev_seg.result is None or prev_seg.stage is None:
        return False
    return _same_safe_set(getattr(prev_seg.stage, "safe_set", None),
                          getattr(stage, "safe_set", None))


def _build_controller(mission):
    """``mission.controller.build()`` with the simulation's settings filled in.

    The run's seed (``simulation.seed``) goes to the controller through the seed protocol
    (:func:`ltlplan.control.base.seeded_params`); ``rtol``, ``atol`` and ``max_step`` are
    passed to a controller that takes a parameter of that name, unless the mission's controller
    parameters set it already.
    """
    import inspect

    from ..control import get, seeded_params

    spec, sim = mission.controller, mission.simulation
    cls = get(spec.name)
    try:
        accepted = {p.name for p in inspect.signature(cls).parameters.values()
                    if p.kind in (inspect.Parameter.KEYWORD_ONLY, inspect.Parameter.POSITIONAL_OR_KEYWORD)}
    except (TypeError, ValueError):
        accepted = set()
    params = seeded_params(cls, spec.params, getattr(sim, "seed", None))
    for name in ("rtol", "atol", "max_step"):
        value = getattr(sim, name, None)
        if name in accepted and name not in params and value is not None:
            params[name] = value
    if params == dict(spec.params):
        return spec.build()
    return dataclasses.replace(spec, params=params).build()


def _input_bound(ctrl) -> float | None:
    for name in ("input_bound", "lambda_", "lam", "u_max"):
        v = getattr(ctrl, name, None)
        if isinstance(v, (int, float)) and v is not None:
            return float(v) if math.isfinite(float(v)) else None
    return None


def run(mission, *, seed: int | None = None, progress: Callable[[Progress], None] | None = None,
        overrides: Mapping[str, Any] | None = None, out_dir=None, plots: bool = True) -> MissionResult:
    """Run a mission end to end: plan, execute the stages, monitor, hold.

    Parameters
    ----------
    mission : Mission or str or path
        A mission, or the path of a mission file (loaded with :func:`ltlplan.load_mission`).
    seed : int, optional
        The run's seed, as ``--seed``: replaces ``simulation.seed`` and every ``seed`` among the
        controller's parameters (see :func:`apply_overrides`).  The seed seeds everything random
        in the run; the same seed gives the same run bit for bit.  With ``simulation.seed: null``
        a fresh seed is drawn and recorded (``report.json``, settings.simulation.seed).
    progress : callable, optional
        Called with a :class:`Progress` about ten times a second of wall time while a
        controller runs, and at the start and end of each segment.
    overrides : mapping, optional
        Settings to replace (see :func:`apply_overrides`), e.g.
        ``{"simulation.stage_time": 20, "controller.params.rtol": 1e-4}``.
    out_dir : str or path, optional
        When given, the outputs (report.json, trace.csv, plots...) are written there, also on
        Ctrl-C (see :func:`ltlplan.report.write_outputs`).
    plots : bool
        Draw the PNG plots when writing outputs.

    Returns
    -------
    MissionResult

    Raises
    ------
    MissionInterrupted
        On Ctrl-C (a ``KeyboardInterrupt``); ``.result`` is the partial result (``complete`` is
        False), already written to ``out_dir`` if one was given.
    NoAcceptingPathError, MissionError, ControllerError
        Bad input, before anything runs.

    Examples
    --------
    >>> import ltlplan
    >>> result = ltlplan.run("missions/paper_example.yaml")  # doctest: +SKIP
    >>> result.satisfied, result.verdict  # doctest: +SKIP
    (True, 'SATISFIED: ...')
    """
    if progress is not None and not callable(progress):
        raise TypeError(f"progress must be a callable (or None), got {type(progress).__name__}")
    if not hasattr(mission, "specification"):
        import os

        if not isinstance(mission, (str, os.PathLike)):
            raise TypeError(f"run expects a Mission or the path of a mission file, got {type(mission).__name__}")
        from ..mission.loader import load_mission

        mission = load_mission(mission)
    mission = apply_overrides(mission, overrides, seed=seed)
    if getattr(mission.simulation, "seed", 0) is None:  # null: fresh entropy, kept in report.json
        import secrets

        mission = dataclasses.replace(mission, simulation=dataclasses.replace(
            mission.simulation, seed=secrets.randbits(31)))
    with handle_signals():
        return _run(mission, progress, out_dir, plots)


def _run(mission, progress, out_dir, plots: bool) -> MissionResult:
    wall0 = time.monotonic()
    writer = None
    if out_dir is not None:
        from ..report import OutputWriter

        writer = OutputWriter(out_dir, inputs=getattr(mission, "input_files", None)
                              or [getattr(mission, "path", None)])
        try:
            with deferred():
                writer.start(mission)
        except BaseException:
            writer.release()
            raise
    try:
        return _run_and_write(mission, progress, writer, plots, wall0)
    finally:
        if writer is not None:
            writer.release()


def _stopped_by(exc: BaseException) -> tuple[str, str]:
    """(reason, what) for an interruption: Ctrl-C or a terminating signal."""
    if isinstance(exc, Terminated):
        import signal as _signal

        try:
            name = _signal.Signals(exc.signum).name
        except ValueError:
            name = f"signal {exc.signum}"
        return "terminated", f"terminated by {name}"
    return "interrupted", "stopped by the user (Ctrl-C)"


def _run_and_write(mission, progress, writer, plots: bool, wall0: float) -> MissionResult:
    runner = _Runner(mission, progress)
    try:
        with wall_clock(getattr(mission.simulation, "wall_time", None)):
            result = _execute(runner, wall0)
    except BudgetExceeded as exc:  # outside a segment (planning, a reference's integration)
        result = _result(runner, wall0, satisfied=False, complete=True, reason=exc.reason,
                         detail=str(exc))
    except LtlplanError as exc:  # bad input found once work started: say so in the folder too
        if writer is not None:
            with deferred(reraise=False):
                _fail_quietly(writer, mission, f"{type(exc).__name__}: {exc}", "error",
                              exit_code=int(getattr(exc, "exit_code", 2)))
        raise
    except Exception as exc:  # an internal error (the CLI says "this is a bug"): the folder says so too
        if writer is not None:
            with deferred(reraise=False):
                _fail_quietly(writer, mission, f"internal error: {type(exc).__name__}: {exc}",
                              "internal-error", exit_code=3)
        raise
    except KeyboardInterrupt as exc:
        acknowledge()
        with deferred(reraise=False):
            reason, what = _stopped_by(exc)
            t = runner.t
            if runner._current is not None and runner._current.samples_t:
                t = max(t, runner._current.samples_t[-1])
            result = _result(runner, wall0, satisfied=False, complete=False, reason=reason,
                             detail=f"{what} at t = {t:.3f} s")
            if writer is not None:
                writer.write(result, plots=False)
        raise MissionInterrupted(result) from None
    if writer is not None:
        try:
            writer.write(result, plots=plots)
        except OSError as exc:  # full disk, folder removed or made read-only meanwhile
            with deferred(reraise=False):
                _fail_quietly(writer, mission, f"the outputs could not be written: {exc}",
                              "output-error", exit_code=2)
            raise
        except KeyboardInterrupt as exc:
            with deferred(reraise=False):
                reason, what = _stopped_by(exc)
                result = dataclasses.replace(
                    result, complete=False, reason=reason,
                    verdict=verdict_line(False, f"{what} while writing the outputs "
                                                f"(the run itself had ended: {result.verdict})",
                                         complete=False))
                writer.write(result, plots=False)
            raise MissionInterrupted(result) from None
    return result


def preflight(mission):
    """Every check :func:`run` makes before it simulates, without simulating; returns the plan.

    The plan (the planner refuses references that leave the safety set or are not finite, and
    missions with no accepting path), the controller built with the simulation's settings and
    its parameter checks, and the first stage's sub-problem from the initial state (``x0`` inside
    the safety set, the reference finite over the stage).  ``ltlplan check`` runs it, so that a
    mission it calls valid is not refused by ``run`` as bad input.

    Raises
    ------
    LtlplanError
        What ``run`` would raise as bad input (exit 2).
    """
    plan = _plan(mission)
    ctrl = _build_controller(mission)
    check = getattr(ctrl, "check_params", None)
    if callable(check):
        check()
    stages = list(getattr(plan, "stages", ()) or ())
    if stages:
        stage = stages[0]
        sim = mission.simulation
        problem = _tracking_problem(mission.system, stage.reference, stage.safe_set)
        validate = getattr(problem, "validate", None)
        if callable(validate):
            validate(np.array(mission.initial_state, dtype=float), 0.0,
                     float(min(sim.stage_time, sim.total_time)))
    return plan


def _fail_quietly(writer, mission, message: str, reason: str, *, exit_code: int | None = None) -> None:
    """Finalise report.json as failed; a folder that cannot be written any more is left as is."""
    try:
        writer.fail(mission, message, reason=reason, exit_code=exit_code)
    except Exception:  # noqa: BLE001 - the original error is the one to report
        pass


def _unreached_modes(mission, stages) -> list[str]:
    """Warnings for stages whose target (a constant reference) the input cannot stabilise to
    first order: a mode of the linearisation ``(A, B)`` at ``z`` and its least-squares holding
    input ``u0 = -g(z)^+ f(z)`` (:meth:`ControlAffine.linearize`) with ``Re(lambda) >= 0`` that
    ``B = g(z)`` does not reach (the PBH test, rank ``[A - lambda I, B] < n``).
    A typo in ``system.g`` (an input that acts on nothing) otherwise shows only as a stage that
    times out; a nonholonomic plant (a unicycle) is flagged too, and rightly: the LQR warm start
    cannot stabilise such a target either, whatever a nonlinear controller could do."""
    sysm = mission.system
    out: list[str] = []
    seen: set[bytes] = set()
    for st in stages:
        ref = getattr(st, "reference", None)
        if ref is None or not ref.is_linear or np.any(ref.H):
            continue
        z = np.asarray(ref.z0, dtype=float)
        if z.tobytes() in seen:
            continue
        seen.add(z.tobytes())
        n = z.size
        try:
            with np.errstate(all="ignore"):
                gz = np.asarray(sysm.g(z), dtype=float).reshape(n, -1)
                A, B = sysm.linearize(z, -np.linalg.pinv(gz) @ sysm.f(z))
        except Exception:  # noqa: BLE001 - a model that cannot be evaluated is reported elsewhere
            continue
        if not (np.all(np.isfinite(A)) and np.all(np.isfinite(B))):
            continue
        scale = max(1.0, float(np.abs(A).max()), float(np.abs(B).max()))
        bad = []
        for lam in np.linalg.eigvals(A):
            if lam.real < -1e-9 * scale:
                continue
            M = np.hstack([A - lam * np.eye(n), B])
            if np.linalg.matrix_rank(M, tol=1e-7 * scale) < n:
                bad.append(lam)
        if bad:
            lams = ", ".join(f"{v.real:.3g}" + (f"{v.imag:+.3g}j" if abs(v.imag) > 1e-12 else "")
                             for v in sorted(set(np.round(bad, 9)), key=lambda c: (c.real, c.imag)))
            name = getattr(st, "trajectory", None) or getattr(st, "goal", None) or "the target"
            why = "g(z) = 0: the input acts on nothing there" if not np.any(B) else \
                "the input does not reach them"
            out.append(f"stage {st.index} ({name} at {_fmt_vec(z)}): the linearisation there has "
                       f"modes the input cannot stabilise (eigenvalue(s) {lams} of df/dx with "
                       f"rank [A - lambda I, g(z)] < {n}; {why}); the LQR warm start cannot hold "
                       "this target; check system.g (and system.f) if that is not intended")
    return out


def _execute(runner: _Runner, wall0: float) -> MissionResult:
    mission, sim = runner.mission, runner.sim
    t_start = 0.0
    runner.t = t_start
    plan = runner.make_plan(first=True)
    runner.cosafe, runner.safe = plan.cosafe, plan.safe
    runner.q = plan.cosafe.initial
    runner.qs = plan.safe.initial if plan.safe is not None else None
    probe = _build_controller(mission)
    runner.input_bound = _input_bound(probe)
    for w in _unreached_modes(mission, plan.stages):
        runner.warn(w)
    try:
        # the first letter, at t0 (the plan starts before it is read)
        stages = list(plan.stages)
        outcome = runner.read(runner.t, runner.x, mission.letter(runner.t, runner.x), 0,
                              stages[0] if stages else None, "stage", initial=True)
        if outcome == "violation":
            raise runner.violation_stop()
        if outcome == "reached":  # the first planned edge is taken at once
            stages.pop(0)
        last_seg: Segment | None = None
        last_ctrl = None
        expected = stages[0].source if stages else None
        while not runner.accepted:
            raise_pending()
            if not stages or stages[0].source != runner.q or (
                    runner.safe is not None and getattr(stages[0], "safe_source", runner.qs) != runner.qs):
                if not runner.segments and not runner.replans:
                    reason = (f"the initial letter {_fmt_letter(runner.letter)} at t = {runner.t:.3f} s "
                              f"moved the co-safe automaton to {runner.q}")
                else:
                    reason = (f"unplanned edge to co-safe state {runner.q} "
                              f"(letter {_fmt_letter(runner.letter)}; the plan expected {expected})")
                new = runner.make_plan(first=False, reason=reason, expected=expected)
                stages = list(new.stages)
                if not stages or stages[0].source != runner.q:
                    raise _Stop("no-plan", f"the planner gave no stage from co-safe state {runner.q}")
            stage = stages.pop(0)
            used = runner.t - t_start
            remaining = sim.total_time - used
            if remaining <= 1e-12:
                raise _Stop("timeout", f"the mission's total time of {sim.total_time:g} s ran out "
                                       f"before stage {_stage_name(stage)}")
            duration = min(sim.stage_time, remaining)
            ctrl = _build_controller(mission)
            warm = _warm_weights(last_seg.result, ctrl) if (
                sim.warm_start and last_seg is not None and _warm_compatible(last_seg, stage)) else None
            seg = runner.run_segment(stage, "stage", duration, ctrl, learning=True, warm=warm)
            last_seg, last_ctrl = seg, ctrl
            expected = stage.target
            if seg.outcome == "violation":
                raise runner.violation_stop()
            _check_budget_outcome(runner, seg, f"stage {seg.index} ({_stage_name(stage)})")
            if seg.outcome == "timeout":
                eps = seg.stats.get("epsilon")
                err = seg.stats.get("final_goal_distance")
                if err is None:
                    err = seg.stats.get("final_tracking_error")
                more = ""
                if err is not None:
                    more = f"; final distance to the goal {err:.3g}" + (f" (eps = {eps:g})" if eps else "")
                more += _holding_hint(runner, stage, seg.t_final)
                limit = ("its stage time" if duration >= sim.stage_time
                         else "the mission's total time")
                raise _Stop("timeout", f"stage {seg.index} ({_stage_name(stage)}) did not reach "
                                       f"its goal within {duration:g} s ({limit}){more}")
            # reached / accepted / unplanned: continue the loop (it replans when needed)
        # hold phase: always (also when the co-safe part was accepted by the first letter,
        # then from the state reached, on a constant reference there)
        if sim.hold_time > 0:
            hold_stage = last_seg.stage if last_seg is not None else _hold_stage(runner, plan)
            ctrl = last_ctrl
            learning = deploy_warm = False
            if ctrl is None:
                # no stage ran (the first letter accepted): deploy the LQR warm start where the
                # controller can (the model-based hold needs a deployed run), else learn
                ctrl = _build_controller(mission)
                deploy_warm = _can_deploy_warm_start(ctrl)
                learning = not deploy_warm
            seg = runner.run_segment(hold_stage, "hold", float(sim.hold_time), ctrl,
                                     learning=learning, warm=None, warm_start=deploy_warm,
                                     predict=None if learning or not getattr(ctrl, "hold_predict", False)
                                     else _hold_prediction(hold_stage, mission, ctrl))
            if seg.outcome == "violation":
                raise runner.violation_stop()
            _check_budget_outcome(runner, seg, "the hold phase")
        n_st = sum(1 for s in runner.segments if s.phase == "stage")
        t_acc = next((s.t for s in runner.steps if s.kind == "accept"), runner.t)
        detail = (f"co-safe part accepted at t = {t_acc:.3f} s after {n_st} stage(s)"
                  f"{_replans_text(runner)}")
        t_sim = _simulated_time(runner)
        hold = f" (including a hold of {sim.hold_time:g} s after acceptance)" if sim.hold_time > 0 else ""
        if runner.safe is not None:
            detail += (f"; the safe part held over the {t_sim:.3f} s simulated "
                       f"(t = {t_start:.3f} to {t_start + t_sim:.3f} s){hold}")
        elif hold:
            detail += f"; kept running for a hold of {sim.hold_time:g} s ({t_sim:.3f} s simulated)"
        return _result(runner, wall0, satisfied=True, complete=True, reason="satisfied", detail=detail)
    except _Stop as stop:
        return _result(runner, wall0, satisfied=False, complete=True, reason=stop.reason,
                       detail=stop.detail)


def _check_budget_outcome(runner, seg, what: str) -> None:
    """A segment stopped by a budget ends the run (exit 1) with the budget and what to change;
    one stopped on a face of a bound the planner made ends it too (``stage-face``)."""
    if seg.outcome == "stage-face":
        raise _Stop("stage-face", getattr(runner, "face_message", None) or
                    f"{what} stopped on a face of its safe set")
    if seg.outcome not in ("step-budget", "wall-time"):
        return
    detail = getattr(runner, "budget_message", None) or seg.outcome
    raise _Stop(seg.outcome, f"{what} stopped at t = {seg.t_final:.3f} s: {detail}")


def _holding_hint(runner, stage, t: float) -> str:
    """Why a stage may never reach its goal: holding the reference needs an input beyond the
    controller's bound (``|u_d,j| >= lambda`` with ``u_d = g(z)^+ (h(z) - f(z))`` exact at the
    reference, ``z`` at ``t``); ``""`` when it does not, or when that cannot be said."""
    lam = runner.input_bound
    ref = getattr(stage, "reference", None)
    if lam is None or ref is None or not hasattr(ref, "sample") or not hasattr(ref, "h"):
        return ""
    try:
        from ..control.feedforward import steady_input

        system = runner.mission.system
        z = np.asarray(ref.sample(np.array([float(t)])), dtype=float).reshape(-1)[:system.n]
        ud, res = steady_input(system, ref.h, z)
        ud, res = np.asarray(ud, float).reshape(-1), np.asarray(res, float).reshape(-1)
    except Exception:  # noqa: BLE001 - a hint only: never turn a verdict into an error
        return ""
    if ud.size == 0 or not np.all(np.isfinite(ud)) or not np.all(np.isfinite(res)):
        return ""
    scale = 1.0 + float(np.max(np.abs(z))) if z.size else 1.0
    if float(np.max(np.abs(res))) > 1e-6 * scale:
        return ""  # not exactly holdable anyway: the bound is not the reason to name
    j = int(np.argmax(np.abs(ud)))
    if abs(float(ud[j])) < float(lam):
        return ""
    names = getattr(system, "input_names", None) or [f"u{i}" for i in range(ud.size)]
    return (f"; holding the reference needs {names[j]} = {float(ud[j]):.4g}, beyond the input "
            f"bound {float(lam):g} (|u| < input_bound): raise controller.params.input_bound or "
            "move the goal")


def _simulated_time(runner) -> float:
    """Simulated time covered by the segments (the time the safe part was checked over)."""
    return float(sum(seg.t_final - seg.t0 for seg in runner.segments))


def _run_takes(ctrl, name: str) -> bool:
    """Whether the controller's ``run`` has the keyword ``name`` (third-party controllers may not)."""
    import inspect

    try:
        return name in inspect.signature(ctrl.run).parameters
    except (TypeError, ValueError):
        return False


def _can_deploy_warm_start(ctrl) -> bool:
    """Whether ``ctrl.run(..., warm_start=True)`` deploys a warm start without learning (the
    barrier actor-critic with ``init: lqr``)."""
    return _run_takes(ctrl, "warm_start") and getattr(ctrl, "init", None) == "lqr"


def _hold_prediction(stage, mission, ctrl):
    """The set the hold phase keeps the state in, for the controller's model-based hold
    (:class:`~ltlplan.control.PredictedHold`): the goal's tolerance on the states its tracking
    predicate names, or the goal's region (the safe set always; the controller adds it); None
    for a controller whose ``run`` has no ``predict`` option."""
    from ..control import PredictedHold
    from .stats import goal_predicate

    if not _run_takes(ctrl, "predict"):
        return None
    n = mission.system.n
    p = goal_predicate(stage, mission)
    if p is not None:
        eps = float(p.epsilon)
        if math.isfinite(eps) and eps > 0:
            return PredictedHold(tolerance=eps, states=tuple(int(i) for i in p.states))
    goal = getattr(stage, "goal", None)
    pred = mission.predicates.get(goal) if isinstance(goal, str) else None
    if pred is not None and getattr(pred, "kind", None) == "inside":
        region = mission.regions.get(pred.region)
        if region is not None and getattr(region, "n", None) == n:
            return PredictedHold(region=region)
    return PredictedHold()


def _hold_stage(runner, plan):
    """The stage held when no stage ran: a constant reference at the current state, inside the
    regions of the plan's hold letter that contain it (the safe part's regions)."""
    from ..planning.planner import Stage
    from ..systems.dynamics import Reference
    from ..errors import ControllerError

    mission, x = runner.mission, runner.x.copy()
    letter = runner.letter or frozenset()
    wanted = getattr(plan, "hold_letter", None) or letter
    inside = tuple(sorted(nm for nm in wanted if nm in letter
                          and getattr(mission.predicates.get(nm), "kind", None) == "inside"))
    safe_set = None
    if inside:
        try:
            polys = [mission.regions[mission.predicates[nm].region] for nm in inside]
            P = polys[0]
            for other in polys[1:]:
                P = P.intersect(other)
            if not P.is_full_rank:
                P = P.with_bounds_for_free_states(mission.simulation.free_state_bound,
                                                  state_names=mission.state_names)
            safe_set = P if P.contains(x, strict=True) else None
        except (ControllerError, AttributeError, TypeError, KeyError):
            safe_set = None
    try:
        stay = runner.cosafe.guard(runner.q, runner.q)
    except Exception:  # noqa: BLE001 - an automaton without that edge
        from ..logic.syntax import TRUE as stay
    return Stage(index=0, source=runner.q, target=runner.q, safe_source=runner.qs,
                 safe_target=runner.qs, letter=letter, goal=None, trajectory=None,
                 reference=Reference.constant(x, name="hold at the state reached"),
                 safe_set=safe_set, inside=inside if safe_set is not None else (), avoid=(),
                 stay_guard=stay, guard=stay, weight=0.0, steps=(), switch_time=float(runner.t))


def _replans_text(runner) -> str:
    k = len(runner.replans)
    return "" if k == 0 else f" ({k} replan{'s' if k > 1 else ''})"


def _stage_name(stage) -> str:
    goal = _stage_goal(stage)
    g = f", goal {goal}" if goal is not None else ""
    return f"{stage.source} -> {stage.target}{g}"


def _result(runner: _Runner, wall0: float, *, satisfied: bool, complete: bool, reason: str,
            detail: str) -> MissionResult:
    return MissionResult(
        mission=runner.mission, plan=runner.plan, segments=tuple(runner.segments),
        steps=tuple(runner.steps), replans=tuple(runner.replans), violation=runner.violation,
        satisfied=satisfied, accepted=runner.accepted,
        verdict=verdict_line(satisfied, detail, complete=complete), complete=complete,
        reason=reason, input_bound=runner.input_bound, wall_time=time.monotonic() - wall0,
        warnings=tuple(runner.warnings), cosafe=runner.cosafe, safe=runner.safe)

