"""Run a mission: plan, then execute stage after stage while the automata read the observed letters.

:func:`run` is the main job of ltlplan (``ltlplan MISSION.yaml``).  It

1. plans a path through the co-safe automaton (:func:`ltlplan.plan`);
2. executes the stages one after the other from the current state, each with a fresh
   controller of the mission's registered type (``mission.controller.build()``) that learns
   and tracks the stage's reference inside the stage's safety set;
3. monitors the run: the trajectory is sampled into letters and both automata (co-safe and
   safe) are stepped on them; it reacts to what they do (see *Monitoring* below);
4. after the co-safe automaton accepts, keeps the last stage's policy running (deployed, no
   more learning) for ``simulation.hold_time`` to show that the safe part still holds.

Sampling rule
-------------
The first letter is read at the mission's start ``t0`` (so a predicate true at the initial state
counts).  After that, a new letter is read whenever the truth values of the predicates change;
they are checked after every accepted solver step of the controller and at every event time (the
controller calls the monitor there).  A predicate that becomes true and false again between two
checks is not seen; tighten ``max_step`` of the controller if that matters.  Formulas with ``X``
therefore mean "at the next change of the letter", not "at the next time step".

Monitoring
----------
On each new letter both automata take one step:

* the **safe automaton** (bad prefixes) reaching an accepting state is a *violation*: stop;
* the **co-safe automaton** (good prefixes) staying in its state: continue;
  taking the planned edge of the stage: the stage is done, the next one starts from here;
  reaching an accepting state (planned or not): the co-safe part is satisfied, go to the hold
  phase; reaching a non-accepting sink (the rejecting sink): *violation*: stop;
  any other edge (*unplanned*): plan again from the state reached (``plan(mission,
  start=(q, q_safe), x0=x, t0=t)``) and continue with the new stages.

A stage's avoid predicates (``Stage.avoid``) are monitored through the automata: an avoid
predicate becoming true is exactly what the automata see as a violation or an unplanned edge.

A stage that does not reach its edge within ``simulation.stage_time`` (or before the mission's
``simulation.total_time`` runs out) times out: the mission stops, not satisfied.

Continuity and hold
-------------------
Each stage starts from the state and time where the previous one stopped.  With
``simulation.warm_start`` the previous stage's learned ``(critic, actor)`` weights are passed as
``initial_weights`` when the stages' safety sets have the same number of rows (so the critic
bases have the same size); otherwise the controller initialises itself.  ``simulation.seed``,
``rtol``, ``atol`` and ``max_step`` are passed to a controller that takes parameters of those
names, unless the mission's controller parameters set them.  The hold phase deploys the last
stage's learned policy (``ctrl.run``: no learning, no exploration) on that stage's reference
and safety set; if the co-safe part was already accepted by the first letter (no stage ran),
a fresh controller learns during the hold instead.  The hold is not counted against
``total_time``.

Examples
--------
>>> from ltlplan.execute import MissionResult, verdict_line
>>> verdict_line(True, "co-safe part accepted at t = 3.0 s")
'SATISFIED: co-safe part accepted at t = 3.0 s'
"""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass, field
from typing import Any, Callable, Mapping, Sequence

import numpy as np

from .errors import (ControllerDivergedError, ControllerError, LtlplanError, MissionError,
                     NoAcceptingPathError)

__all__ = [
    "run", "MissionResult", "Segment", "AutomatonStep", "Replan", "Violation", "Progress",
    "MissionInterrupted", "apply_overrides", "verdict_line", "MAX_REPLANS",
]

#: replanning more often than this stops the mission (not satisfied): the plan keeps failing
MAX_REPLANS = 20


# ---------------------------------------------------------------------------------------------
# value types
# ---------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class AutomatonStep:
    """One letter read by the automata.

    Attributes
    ----------
    t : float
        Time the letter was read [s].
    x : tuple of float
        The state then.
    letter : frozenset of str
        True predicates.
    cosafe : tuple
        ``(from, to)`` states of the co-safe automaton.
    safe : tuple or None
        ``(from, to)`` states of the safe automaton, or None without a safe part.
    kind : str
        ``"initial"`` (the letter at ``t0``), ``"stay"`` (co-safe self-loop), ``"planned"`` (the
        stage's edge), ``"accept"`` (co-safe accepting state reached), ``"unplanned"``,
        ``"violation"``.
    segment : int
        1-based index of the segment (stage run or hold phase) in which it was read; 0 for the
        initial letter.
    """

    t: float
    x: tuple[float, ...]
    letter: frozenset[str]
    cosafe: tuple[Any, Any]
    safe: tuple[Any, Any] | None
    kind: str
    segment: int


