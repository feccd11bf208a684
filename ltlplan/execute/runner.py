"""The run: plan, execute the stages one after the other, monitor, hold (see :mod:`ltlplan.execute`).

:class:`Runner` holds one mission's run; :func:`ltlplan.pipeline.run` composes it with loading
and the output folder.  :func:`preflight` makes every check of a run without simulating.
"""

from __future__ import annotations

import dataclasses
import logging
import math
import time
from typing import TYPE_CHECKING, Any, Callable

import numpy as np

from ..control import TrackingProblem
from ..errors import ControllerDivergedError, ControllerError, LtlplanError
from ..logic.printing import formula_text
from ..logic.syntax import TRUE
from ..planning.planner import Stage, plan
from ..systems.dynamics import Reference
from .controllers import (build_controller, can_deploy_warm_start, hold_prediction, input_bound,
                          warm_compatible, warm_weights)
from .diagnostics import critic_history, fmt_letter, fmt_vec, holding_hint, stage_name, unreached_modes
from .monitor import PredicateMonitor
from ..results.records import (AutomatonStep, MissionResult, Progress, Replan, Segment,
                               Violation, verdict_line)
from .signals import acknowledge, deferred, raise_pending, stopped_by
from ..results.stats import segment_stats, stage_epsilon

if TYPE_CHECKING:
    from ..automata.automaton import Automaton

_log = logging.getLogger("ltlplan.execute")
_control_log = logging.getLogger("ltlplan.control")

__all__ = ["Runner", "preflight", "MAX_REPLANS"]

#: replanning more often than this stops the mission (not satisfied): the plan keeps failing
MAX_REPLANS = 20


# ---------------------------------------------------------------------------------------------
# hooks (tests replace these with small fakes)
# ---------------------------------------------------------------------------------------------


def _plan(mission, **kwargs):
    return plan(mission, **kwargs)


def _tracking_problem(system, reference, safe_set, tolerance=None):
    return TrackingProblem(system, reference, safe_set, tolerance)


def _stage_tolerance(stage, mission) -> float | None:
    """The stage's goal ``eps`` (the trigger's practical floor is a fraction of it), or None."""
    try:
        eps = stage_epsilon(stage, mission)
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


