"""The result types of a run: letters read, violations, replans, segments and the mission result.

Examples
--------
>>> from ltlplan.results import verdict_line
>>> verdict_line(True, "co-safe part accepted at t = 3.0 s")
'SATISFIED: co-safe part accepted at t = 3.0 s'
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Mapping

import numpy as np

__all__ = ["AutomatonStep", "Violation", "Replan", "Progress", "Segment", "MissionResult",
           "MissionInterrupted", "verdict_line"]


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
        ``"cosafe"`` (rejecting sink reached), ``"safe"`` (bad prefix read) or ``"workspace"``
        (the position entered a workspace obstacle: no predicate of the mission changed).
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
    stage_of : (int, int) or None
        ``(k, N)`` in a stage: it is the k-th stage run, of the N that the plan being followed
        gives so far (the stages run and those still planned; a replan can change N).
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
    stage_of: tuple[int, int] | None = None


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
        ``"unplanned"``, ``"violation"``, ``"stage-face"``, ``"timeout"``, ``"diverged"``,
        ``"interrupted"``,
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

    def __repr__(self) -> str:
        span = f"[{self.t0:.6g}, {self.t_final:.6g}]"
        goal = getattr(self.stage, "goal", None)
        return (f"Segment(index={self.index}, phase={self.phase!r}, goal={goal!r}, t={span}, "
                f"samples={len(self.t)}, events={len(self.event_times)}, "
                f"outcome={self.outcome!r})")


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
        Why the run ended (``"satisfied"``, ``"violation"``, ``"stage-face"`` (a face of a
        bound the planner made, not a region of the mission), ``"timeout"``, ``"diverged"``,
        ``"no-plan"``, ``"too-many-replans"``, ``"interrupted"`` (Ctrl-C), ``"terminated"``
        (SIGTERM)).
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

    def __repr__(self) -> str:
        return (f"MissionResult(mission={getattr(self.mission, 'name', None)!r}, "
                f"verdict={self.verdict.split(':', 1)[0]!r}, complete={self.complete}, "
                f"reason={self.reason!r}, "
                f"segments={len(self.segments)}, wall_time={self.wall_time:.3g})")

    @property
    def exit_code(self) -> int:
        """0 satisfied, 1 not satisfied, 130 interrupted (Ctrl-C), 143 terminated (SIGTERM)."""
        if not self.complete:
            return 143 if self.reason == "terminated" else 130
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
        # the one upward call: the report reads results, and this shortcut asks the report
        from ..report.summary import report_dict

        return report_dict(self)


class MissionInterrupted(KeyboardInterrupt):
    """Ctrl-C or SIGTERM during :func:`run`; ``.result`` holds the partial :class:`MissionResult`
    (``result.exit_code`` is 130 or 143)."""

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