@dataclass(frozen=True)
class Violation:
    """Why and where the specification was violated.

    Attributes
    ----------
    t : float
        Time [s].
    x : tuple of float
        State.
    letter : frozenset of str
        The letter that caused it.
    automaton : str
        ``"cosafe"`` (rejecting sink reached) or ``"safe"`` (bad prefix read).
    source, target : Any
        The automaton's states before and after the letter.
    became_true, became_false : tuple of str
        Predicates whose truth value changed with this letter (the cause).
    guard : str or None
        The guard of the edge taken, when the automaton can print it.
    message : str
        One line for humans.
    """

    t: float
    x: tuple[float, ...]
    letter: frozenset[str]
    automaton: str
    source: Any
    target: Any
    became_true: tuple[str, ...]
    became_false: tuple[str, ...]
    guard: str | None
    message: str


@dataclass(frozen=True)
class Replan:
    """A new plan made during the run.

    Attributes
    ----------
    t : float
        Time [s].
    x : tuple of float
        State from which the new plan starts.
    cosafe_state, safe_state : Any
        Automaton states from which the new plan starts.
    reason : str
        Why (unplanned edge, initial letter, ...).
    expected : Any
        The co-safe state the old plan expected.
    plan : Plan
        The new plan.
    """

    t: float
    x: tuple[float, ...]
    cosafe_state: Any
    safe_state: Any
    reason: str
    expected: Any
    plan: Any


@dataclass(frozen=True)
class Progress:
    """What a ``progress`` callback of :func:`run` receives (throttled, ~10 per second).

    Attributes
    ----------
    segment : int
        1-based segment number.
    phase : str
        ``"stage"``, ``"hold"``, or ``"done"`` (once, when a segment ends).
    stage : Any
        The planned :class:`~ltlplan.planning.planner.Stage` (None in the hold phase).
    t : float
        Simulated mission time [s].
    t_segment : float
        Simulated time since the segment started [s].
    duration : float
        Time limit of the segment [s].
    checks : int
        Monitor calls so far in this segment (one per accepted solver step).
    events : int or None
        Events of the segment so far (counted live when the controller tells its monitor which
        calls are events, as the built-in controllers do; exact in the ``"done"`` report).
    outcome : str or None
        The segment's outcome, in the ``"done"`` report.
    segment_phase : str or None
        ``"stage"`` or ``"hold"``: what the segment is (also in the ``"done"`` report).
    letter : frozenset of str
        Current letter.
    cosafe_state, safe_state : Any
        Current automaton states.
    """

    segment: int
    phase: str
    stage: Any
    t: float
    t_segment: float
    duration: float
    checks: int
    letter: frozenset[str]
    cosafe_state: Any
    safe_state: Any
    events: int | None = None
    outcome: str | None = None
    segment_phase: str | None = None


@dataclass(frozen=True, eq=False)
class Segment:
    """One controller run: a planned stage (``phase="stage"``) or the hold phase.

    Attributes
    ----------
    index : int
        1-based position in the run.
    phase : str
        ``"stage"`` or ``"hold"``.
    stage : Stage or None
        The planned stage (the last stage for the hold phase).
    t0, t_final : float
        Start and end time [s].
    duration_limit : float
        The time it was given [s].
    outcome : str
        ``"reached"`` (planned edge taken), ``"accepted"`` (co-safe accepting state reached),
        ``"unplanned"``, ``"violation"``, ``"timeout"``, ``"diverged"``, ``"interrupted"``,
        ``"held"`` (hold phase completed).
    t, x, z, u : ndarray
        Samples ``(T,)``, ``(T, n)``, ``(T, n)`` (the stage's reference), ``(T, m)``; ``u`` is
        NaN where unknown (an interrupted stage keeps only the monitor's samples).
    event_times : ndarray (E,)
    tracking_error : ndarray (T,)
        ``||x - z||`` as the controller reports it.
    critic_history : ndarray (T, N) or None
    basis_labels : tuple of str
    result : LearningResult or None
        The controller's full result (None when interrupted or diverged).
    stats : dict
        Per-segment statistics (see :func:`segment_stats`).
    learning : bool
        Whether the controller learned (stages) or only deployed its policy (hold).
    """

    index: int
    phase: str
    stage: Any
    t0: float
    t_final: float
    duration_limit: float
    outcome: str
    t: np.ndarray
    x: np.ndarray
    z: np.ndarray
    u: np.ndarray
    event_times: np.ndarray
    tracking_error: np.ndarray
    critic_history: np.ndarray | None
    critic_t: np.ndarray | None
    basis_labels: tuple[str, ...]
    result: Any
    stats: Mapping[str, Any]
    learning: bool