class Runner:
    """One mission's run: the automata's states, the segments so far, the plan and its replans.

    :meth:`first_plan` plans from the mission's start, :meth:`execute` runs that plan's stages
    and the hold phase; :meth:`result` and :meth:`interrupted` make the
    :class:`~ltlplan.execute.MissionResult` (:func:`ltlplan.pipeline.run` composes them).
    """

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
        self.budget_message: str | None = None  # a stop by a budget (from the segment's monitor)
        self.accepted = False
        self.plan = None
        #: (k, N) of the stage being run: the k-th stage, of N run and planned so far
        self.stage_of: tuple[int, int] | None = None
        self.warnings: list[str] = []
        self.input_bound: float | None = None
        self.t = 0.0
        self.x = np.array(mission.initial_state, dtype=float)
        self._current: PredicateMonitor | None = None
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
            cause.append(f"letter {fmt_letter(letter)}")
        what = ("the safe part was violated (bad prefix)" if which == "safe"
                else "the co-safe part can no longer be satisfied (rejecting sink)")
        msg = (f"{' and '.join(cause)} at t = {t:.3f} s, x = {fmt_vec(x)}: {what}; "
               f"{which} automaton {src} -> {dst}")
        self.violation = Violation(t=t, x=tuple(float(v) for v in x), letter=letter, automaton=which,
                                   source=src, target=dst, became_true=became_true,
                                   became_false=became_false, guard=guard, message=msg)

    def obstacle_violation(self, t: float, x: np.ndarray, obstacle: str, depth: float) -> None:
        """Record that the position entered a workspace obstacle (inflated by the clearance)."""
        ws = self.mission.workspace
        clearance = f" (inflated by the clearance {ws.clearance:g})" if ws.clearance > 0 else ""
        msg = (f"safety violation at t = {t:.3f} s, x = {fmt_vec(x)}: the position entered the "
               f"workspace obstacle `{obstacle}`{clearance}, {depth:.3g} deep; the plan's safe "
               f"sets exclude it, so the controller left its stage's safe set")
        letter = self.letter or frozenset()
        self.violation = Violation(t=float(t), x=tuple(float(v) for v in x), letter=letter,
                                   automaton="workspace", source=self.qs, target=self.qs,
                                   became_true=(), became_false=(), guard=None, message=msg)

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
                f"{phase} {index} stopped at t = {t:.3f} s, x = {fmt_vec(x)}: the state reached "
                f"{face}, a bound the planner made (not a region of the mission: no predicate "
                "became false, the safe part held), and the controller did not keep it inside "
                f"(the barrier coordinates blow up there{used})")
            return "stage-face"
        letter = self.letter or frozenset()
        new_letter = letter - {pred} if pred is not None else letter
        target = self._step_safe(self.qs, new_letter) if pred is not None else self.qs
        what = (f"{pred} became false" if pred is not None
                else f"the state reached the bound '{name}'")
        msg = (f"safety violation at t = {t:.3f} s, x = {fmt_vec(x)}: {what}; the state reached "
               f"{face}: the controller did not keep it inside (the barrier coordinates blow up "
               f"there{used})")
        self.violation = Violation(t=t, x=x, letter=new_letter, automaton="safe", source=self.qs,
                                   target=target, became_true=(),
                                   became_false=(pred,) if pred is not None else (), guard=None,
                                   message=msg)
        return "violation"

    # -------------------------------------------------------------- progress
    def report_progress(self, mon: PredicateMonitor, t: float, phase: str | None = None, *,
                        events: int | None = None, outcome: str | None = None) -> None:
        if self.progress is None:
            return
        try:
            self.progress(Progress(segment=mon.segment, phase=phase or mon.phase, stage=mon.stage,
                                   t=t, t_segment=t - mon.t0, duration=mon.duration,
                                   checks=mon.checks, letter=self.letter or frozenset(),
                                   cosafe_state=self.q, safe_state=self.qs,
                                   events=mon.events if events is None else events,
                                   outcome=outcome, segment_phase=mon.phase,
                                   stage_of=self.stage_of if mon.phase == "stage" else None))
        except Exception:  # noqa: BLE001 - a broken progress display must not end the mission
            self.progress = None

    # -------------------------------------------------------------- planning
    def first_plan(self):
        """The plan from the mission's start (``t = 0``, the initial state); the run's plan."""
        self.t = 0.0
        return self.make_plan(first=True)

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
        mon = PredicateMonitor(self, index, phase, stage, t0, duration)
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
                                     stopped_by(exc)[0], learning,
                                     partial=getattr(exc, "partial", None))
            raise
        except ControllerError as exc:
            if not self.segments:  # nothing ran yet: bad settings or a bad first sub-problem
                raise
            self._finish_segment(index, phase, stage, t0, duration, mon, None, "error", learning)
            raise _Stop("controller-error", f"the controller refused {phase} {index} at "
                                            f"t = {t0:.3f} s: {exc}") from exc
        if mon.budget_message is not None:
            self.budget_message = mon.budget_message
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
        overshoots the switching surface at every sample (docs/theory/holds.md "Events that
        chatter")."""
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
             "(docs/theory/holds.md, \"Events that chatter\")")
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
            critic, critic_t = critic_history(ch, t)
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

    # -------------------------------------------------------------- the stages, the hold
    def execute(self, plan, wall0: float) -> MissionResult:
        """Run the stages of ``plan`` (:meth:`first_plan`), replanning on unplanned edges, then the
        hold phase; the result (a stop of the mission is a result too)."""
        mission, sim = self.mission, self.sim
        t_start = 0.0
        self.cosafe, self.safe = plan.cosafe, plan.safe
        self.q = plan.cosafe.initial
        self.qs = plan.safe.initial if plan.safe is not None else None
        probe = build_controller(mission)
        self.input_bound = input_bound(probe)
        for w in unreached_modes(mission, plan.stages):
            self.warn(w)
        try:
            # the first letter, at t0 (the plan starts before it is read)
            stages = list(plan.stages)
            outcome = self.read(self.t, self.x, mission.letter(self.t, self.x), 0,
                                  stages[0] if stages else None, "stage", initial=True)
            if outcome == "violation":
                raise self.violation_stop()
            if outcome == "reached":  # the first planned edge is taken at once
                stages.pop(0)
            last_seg: Segment | None = None
            last_ctrl = None
            k_stage = 0
            expected = stages[0].source if stages else None
            while not self.accepted:
                raise_pending()
                if not stages or stages[0].source != self.q or (
                        self.safe is not None and getattr(stages[0], "safe_source", self.qs) != self.qs):
                    if not self.segments and not self.replans:
                        reason = (f"the initial letter {fmt_letter(self.letter)} at t = {self.t:.3f} s "
                                  f"moved the co-safe automaton to {self.q}")
                    else:
                        reason = (f"unplanned edge to co-safe state {self.q} "
                                  f"(letter {fmt_letter(self.letter)}; the plan expected {expected})")
                    new = self.make_plan(first=False, reason=reason, expected=expected)
                    stages = list(new.stages)
                    if not stages or stages[0].source != self.q:
                        raise _Stop("no-plan", f"the planner gave no stage from co-safe state {self.q}")
                stage = stages.pop(0)
                k_stage += 1
                self.stage_of = (k_stage, k_stage + len(stages))
                used = self.t - t_start
                remaining = sim.total_time - used
                if remaining <= 1e-12:
                    raise _Stop("timeout", f"the mission's total time of {sim.total_time:g} s ran out "
                                           f"before stage {stage_name(stage)}")
                duration = min(sim.stage_time, remaining)
                ctrl = build_controller(mission)
                warm = warm_weights(last_seg.result, ctrl) if (
                    sim.warm_start and last_seg is not None and warm_compatible(last_seg, stage)) else None
                seg = self.run_segment(stage, "stage", duration, ctrl, learning=True, warm=warm)
                last_seg, last_ctrl = seg, ctrl
                expected = stage.target
                if seg.outcome == "violation":
                    raise self.violation_stop()
                self._check_budget_outcome(seg, f"stage {seg.index} ({stage_name(stage)})")
                if seg.outcome == "timeout":
                    eps = seg.stats.get("epsilon")
                    err = seg.stats.get("final_goal_distance")
                    if err is None:
                        err = seg.stats.get("final_tracking_error")
                    more = ""
                    if err is not None:
                        more = f"; final distance to the goal {err:.3g}" + (f" (eps = {eps:g})" if eps else "")
                    more += holding_hint(self.mission.system, self.input_bound, stage, seg.t_final)
                    limit = ("its stage time" if duration >= sim.stage_time
                             else "the mission's total time")
                    raise _Stop("timeout", f"stage {seg.index} ({stage_name(stage)}) did not reach "
                                           f"its goal within {duration:g} s ({limit}){more}")
                # reached / accepted / unplanned: continue the loop (it replans when needed)
            # hold phase: always (also when the co-safe part was accepted by the first letter,
            # then from the state reached, on a constant reference there)
            if sim.hold_time > 0:
                hold_stage = last_seg.stage if last_seg is not None else self._hold_stage(plan)
                ctrl = last_ctrl
                learning = deploy_warm = False
                if ctrl is None:
                    # no stage ran (the first letter accepted): deploy the LQR warm start where the
                    # controller can (the model-based hold needs a deployed run), else learn
                    ctrl = build_controller(mission)
                    deploy_warm = can_deploy_warm_start(ctrl)
                    learning = not deploy_warm
                seg = self.run_segment(hold_stage, "hold", float(sim.hold_time), ctrl,
                                         learning=learning, warm=None, warm_start=deploy_warm,
                                         predict=None if learning or not getattr(ctrl, "hold_predict", False)
                                         else hold_prediction(hold_stage, mission, ctrl))
                if seg.outcome == "violation":
                    raise self.violation_stop()
                self._check_budget_outcome(seg, "the hold phase")
            n_st = sum(1 for s in self.segments if s.phase == "stage")
            t_acc = next((s.t for s in self.steps if s.kind == "accept"), self.t)
            detail = (f"co-safe part accepted at t = {t_acc:.3f} s after {n_st} stage(s)"
                      f"{self._replans_text()}")
            t_sim = self.simulated_time()
            hold = f" (including a hold of {sim.hold_time:g} s after acceptance)" if sim.hold_time > 0 else ""
            if self.safe is not None:
                detail += (f"; the safe part held over the {t_sim:.3f} s simulated "
                           f"(t = {t_start:.3f} to {t_start + t_sim:.3f} s){hold}")
            elif hold:
                detail += f"; kept running for a hold of {sim.hold_time:g} s ({t_sim:.3f} s simulated)"
            return self.result(wall0, satisfied=True, complete=True, reason="satisfied", detail=detail)
        except _Stop as stop:
            return self.result(wall0, satisfied=False, complete=True, reason=stop.reason,
                           detail=stop.detail)

    def _check_budget_outcome(self, seg, what: str) -> None:
        """A segment stopped by a budget ends the run (exit 1) with the budget and what to change;
        one stopped on a face of a bound the planner made ends it too (``stage-face``)."""
        if seg.outcome == "stage-face":
            raise _Stop("stage-face", getattr(self, "face_message", None) or
                        f"{what} stopped on a face of its safe set")
        if seg.outcome not in ("step-budget", "wall-time"):
            return
        detail = getattr(self, "budget_message", None) or seg.outcome
        raise _Stop(seg.outcome, f"{what} stopped at t = {seg.t_final:.3f} s: {detail}")

    def simulated_time(self) -> float:
        """Simulated time covered by the segments (the time the safe part was checked over)."""
        return float(sum(seg.t_final - seg.t0 for seg in self.segments))

    def _hold_stage(self, plan):
        """The stage held when no stage ran: a constant reference at the current state, inside the
        regions of the plan's hold letter that contain it (the safe part's regions)."""
        mission, x = self.mission, self.x.copy()
        letter = self.letter or frozenset()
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
            stay = self.cosafe.guard(self.q, self.q) if self.cosafe is not None else TRUE
        except Exception:  # noqa: BLE001 - an automaton without that edge
            stay = TRUE
        return Stage(index=0, source=self.q, target=self.q, safe_source=self.qs,
                     safe_target=self.qs, letter=letter, goal=None, trajectory=None,
                     reference=Reference.constant(x, name="hold at the state reached"),
                     safe_set=safe_set, inside=inside if safe_set is not None else (), avoid=(),
                     stay_guard=stay, guard=stay, weight=0.0, steps=(), switch_time=float(self.t))

    def _replans_text(self) -> str:
        k = len(self.replans)
        return "" if k == 0 else f" ({k} replan{'s' if k > 1 else ''})"

    def result(self, wall0: float, *, satisfied: bool, complete: bool, reason: str,
               detail: str) -> MissionResult:
        """The mission's result so far, ending with ``detail`` (a stop of the mission or its end)."""
        return MissionResult(
            mission=self.mission, plan=self.plan, segments=tuple(self.segments),
            steps=tuple(self.steps), replans=tuple(self.replans), violation=self.violation,
            satisfied=satisfied, accepted=self.accepted,
            verdict=verdict_line(satisfied, detail, complete=complete), complete=complete,
            reason=reason, input_bound=self.input_bound, wall_time=time.monotonic() - wall0,
            warnings=tuple(self.warnings), cosafe=self.cosafe, safe=self.safe)

    def interrupted(self, exc: BaseException, wall0: float) -> MissionResult:
        """The partial result of a run stopped by ``exc`` (Ctrl-C or a terminating signal)."""
        reason, what = stopped_by(exc)
        t = self.t
        if self._current is not None and self._current.samples_t:
            t = max(t, self._current.samples_t[-1])
        return self.result(wall0, satisfied=False, complete=False, reason=reason,
                           detail=f"{what} at t = {t:.3f} s")


def _restrict(letter: frozenset[str], automaton) -> frozenset[str]:
    atoms = getattr(automaton, "atoms", None)
    if not atoms:
        return letter
    return frozenset(letter & set(atoms))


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
    ctrl = build_controller(mission)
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