@dataclass(frozen=True, eq=False)
class MissionResult:
    """Everything a run of :func:`run` produced.

    Attributes
    ----------
    mission : Mission
        The mission as run (after overrides).
    plan : Plan or None
        The first plan (None if planning failed).
    segments : tuple of Segment
        Stage runs and the hold phase, in order.
    steps : tuple of AutomatonStep
        The automaton run: every letter read, with times.
    replans : tuple of Replan
    violation : Violation or None
    satisfied : bool
        The co-safe part was accepted, the safe part never violated, and the hold phase completed.
    accepted : bool
        The co-safe automaton accepted.
    verdict : str
        One line.
    complete : bool
        False when the run was interrupted (Ctrl-C).
    reason : str
        Why the run ended (``"satisfied"``, ``"violation"``, ``"timeout"``, ``"diverged"``,
        ``"no-plan"``, ``"too-many-replans"``, ``"interrupted"``).
    input_bound : float or None
        The controller's ``lambda`` (``|u_j| <= lambda``), when it has one.
    wall_time : float
        Seconds the run took.
    warnings : tuple of str
    """

    mission: Any
    plan: Any
    segments: tuple[Segment, ...]
    steps: tuple[AutomatonStep, ...]
    replans: tuple[Replan, ...]
    violation: Violation | None
    satisfied: bool
    accepted: bool
    verdict: str
    complete: bool
    reason: str
    input_bound: float | None
    wall_time: float
    warnings: tuple[str, ...] = ()
    cosafe: Any = None
    safe: Any = None

    @property
    def exit_code(self) -> int:
        """0 satisfied, 1 not satisfied, 130 interrupted."""
        if not self.complete:
            return 130
        return 0 if self.satisfied else 1

    def trace(self) -> dict[str, np.ndarray]:
        """The whole run as arrays (the columns of ``trace.csv``).

        Returns
        -------
        dict
            ``t (T,)``, ``x (T, n)``, ``z (T, n)``, ``u (T, m)``, ``segment (T,)`` int,
            ``phase (T,)`` str, ``cosafe_state (T,)`` str, ``safe_state (T,)`` str,
            ``event (T,)`` bool.  Segment boundaries appear twice (end of one, start of the next).
        """
        n = len(self.mission.initial_state)
        m = self.mission.system.m
        parts = [s for s in self.segments if len(s.t)]
        if not parts:
            empty = np.zeros((0,))
            return {"t": empty, "x": np.zeros((0, n)), "z": np.zeros((0, n)), "u": np.zeros((0, m)),
                    "segment": np.zeros((0,), int), "phase": np.zeros((0,), str),
                    "cosafe_state": np.zeros((0,), str), "safe_state": np.zeros((0,), str),
                    "event": np.zeros((0,), bool)}
        t = np.concatenate([s.t for s in parts])
        seg = np.concatenate([np.full(len(s.t), s.index) for s in parts])
        phase = np.concatenate([np.full(len(s.t), s.phase, dtype=object) for s in parts])
        event = np.concatenate([_event_flags(s.t, s.event_times) for s in parts])
        # automaton states: the state after the last letter read at or before each sample
        st_t = np.array([s.t for s in self.steps])
        st_seg = np.array([s.segment for s in self.steps])
        cos = [str(s.cosafe[1]) for s in self.steps]
        saf = [str(s.safe[1]) if s.safe is not None else "" for s in self.steps]
        cos_col = np.empty(len(t), dtype=object)
        saf_col = np.empty(len(t), dtype=object)
        for i in range(len(t)):
            # steps read in an earlier segment, or in this one at a time <= t
            ok = (st_seg < seg[i]) | ((st_seg == seg[i]) & (st_t <= t[i] + 1e-12))
            j = int(np.nonzero(ok)[0][-1]) if ok.any() else 0
            cos_col[i] = cos[j] if cos else ""
            saf_col[i] = saf[j] if saf else ""
        return {"t": t, "x": np.concatenate([s.x for s in parts]),
                "z": np.concatenate([s.z for s in parts]), "u": np.concatenate([s.u for s in parts]),
                "segment": seg, "phase": phase, "cosafe_state": cos_col, "safe_state": saf_col,
                "event": event}

    def to_dict(self) -> dict[str, Any]:
        """The content of ``report.json`` (see :func:`ltlplan.report.summary.report_dict`)."""
        from .report.summary import report_dict

        return report_dict(self)


class MissionInterrupted(KeyboardInterrupt):
    """Ctrl-C during :func:`run`; ``.result`` holds the partial :class:`MissionResult`."""

    def __init__(self, result: MissionResult) -> None:
        super().__init__("interrupted")
        self.result = result


def verdict_line(satisfied: bool, detail: str, *, complete: bool = True) -> str:
    """The one-line verdict: ``SATISFIED: ...``, ``NOT SATISFIED: ...`` or ``INTERRUPTED: ...``.

    Examples
    --------
    >>> verdict_line(False, "stage 2 timed out")
    'NOT SATISFIED: stage 2 timed out'
    """
    if not complete:
        return f"INTERRUPTED: {detail}"
    return f"{'SATISFIED' if satisfied else 'NOT SATISFIED'}: {detail}"


def _event_flags(t: np.ndarray, events: np.ndarray) -> np.ndarray:
    """Boolean (T,): the sample nearest to each event time is flagged (events inside the span)."""
    flags = np.zeros(len(t), dtype=bool)
    if len(t) == 0 or len(events) == 0:
        return flags
    ev = np.asarray(events, float)
    ev = ev[(ev >= t[0] - 1e-9) & (ev <= t[-1] + 1e-9)]
    idx = np.clip(np.searchsorted(t, ev), 0, len(t) - 1)
    prev = np.clip(idx - 1, 0, len(t) - 1)
    nearest = np.where(np.abs(t[prev] - ev) < np.abs(t[idx] - ev), prev, idx)
    flags[nearest] = True
    return flags


# ---------------------------------------------------------------------------------------------
# overrides
# ---------------------------------------------------------------------------------------------
def apply_overrides(mission, overrides: Mapping[str, Any] | None = None, *, seed: int | None = None):
    """A copy of ``mission`` with some settings replaced.

    Parameters
    ----------
    mission : Mission
    overrides : mapping, optional
        Dotted keys: ``simulation.<field>`` (a field of
        :class:`~ltlplan.mission.model.SimulationSpec`), ``controller.name``,
        ``controller.params.<name>`` or ``controller.<name>`` (a controller parameter).
        Nested mappings ``{"simulation": {...}, "controller": {"params": {...}}}`` work too.
    seed : int, optional
        Replaces ``simulation.seed``.

    Returns
    -------
    Mission

    Raises
    ------
    MissionError
        Unknown key.

    Examples
    --------
    >>> from ltlplan.mission.model import SimulationSpec
    >>> flat = _flatten({"simulation": {"stage_time": 5}, "controller.params.alpha": 2})
    >>> sorted(flat)
    ['controller.params.alpha', 'simulation.stage_time']
    """
    flat = _flatten(dict(overrides or {}))
    if seed is not None:
        flat["simulation.seed"] = int(seed)
        if "seed" in mission.controller.params:  # an explicit --seed wins over the file's
            flat["controller.params.seed"] = int(seed)
    if not flat:
        return mission
    sim_fields = {f.name for f in dataclasses.fields(mission.simulation)}
    sim: dict[str, Any] = {}
    params = dict(mission.controller.params)
    name = mission.controller.name
    for key, value in flat.items():
        head, _, rest = key.partition(".")
        if head == "simulation":
            if rest not in sim_fields:
                raise MissionError(f"unknown setting {key!r}",
                                   hint=f"simulation settings: {', '.join(sorted(sim_fields))}")
            sim[rest] = value
        elif head == "controller":
            if rest == "name":
                name = str(value)
            else:
                pname = rest[len("params."):] if rest.startswith("params.") else rest
                if not pname:
                    raise MissionError(f"unknown setting {key!r}")
                params[pname] = value
        else:
            raise MissionError(f"unknown setting {key!r}",
                               hint="write simulation.<field> or controller.params.<name>")
    from types import MappingProxyType

    controller = dataclasses.replace(mission.controller, name=name, params=MappingProxyType(params))
    simulation = dataclasses.replace(mission.simulation, **sim)
    return dataclasses.replace(mission, controller=controller, simulation=simulation)


def _flatten(d: Mapping[str, Any], prefix: str = "") -> dict[str, Any]:
    out: dict[str, Any] = {}
    for k, v in d.items():
        key = f"{prefix}{k}"
        if isinstance(v, Mapping):
            out.update(_flatten(v, key + "."))
        else:
            out[key] = v
    return out


# ---------------------------------------------------------------------------------------------
# hooks (tests replace these with small fakes)
# ---------------------------------------------------------------------------------------------
def _plan(mission, **kwargs):
    from .planning.planner import plan

    return plan(mission, **kwargs)


def _tracking_problem(system, reference, safe_set):
    from .control import TrackingProblem

    return TrackingProblem(system, reference, safe_set)


# ---------------------------------------------------------------------------------------------
# the run
# ---------------------------------------------------------------------------------------------
class _Stop(Exception):
    """Internal: the mission ends (reason, detail)."""

    def __init__(self, reason: str, detail: str) -> None:
        super().__init__(detail)
        self.reason = reason
        self.detail = detail


class _Monitor:
    """The callable handed to the controller: records samples, reads letters, decides to stop."""

    def __init__(self, runner: "_Runner", segment: int, phase: str, stage, t0: float,
                 duration: float) -> None:
        self.runner = runner
        self.segment = segment
        self.phase = phase
        self.stage = stage
        self.t0 = t0
        self.duration = duration
        self.samples_t: list[float] = []
        self.samples_x: list[np.ndarray] = []
        self.outcome: str | None = None
        self.checks = 0
        self.events = 0  # event instants reported by the controller (monitor(..., event=True))
        self._last_report = 0.0

    def __call__(self, t: float, x: np.ndarray, event: bool = False) -> bool:
        if self.outcome is not None:  # already decided; the controller should have stopped
            return True
        t = float(t)
        x = np.array(x, dtype=float).reshape(-1)
        self.checks += 1
        self.events += bool(event)
        self.samples_t.append(t)
        self.samples_x.append(x)
        r = self.runner
        now = time.monotonic()
        if r.progress is not None and now - self._last_report > 0.1:
            self._last_report = now
            r.report_progress(self, t)
        letter = r.mission.letter(t, x)
        if letter == r.letter:
            return False
        outcome = r.read(t, x, letter, self.segment, self.stage, self.phase)
        if outcome is not None:
            self.outcome = outcome
            return True
        return False


class _Runner:
    def __init__(self, mission, progress: Callable[[Progress], None] | None) -> None:
        self.mission = mission
        self.sim = mission.simulation
        self.progress = progress
        self.cosafe = None
        self.safe = None
        self.q = None
        self.qs = None
        self.letter: frozenset[str] | None = None
        self.steps: list[AutomatonStep] = []
        self.segments: list[Segment] = []
        self.replans: list[Replan] = []
        self.violation: Violation | None = None
        self.accepted = False
        self.plan = None
        self.warnings: list[str] = []
        self.input_bound: float | None = None
        self.t = 0.0
        self.x = np.array(mission.initial_state, dtype=float)
        self._current: _Monitor | None = None
        self._current_ctrl = None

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
        q2 = self.cosafe.step(q, _restrict(letter, self.cosafe))
        qs2 = self._step_safe(qs, letter)
        self.letter = letter
        self.q, self.qs = q2, qs2
        outcome: str | None = None
        if self.safe is not None and qs2 in self.safe.accepting:
            kind, outcome = "violation", "violation"
            self._violation(t, x, letter, prev_letter, "safe", qs, qs2, self.safe)
        elif q2 in self.cosafe.accepting:
            kind = "stay" if q2 == q else "accept"
            if not self.accepted:
                self.accepted = True
                outcome = "accepted"
        elif self.cosafe.is_sink(q2):
            kind, outcome = "violation", "violation"
            self._violation(t, x, letter, prev_letter, "cosafe", q, q2, self.cosafe)
        elif q2 == q:
            kind = "stay"
        elif stage is not None and q2 == stage.target:
            kind, outcome = "planned", "reached"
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
                guard = None if g is None else str(g)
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
            if w not in self.warnings:
                self.warnings.append(str(w))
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
                    warm: Mapping[str, Any] | None):
        index = len(self.segments) + 1
        t0 = self.t
        mon = _Monitor(self, index, phase, stage, t0, duration)
        self._current, self._current_ctrl = mon, ctrl
        problem = _tracking_problem(self.mission.system, stage.reference, stage.safe_set)
        mon(t0, self.x)  # the start of a segment is checked too (same letter: no step)
        result = None
        outcome = "interrupted"
        try:
            if learning:
                kwargs: dict[str, Any] = {"monitor": mon}
                if warm:
                    kwargs["initial_weights"] = warm
                result = ctrl.learn(problem, self.x.copy(), duration, t0=t0, **kwargs)
            else:
                result = ctrl.run(problem, self.x.copy(), duration, t0=t0, monitor=mon)
        except ControllerDivergedError as exc:
            outcome = "diverged"
            self._finish_segment(index, phase, stage, t0, duration, mon, None, outcome, learning)
            where = f" at t = {exc.time:.3f} s" if exc.time is not None else ""
            raise _Stop("diverged", f"the controller diverged in stage {index}{where}: {exc}") from exc
        except KeyboardInterrupt:
            self._finish_segment(index, phase, stage, t0, duration, mon, None, "interrupted", learning)
            raise
        except ControllerError as exc:
            if not self.segments:  # nothing ran yet: bad settings or a bad first sub-problem
                raise
            self._finish_segment(index, phase, stage, t0, duration, mon, None, "error", learning)
            raise _Stop("controller-error", f"the controller refused {phase} {index} at "
                                            f"t = {t0:.3f} s: {exc}") from exc
        if mon.outcome is not None:
            outcome = mon.outcome
        elif getattr(result, "stop_reason", "duration") == "wall":
            outcome = "wall"
        else:
            outcome = "held" if phase == "hold" else "timeout"
        seg = self._finish_segment(index, phase, stage, t0, duration, mon, result, outcome, learning)
        self._current = None
        self.report_progress(mon, seg.t_final, "done", events=seg.stats.get("events"),
                             outcome=outcome)
        return seg

    def _finish_segment(self, index, phase, stage, t0, duration, mon, result, outcome, learning):
        n, m = len(self.x), self.mission.system.m
        if result is not None:
            t = np.asarray(result.t, float).reshape(-1)
            x = np.asarray(result.x, float).reshape(len(t), -1)
            z = np.asarray(result.z, float).reshape(len(t), -1)
            u = np.asarray(result.u, float).reshape(len(t), -1)
            ev = np.asarray(getattr(result, "event_times", ()), float).reshape(-1)
            err = np.asarray(getattr(result, "tracking_error", np.linalg.norm(x - z, axis=1)),
                             float).reshape(-1)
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
        seg = Segment(index=index, phase=phase, stage=stage, t0=t0, t_final=t_final,
                      duration_limit=duration, outcome=outcome, t=t, x=x, z=z, u=u, event_times=ev,
                      tracking_error=err, critic_history=critic, critic_t=critic_t,
                      basis_labels=labels, result=result, stats={}, learning=learning)
        seg = dataclasses.replace(seg, stats=segment_stats(seg, self.mission))
        self.segments.append(seg)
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


def _stage_goal(stage):
    return getattr(stage, "goal", None)


def _goal_predicate(stage, mission):
    """The tracking predicate the stage makes true (its goal, else one of its letter), or None."""
    goal = _stage_goal(stage)
    names = [goal] if isinstance(goal, str) else sorted(getattr(stage, "letter", ()) or ())
    for name in names:
        p = mission.predicates.get(name) if isinstance(name, str) else None
        if p is not None and getattr(p, "kind", None) == "track":
            return p
    return None


def _stage_epsilon(stage, mission) -> float | None:
    p = _goal_predicate(stage, mission)
    return None if p is None else float(p.epsilon)


def goal_distance(seg: "Segment", mission) -> np.ndarray | None:
    """``||x_S - z_S(t)||`` of the segment's goal tracking predicate at every sample, (T,).

    This is what the predicate compares with its ``eps`` (only the states ``S`` it names, e.g.
    the positions), unlike the controller's tracking error ``||x - z||`` over all states.  None
    when the goal is not a tracking predicate.
    """
    p = _goal_predicate(seg.stage, mission) if seg.stage is not None else None
    if p is None or not len(seg.t):
        return None
    z = np.atleast_2d(mission.trajectories[p.trajectory].sample(seg.t)).reshape(len(seg.t), -1)
    return np.asarray(p.distance(seg.x, z), float).reshape(-1)


def segment_stats(seg: Segment, mission) -> dict[str, Any]:
    """Per-segment statistics, as in report.json.

    Keys: ``duration``, ``events``, ``solver_steps``, ``events_per_step``,
    ``min_inter_event_time``, ``mean_inter_event_time``, ``min_safety_margin``, ``max_abs_u``,
    ``final_tracking_error`` (``||x - z||`` over all states), ``final_goal_distance`` (what the
    goal predicate compares with its ``eps``, see :func:`goal_distance`), ``epsilon`` (the goal
    predicate's), ``outcome``.
    """
    r = seg.result
    dur = float(seg.t_final - seg.t0)

    def get(name, default=None):
        v = getattr(r, name, default) if r is not None else default
        return None if v is None else v

    n_events = get("n_events", len(seg.event_times))
    n_steps = get("n_steps", max(len(seg.t) - 1, 0))
    ev = np.asarray(seg.event_times, float)
    dts = np.diff(ev) if len(ev) > 1 else np.zeros(0)
    min_iet = get("min_inter_event_time", float(dts.min()) if len(dts) else None)
    mean_iet = get("mean_inter_event_time", float(dts.mean()) if len(dts) else None)
    margin = get("min_safety_margin", None)
    if margin is None and seg.stage is not None and getattr(seg.stage, "safe_set", None) is not None \
            and len(seg.x):
        margin = float(np.min(seg.stage.safe_set.margin(seg.x)))
    u = seg.u[np.all(np.isfinite(seg.u), axis=1)] if len(seg.u) else seg.u
    max_u = get("max_abs_u", float(np.max(np.abs(u))) if u.size else None)
    err = seg.tracking_error
    return {
        "outcome": seg.outcome,
        "duration": dur,
        "events": int(n_events) if n_events is not None else None,
        "solver_steps": int(n_steps) if n_steps is not None else None,
        "events_per_step": (float(n_events) / n_steps) if n_steps else None,
        "min_inter_event_time": _f(min_iet),
        "mean_inter_event_time": _f(mean_iet),
        "min_safety_margin": _f(margin),
        "max_abs_u": _f(max_u),
        "final_tracking_error": float(err[-1]) if len(err) else None,
        "final_goal_distance": _last(goal_distance(seg, mission)),
        "epsilon": _stage_epsilon(seg.stage, mission) if seg.stage is not None else None,
    }


def _last(a) -> float | None:
    return None if a is None or not len(a) else float(a[-1])


def _f(v) -> float | None:
    if v is None:
        return None
    v = float(v)
    return v if math.isfinite(v) else None


def _warm_weights(result, ctrl) -> tuple[np.ndarray, np.ndarray] | None:
    """``(critic_weights, actor_weights)`` of the previous stage as a warm start."""
    if result is None:
        return None
    wc = getattr(result, "critic_weights", None)
    wa = getattr(result, "actor_weights", None)
    if wc is None or wa is None:
        return None
    return np.array(wc, float), np.array(wa, float)


def _dims_match(prev_seg: Segment | None, stage) -> bool:
    if prev_seg is None or prev_seg.result is None or prev_seg.stage is None:
        return False
    a, b = prev_seg.stage, stage
    sa, sb = getattr(a, "safe_set", None), getattr(b, "safe_set", None)
    ka = None if sa is None else sa.k
    kb = None if sb is None else sb.k
    return ka == kb


def _build_controller(mission):
    """``mission.controller.build()`` with the simulation's settings filled in.

    ``simulation.seed``, ``rtol``, ``atol`` and ``max_step`` are passed to a controller that takes
    a parameter of that name, unless the mission's controller parameters set it already.
    """
    import inspect

    from .control import get

    spec, sim = mission.controller, mission.simulation
    cls = get(spec.name)
    try:
        accepted = {p.name for p in inspect.signature(cls).parameters.values()
                    if p.kind in (inspect.Parameter.KEYWORD_ONLY, inspect.Parameter.POSITIONAL_OR_KEYWORD)}
    except (TypeError, ValueError):
        accepted = set()
    params = dict(spec.params)
    for name in ("seed", "rtol", "atol", "max_step"):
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
        Replaces ``simulation.seed``.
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
    if not hasattr(mission, "specification"):
        from .mission.loader import load_mission

        mission = load_mission(mission)
    mission = apply_overrides(mission, overrides, seed=seed)
    wall0 = time.monotonic()
    writer = None
    if out_dir is not None:
        from .report import OutputWriter

        writer = OutputWriter(out_dir)
        writer.start(mission)
    runner = _Runner(mission, progress)
    try:
        result = _execute(runner, wall0)
    except LtlplanError as exc:  # bad input found once work started: say so in the folder too
        if writer is not None:
            writer.fail(mission, f"{type(exc).__name__}: {exc}")
        raise
    except KeyboardInterrupt:
        t = runner.t
        if runner._current is not None and runner._current.samples_t:
            t = runner._current.samples_t[-1]
        result = _result(runner, wall0, satisfied=False, complete=False, reason="interrupted",
                         detail=f"stopped by the user (Ctrl-C) at t = {t:.3f} s")
        if writer is not None:
            writer.write(result, plots=False)
        raise MissionInterrupted(result) from None
    if writer is not None:
        try:
            writer.write(result, plots=plots)
        except KeyboardInterrupt:
            result = dataclasses.replace(
                result, complete=False, reason="interrupted",
                verdict=verdict_line(False, "stopped by the user (Ctrl-C) while writing the outputs "
                                            f"(the run itself had ended: {result.verdict})",
                                     complete=False))
            writer.write(result, plots=False)
            raise MissionInterrupted(result) from None
    return result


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
    try:
        # the first letter, at t0 (the plan starts before it is read)
        stages = list(plan.stages)
        outcome = runner.read(runner.t, runner.x, mission.letter(runner.t, runner.x), 0,
                              stages[0] if stages else None, "stage", initial=True)
        if outcome == "violation":
            raise _Stop("violation", runner.violation.message)
        if outcome == "reached":  # the first planned edge is taken at once
            stages.pop(0)
        last_seg: Segment | None = None
        last_ctrl = None
        expected = stages[0].source if stages else None
        while not runner.accepted:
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
                sim.warm_start and _dims_match(last_seg, stage)) else None
            seg = runner.run_segment(stage, "stage", duration, ctrl, learning=True, warm=warm)
            last_seg, last_ctrl = seg, ctrl
            expected = stage.target
            if seg.outcome == "violation":
                raise _Stop("violation", runner.violation.message)
            if seg.outcome == "wall":
                raise _Stop("wall", f"stage {seg.index} ({_stage_name(stage)}) stopped at "
                                    f"t = {seg.t_final:.3f} s: the state reached a face of the safe "
                                    "set numerically (the controller's wall guard)")
            if seg.outcome == "timeout":
                eps = seg.stats.get("epsilon")
                err = seg.stats.get("final_goal_distance")
                if err is None:
                    err = seg.stats.get("final_tracking_error")
                more = ""
                if err is not None:
                    more = f"; final distance to the goal {err:.3g}" + (f" (eps = {eps:g})" if eps else "")
                limit = ("its stage time" if duration >= sim.stage_time
                         else "the mission's total time")
                raise _Stop("timeout", f"stage {seg.index} ({_stage_name(stage)}) did not reach "
                                       f"its goal within {duration:g} s ({limit}){more}")
            # reached / accepted / unplanned: continue the loop (it replans when needed)
        # hold phase
        if sim.hold_time > 0:
            hold_stage = last_seg.stage if last_seg is not None else (plan.stages[-1] if plan.stages else None)
            if hold_stage is not None:
                ctrl = last_ctrl
                learning = False
                if ctrl is None:
                    ctrl, learning = _build_controller(mission), True
                seg = runner.run_segment(hold_stage, "hold", float(sim.hold_time), ctrl,
                                         learning=learning, warm=None)
                if seg.outcome == "violation":
                    raise _Stop("violation", runner.violation.message)
                if seg.outcome == "wall":
                    raise _Stop("wall", f"the hold phase stopped at t = {seg.t_final:.3f} s: the "
                                        "state reached a face of the safe set numerically")
        n_st = sum(1 for s in runner.segments if s.phase == "stage")
        t_acc = next((s.t for s in runner.steps if s.kind == "accept"), runner.t)
        detail = (f"co-safe part accepted at t = {t_acc:.3f} s after {n_st} stage(s)"
                  f"{_replans_text(runner)}")
        hold = f" (including a hold of {sim.hold_time:g} s after acceptance)" if sim.hold_time > 0 else ""
        if runner.safe is not None:
            detail += f"; the safe part held throughout{hold}"
        elif hold:
            detail += f"; kept running for a hold of {sim.hold_time:g} s"
        return _result(runner, wall0, satisfied=True, complete=True, reason="satisfied", detail=detail)
    except _Stop as stop:
        return _result(runner, wall0, satisfied=False, complete=True, reason=stop.reason,
                       detail=stop.detail)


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
