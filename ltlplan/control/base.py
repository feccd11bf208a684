"""The controller protocol, the tracking sub-problem, the result type and the registry.

A controller is a class with keyword-only hyperparameters stored unchanged
(scikit-learn style: ``inspect.signature(cls)`` lists them), a
``check_params()`` that validates them without a problem, and

* ``learn(problem, x0, duration, t0=0.0, *, monitor=None, initial_weights=None)``
* ``run(problem, x0, duration, t0=0.0, *, monitor=None)``

both returning a :class:`LearningResult`.  Learned state ends in ``_``
(``critic_weights_``, ``actor_weights_``, ``basis_labels_``) and
``value(t, x)`` / ``policy(t, x)`` evaluate the learned value and policy.

Controllers are found by name with :func:`get` (built-ins plus third-party
classes advertised in the entry-point group ``ltlplan.controllers``).

Random numbers (the seed protocol)
----------------------------------
A controller that draws random numbers (exploration signals, random initial weights,
sample points, ...) takes a keyword-only parameter ``seed`` (an ``int``) and draws them
only from generators made from it, e.g. ``np.random.default_rng(seed)`` or
:func:`seed_stream` for independent streams.  Nothing else: no global ``np.random``
state, no clock.  The mission executor gives every controller it builds the run's seed
(``simulation.seed`` in the mission file, ``--seed`` on the command line,
``ltlplan.run(..., seed=N)``) through :func:`seeded_params`, so the same seed gives the
same run bit for bit and a different seed a different one, for built-in and third-party
controllers alike.  A controller without a ``seed`` parameter is taken to draw nothing.

Examples
--------
>>> from ltlplan.control import available, get
>>> "barrier-actor-critic" in available()
True
>>> get("barrier-actor-critic").__name__
'BarrierActorCritic'
"""

from __future__ import annotations

import importlib
import math
import inspect
from dataclasses import dataclass, field
from importlib import metadata
from typing import Any, Callable, Protocol, runtime_checkable

import numpy as np

from ..errors import ControllerError
from ..systems.dynamics import ControlAffine, Reference
from ..systems.polytope import Polytope

__all__ = ["TrackingProblem", "LearningResult", "Controller", "Monitor", "event_aware", "register",
           "get", "available", "ENTRY_POINT_GROUP", "takes_seed", "seeded_params", "seed_stream"]

#: ``monitor(t, x) -> bool``: called after every accepted solver step and at every event;
#: returning True stops the run there.  A monitor that also takes a keyword ``event`` is told
#: which calls are event instants (``event=True``), and one that takes ``dense`` receives the
#: step's dense output (``dense=``); see :func:`event_aware`.
Monitor = Callable[[float, np.ndarray], bool]


def event_aware(monitor: Monitor | None) -> Callable[..., bool] | None:
    """Wrap ``monitor`` so that it can always be called as ``m(t, x, event, dense=None)``.

    A monitor whose signature has a keyword ``event`` (or ``**kwargs``) receives it; a plain
    ``monitor(t, x)`` is called without it.  Likewise ``dense``: a controller that can, passes
    the accepted step's dense output, an object with ``t_start``, ``t_end`` and
    ``__call__(ts) -> (len(ts), n)`` states in plant coordinates (or a plain callable of the
    times in ``[t_prev, t]``), so that the monitor checks the predicates on the whole step
    (:mod:`ltlplan.execute.monitor`).  Controllers call monitors through this.

    Examples
    --------
    >>> seen = []
    >>> m = event_aware(lambda t, x: seen.append(t) or False)
    >>> m(0.5, None, True), seen
    (False, [0.5])
    >>> m2 = event_aware(lambda t, x, event=False: event)
    >>> m2(0.0, None, True)
    True
    """
    if monitor is None:
        return None
    import inspect

    try:
        params = inspect.signature(monitor).parameters.values()
        takes = any(p.name == "event" or p.kind is inspect.Parameter.VAR_KEYWORD for p in params)
    except (TypeError, ValueError):
        takes = False
    try:
        dense_ok = any(p.name == "dense" or p.kind is inspect.Parameter.VAR_KEYWORD
                       for p in inspect.signature(monitor).parameters.values())
    except (TypeError, ValueError):
        dense_ok = False
    call: Callable[..., bool] = monitor  # its keywords were read from its signature above
    if takes and dense_ok:
        return lambda t, x, event=False, dense=None: call(t, x, event=event, dense=dense)
    if takes:
        return lambda t, x, event=False, dense=None: call(t, x, event=event)
    return lambda t, x, event=False, dense=None: call(t, x)

#: entry-point group for third-party controllers
ENTRY_POINT_GROUP = "ltlplan.controllers"

# the modules that register the built-in controllers
_BUILTIN_MODULES = ("ltlplan.control.actor_critic", "ltlplan.control.baselines")


# ---------------------------------------------------------------------- the sub-problem
@dataclass(frozen=True)
class TrackingProblem:
    """One tracking sub-problem: track ``reference`` with ``system`` inside ``safe_set``.

    Parameters
    ----------
    system : ControlAffine
    reference : Reference
        Must have ``reference.dim == system.n``.
    safe_set : Polytope or None
        ``None``: no safety set (the barrier transformation is the identity).
    tolerance : float or None
        How close the plant must track the reference (the stage's goal ``eps`` in a mission;
        ``x``-units).  The event trigger uses it for its practical-stability floor
        (``practical_fraction``); ``None``: no such floor.

    Notes
    -----
    Construction checks only the dimensions; :meth:`validate` (called by every
    controller's ``learn``/``run``) also checks that ``x0`` is strictly inside the
    safe set and that the reference stays strictly inside it over the horizon
    (on a grid of at least 2001 points, 20 per unit of time, at most 200001), naming
    the time and the violated row.

    Examples
    --------
    >>> import numpy as np
    >>> from ltlplan.systems import get_model, Reference, Polytope
    >>> p = TrackingProblem(get_model("paper"), Reference.constant([0.0, 0.0]),
    ...                     Polytope.box([-1, -1], [1, 1]))
    >>> p.validate(np.array([0.5, 0.0]), 0.0, 10.0)
    >>> p.validate(np.array([1.5, 0.0]), 0.0, 10.0)
    Traceback (most recent call last):
    ...
    ltlplan.errors.ControllerError: initial state x0 = [1.5, 0.0] is not strictly inside the safe set: row 0 (x1) violated by 0.5
    """

    system: ControlAffine
    reference: Reference
    safe_set: Polytope | None = None
    tolerance: float | None = None

    def __post_init__(self) -> None:
        tol = self.tolerance
        if tol is not None and not (isinstance(tol, (int, float)) and not isinstance(tol, bool)
                                    and math.isfinite(tol) and tol > 0):
            raise ControllerError(f"tolerance must be None or a finite number > 0, got {tol!r}")
        if not isinstance(self.system, ControlAffine):
            raise ControllerError(f"system must be a ControlAffine, got {type(self.system).__name__}")
        if not isinstance(self.reference, Reference):
            raise ControllerError(f"reference must be a Reference, got {type(self.reference).__name__}")
        if self.reference.dim != self.system.n:
            raise ControllerError(f"reference dimension {self.reference.dim} does not match the "
                                  f"system's {self.system.n} states {list(self.system.state_names)}")
        if self.safe_set is not None:
            if not isinstance(self.safe_set, Polytope):
                raise ControllerError(f"safe_set must be a Polytope or None, got {type(self.safe_set).__name__}")
            if self.safe_set.n != self.system.n:
                raise ControllerError(f"safe set has dimension {self.safe_set.n} but the system has "
                                      f"{self.system.n} states")

    def _row_label(self, i: int) -> str:
        assert self.safe_set is not None
        name = self.safe_set.names[i]
        if name == f"row {i}" and np.count_nonzero(self.safe_set.A[i]) == 1:
            j = int(np.flatnonzero(self.safe_set.A[i])[0])
            return f"{name} ({self.system.state_names[j]})"
        return name

    def validate(self, x0: np.ndarray, t0: float, duration: float) -> None:
        """Check ``x0`` and the reference over ``[t0, t0 + duration]``; raise ControllerError."""
        x0 = np.asarray(x0, dtype=float)
        if x0.shape != (self.system.n,):
            raise ControllerError(f"x0 has shape {x0.shape}; expected ({self.system.n},) for states "
                                  f"{list(self.system.state_names)}")
        if not np.all(np.isfinite(x0)):
            raise ControllerError(f"x0 = {x0.tolist()} is not finite")
        if not (np.isfinite(t0) and np.isfinite(duration)) or duration <= 0:
            raise ControllerError(f"duration must be finite and positive and t0 finite "
                                  f"(got t0 = {t0}, duration = {duration})")
        P = self.safe_set
        if P is None:
            return
        bad = P.violated_row(x0)
        if bad is not None:
            i, _, d = bad
            raise ControllerError(f"initial state x0 = {x0.tolist()} is not strictly inside the safe set: "
                                  f"{self._row_label(i)} violated by {-d:.3g}")
        npts = int(min(max(2001, 20 * duration + 1), 200001))
        ts = np.linspace(t0, t0 + duration, npts)
        z = self.reference.sample(ts)
        if not np.all(np.isfinite(z)):
            j = int(np.flatnonzero(~np.all(np.isfinite(z), axis=1))[0])
            raise ControllerError(f"reference {self.reference.name!r} is not finite at t = {ts[j]:.6g}")
        marg = np.atleast_1d(P.margin(z))
        j = int(np.argmin(marg))
        if marg[j] <= 0:
            j = int(np.flatnonzero(marg <= 0)[0])
            row = P.violated_row(z[j])
            assert row is not None  # the margin is <= 0 there
            i, _, d = row
            raise ControllerError(
                f"reference {self.reference.name!r} leaves the safe set at t = {ts[j]:.6g} "
                f"(z = {np.round(z[j], 6).tolist()}): {self._row_label(i)} violated by {-d:.3g}")


# ---------------------------------------------------------------------- the result
@dataclass(frozen=True, repr=False)
class LearningResult:
    """What a controller run returns.  Arrays are samples at the accepted solver steps and
    at the events (``T`` rows), in global mission time.

    Only ``t``, ``x`` and ``u`` are required: a third-party controller may return
    ``LearningResult(t, x, u)`` and nothing else.  Every other field has a default that
    means "not reported" (``None``, empty) or is derived from ``t``, ``x``, ``u``
    (``t_final``, ``x_final``, ``n_steps``, ``max_abs_u``, ``u_hat``, the event counts from
    ``event_times``); the runner fills the reference and the tracking error from the
    stage when ``z`` is not given, and no critic plot is drawn without a
    ``critic_history``.  Wrong shapes raise :class:`~ltlplan.errors.ControllerError`.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.linspace(0.0, 1.0, 5)
    >>> r = LearningResult(t, np.c_[t, -t], np.zeros((5, 1)))
    >>> r.t_final, r.x_final.tolist(), r.n_steps, r.n_events, r.critic_history is None
    (1.0, [1.0, -1.0], 4, 0, True)
    >>> r
    LearningResult(controller='', T=5, n=2, m=1, t=[0, 1], events=0, stop_reason='duration')

    Attributes
    ----------
    t : ndarray (T,)
        Sample times (increasing; an event time appears once).
    x : ndarray (T, n)
        Plant state.
    z : ndarray (T, n)
        Reference (integrated with the plant at the solver's tolerance).
    u : ndarray (T, m)
        Applied input, including exploration, after saturation (``|u_j| <= lambda``).
    u_hat : ndarray (T, m)
        The actor's (held) output.
    tracking_error : ndarray (T,)
        ``||x - z||``.
    event_times : ndarray (E,)
        Sampling instants ``r_j`` (the first one is ``t0``).
    n_steps : int
        Accepted solver steps.
    n_events : int
        ``len(event_times)``.
    min_inter_event_time, mean_inter_event_time : float
        Over consecutive events (``nan`` with fewer than 2 events).
    critic_history : ndarray (T, p)
        Critic weights at each sample.
    actor_history : ndarray (T, q)
        Actor weights (flattened) at each sample.
    critic_error : ndarray (T,)
        Bellman residual ``e_c`` at each sample (with ``u_hat``).
    min_safety_margin : float
        ``Polytope.margin`` over all samples (``inf`` without a safe set).
    max_abs_u : float
        Largest ``|u_j|`` over all samples.
    cost : float
        Undiscounted accumulated running cost ``int (e_s^T Q e_s + R(u)) dt`` with the applied
        input, integrated with the state.
    stop_reason : str
        ``"duration"``, ``"monitor"``, or ``"safety"`` (the state reached a face of the safe
        set: a safety violation, described by ``safety_violation``; the run stops there).
    t_final : float
    x_final : ndarray (n,)
    critic_weights : ndarray (p,)
    actor_weights : ndarray (q,)
    basis_labels : tuple of str
        Labels of the critic basis.
    controller : str
        Registered name of the controller.
    notes : tuple of str
        Remarks on the run (``"lambda = inf: sampled at every solver step"``...).
    lipschitz : ndarray (E,)
        ``L`` in use from each event on (``nan`` where the trigger does not use one).
    held_input : ndarray (E, m)
        Unsaturated input held from each event on, before exploration (the applied input is
        ``lambda tanh((held_input + explore_scale * exploration(t)) / lambda)``); with
        ``hold="reference"`` its value at the event (it follows the reference after it).
    explore_scale : ndarray (E,)
        Factor on the exploration signal from each event on (the safeguard fades it near faces).
    hold : str
        What was held between samples: ``"state"`` (zero-order hold of ``held_input``),
        ``"reference"`` (the sampled error ``held_error``, the policy evaluated at the live
        reference), ``""`` (continuous sampling, or not reported).
    held_error : ndarray (E, k)
        With ``hold="reference"``: the error ``e_k`` held from each event on (zeros in the
        practical dead zone; ``nan`` rows where the safeguard, the sliding hold or the
        zero-order hold holds ``held_input`` itself).
    event_rule : tuple of str (E,)
        The rule in force from each event on: ``"lipschitz"``, ``"model"`` (the model rule: the
        held input's excess cost rate ``D_R`` against ``1 - model_decrease`` of its running
        cost), ``"zone"`` (the practical dead zone), ``"predict"`` (the model-based hold: the
        policy applied to the model's prediction from the sample, certified to stay in the
        hold's set, see ``predicted_margin``), ``"guard"`` (the safeguard), ``"sliding"`` (the
        equivalent control held where the input chattered, ``sliding_hold``); empty for other
        sampling.
    predicted_margin : ndarray (E,)
        For ``"predict"`` events: the smallest margin of the prediction to the hold's set
        (:class:`~ltlplan.control.PredictedHold`) over its horizon; the event fires before the
        measured state's distance to the prediction reaches half the prediction's margin at
        that time, so the measured margin stays above it.  ``nan`` for other events.
    guard_active : ndarray (E,)
        Whether the safeguard's push-back input was held from that event on.
    safety_violation : dict or None
        ``{"time", "row", "name", "side", "state"}`` when the state reached a face.
    critic_law : str
        ``"extrapolation"``, ``"gradient"``, or ``"frozen"`` (a deployment without learning);
        ``""`` for controllers without a critic.
    bellman_rms : ndarray (T,)
        RMS of the Bellman error over the extrapolation points around the state at each
        sample (empty for controllers without a critic).
    bellman_rms_relative : ndarray (T,)
        ``bellman_rms`` over the RMS of the running cost at the same points.
    rank_condition : ndarray (T,)
        ``lambda_min((1/N) sum_i omega_i omega_i^T / rho_i)`` at each sample (the condition that
        replaces persistence of excitation; zero in directions the points cannot excite).
    converged : bool
        Whether learning converged by ``convergence_rule``.
    convergence_rule : str
        The rule behind ``converged``.
    extrapolation_points : int
        ``N``.
    extrapolation_radius : float
        The radius of the extrapolation points (barrier coordinates).
    tracking : str
        ``"feedforward"`` (``u = u_d(z) + mu``, the cost on ``mu``) or ``"paper"``.
    backup_active : ndarray (E,)
        Whether the Simplex backup (the LQR warm-start policy) was applied from each event on
        instead of the learned actor (all False without a backup).
    backup_time : float
        Seconds of the run with the backup applied.
    simplex_switches : tuple of (time, mode, reason)
        Every switch between the backup and the learned actor (``mode`` is the one switched to).
    deployed : str
        ``"learned"`` or ``"backup"``: the policy deployed after the run (the Simplex decision
        at the final state; ``"learned"`` without a backup).
    """

    t: np.ndarray
    x: np.ndarray
    u: np.ndarray
    z: np.ndarray | None = None
    u_hat: np.ndarray | None = None
    tracking_error: np.ndarray | None = None
    event_times: np.ndarray = field(default_factory=lambda: np.zeros(0))
    n_steps: int | None = None
    n_events: int | None = None
    min_inter_event_time: float | None = None
    mean_inter_event_time: float | None = None
    critic_history: np.ndarray | None = None
    actor_history: np.ndarray | None = None
    critic_error: np.ndarray | None = None
    min_safety_margin: float | None = None
    max_abs_u: float | None = None
    cost: float | None = None
    stop_reason: str = "duration"
    t_final: float | None = None
    x_final: np.ndarray | None = None
    critic_weights: np.ndarray | None = None
    actor_weights: np.ndarray | None = None
    basis_labels: tuple[str, ...] = ()
    controller: str = ""
    notes: tuple[str, ...] = field(default=())
    lipschitz: np.ndarray = field(default_factory=lambda: np.zeros(0))
    held_input: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))
    explore_scale: np.ndarray = field(default_factory=lambda: np.zeros(0))
    guard_active: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=bool))
    event_rule: tuple = ()
    hold: str = ""
    held_error: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))
    predicted_margin: np.ndarray = field(default_factory=lambda: np.zeros(0))
    safety_violation: dict | None = None
    critic_law: str = ""
    bellman_rms: np.ndarray = field(default_factory=lambda: np.zeros(0))
    bellman_rms_relative: np.ndarray = field(default_factory=lambda: np.zeros(0))
    rank_condition: np.ndarray = field(default_factory=lambda: np.zeros(0))
    converged: bool = False
    convergence_rule: str = ""
    extrapolation_points: int = 0
    extrapolation_radius: float = 0.0
    tracking: str = ""
    backup_active: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=bool))
    backup_time: float = 0.0
    simplex_switches: tuple = ()
    deployed: str = "learned"

    def __post_init__(self) -> None:
        def fail(what: str) -> ControllerError:
            return ControllerError(f"LearningResult: {what}")

        def put(name: str, value: Any) -> None:
            object.__setattr__(self, name, value)

        try:
            t = np.asarray(self.t, dtype=float).reshape(-1)
            x = np.asarray(self.x, dtype=float)
            u = np.asarray(self.u, dtype=float)
        except (TypeError, ValueError) as exc:
            raise fail(f"t, x and u must be numeric arrays ({exc})") from None
        T = len(t)
        if T == 0:
            raise fail("no samples: t is empty (a run has at least its start)")
        if x.ndim == 1:
            x = x.reshape(T, -1) if x.size % T == 0 else x
        if x.ndim != 2 or x.shape[0] != T:
            raise fail(f"x must have one row per sample: shape {x.shape} for {T} times")
        if u.ndim == 1:
            u = u.reshape(T, -1) if u.size % T == 0 else u
        if u.ndim != 2 or u.shape[0] != T:
            raise fail(f"u must have one row per sample: shape {u.shape} for {T} times")
        if T > 1 and not np.all(np.diff(t) >= 0):
            raise fail("t must be non-decreasing")
        put("t", t)
        put("x", x)
        put("u", u)
        if self.z is not None:
            z = np.asarray(self.z, dtype=float)
            if z.shape != x.shape:
                raise fail(f"z must have the shape of x {x.shape}, not {z.shape}")
            put("z", z)
            if self.tracking_error is None:
                put("tracking_error", np.linalg.norm(x - z, axis=1))
        if self.u_hat is None:
            put("u_hat", u)
        ev = np.asarray(self.event_times, dtype=float).reshape(-1)
        put("event_times", ev)
        if self.n_events is None:
            put("n_events", int(ev.size))
        gaps = np.diff(ev)
        if self.min_inter_event_time is None and gaps.size:
            put("min_inter_event_time", float(gaps.min()))
        if self.mean_inter_event_time is None and gaps.size:
            put("mean_inter_event_time", float(gaps.mean()))
        if self.n_steps is None:
            put("n_steps", T - 1)
        if self.max_abs_u is None:
            finite = u[np.isfinite(u)]
            put("max_abs_u", float(np.abs(finite).max()) if finite.size else 0.0)
        if self.t_final is None:
            put("t_final", float(t[-1]))
        if self.x_final is None:
            put("x_final", x[-1].copy())
        put("basis_labels", tuple(self.basis_labels))
        put("notes", tuple(self.notes))

    def __repr__(self) -> str:
        span = f"[{self.t[0]:.6g}, {self.t[-1]:.6g}]"
        return (f"LearningResult(controller={self.controller!r}, T={len(self.t)}, "
                f"n={self.x.shape[1]}, m={self.u.shape[1]}, t={span}, events={self.n_events}, "
                f"stop_reason={self.stop_reason!r})")

    @property
    def weights(self) -> tuple[np.ndarray, np.ndarray] | None:
        """``(critic_weights, actor_weights)``: pass as ``initial_weights`` to the next stage.

        ``None`` when the controller reported no weights.
        """
        if self.critic_weights is None or self.actor_weights is None:
            return None
        return self.critic_weights, self.actor_weights


# ---------------------------------------------------------------------- the protocol
@runtime_checkable
class Controller(Protocol):
    """What the mission executor needs from a controller class instance."""

    def check_params(self) -> None:
        """Validate every hyperparameter; raise ControllerError naming the parameter and value."""

    def learn(self, problem: TrackingProblem, x0: np.ndarray, duration: float, t0: float = 0.0, *,
              monitor: Monitor | None = None,
              initial_weights: tuple[np.ndarray, np.ndarray] | None = None) -> LearningResult:
        """Learn while controlling for ``duration`` from ``x0`` at ``t0``."""

    def run(self, problem: TrackingProblem, x0: np.ndarray, duration: float, t0: float = 0.0, *,
            monitor: Monitor | None = None) -> LearningResult:
        """Deploy the learned policy (intermittently) without learning."""

    def value(self, t: float, x: np.ndarray) -> float:
        """Learned value at ``(t, x)``."""

    def policy(self, t: float, x: np.ndarray) -> np.ndarray:
        """Learned policy at ``(t, x)``."""


class ParamsMixin:
    """scikit-learn-style parameter handling for controller classes."""

    @classmethod
    def param_names(cls) -> list[str]:
        """Keyword parameters of the constructor, in order."""
        return [p.name for p in inspect.signature(cls).parameters.values()
                if p.kind is inspect.Parameter.KEYWORD_ONLY]

    def get_params(self) -> dict[str, Any]:
        """The hyperparameters as given."""
        return {name: getattr(self, name) for name in self.param_names()}

    def __repr__(self) -> str:
        sig = inspect.signature(type(self))
        changed = [f"{k}={v!r}" for k, v in self.get_params().items()
                   if not _same(v, sig.parameters[k].default)]
        return f"{type(self).__name__}({', '.join(changed)})"


def _same(a: Any, b: Any) -> bool:
    try:
        return bool(a == b) if not isinstance(a, np.ndarray) and not isinstance(b, np.ndarray) \
            else bool(np.array_equal(a, b))
    except Exception:
        return False


# ---------------------------------------------------------------------- the registry
_REGISTRY: dict[str, type] = {}
_loaded = False


def register(name: str) -> Callable[[type], type]:
    """Class decorator: make a controller class available as ``get(name)``.

    Examples
    --------
    >>> @register("my-test-controller")
    ... class Mine:
    ...     pass
    >>> get("my-test-controller") is Mine
    True
    >>> _ = _REGISTRY.pop("my-test-controller")
    """
    if not isinstance(name, str) or not name:
        raise ControllerError(f"controller name must be a non-empty string, got {name!r}")

    def deco(cls: type) -> type:
        other = _REGISTRY.get(name)
        if other is not None and other is not cls and \
                (other.__module__, other.__qualname__) != (cls.__module__, cls.__qualname__):
            raise ControllerError(f"controller name {name!r} is already registered by "
                                  f"{other.__module__}.{other.__qualname__}")
        _REGISTRY[name] = cls
        setattr(cls, "registered_name", name)  # any class: the attribute is added to it here
        return cls

    return deco


def _load_builtins() -> None:
    global _loaded
    if not _loaded:
        _loaded = True
        for mod in _BUILTIN_MODULES:
            try:
                importlib.import_module(mod)
            except ModuleNotFoundError as exc:  # tolerated only while a module is not written yet
                if exc.name != mod:
                    raise


def _entry_points() -> dict[str, metadata.EntryPoint]:
    try:
        eps = metadata.entry_points(group=ENTRY_POINT_GROUP)
    except Exception:  # broken metadata must not break the built-ins
        return {}
    return {ep.name: ep for ep in eps}


def available() -> list[str]:
    """Names of the built-in and installed controllers, sorted."""
    _load_builtins()
    return sorted(set(_REGISTRY) | set(_entry_points()))


def get(name: str) -> type:
    """The controller class registered as ``name``.

    Raises
    ------
    ControllerError
        Unknown name; the message lists the valid ones.
    """
    _load_builtins()
    if isinstance(name, str) and name in _REGISTRY:
        return _REGISTRY[name]
    eps = _entry_points()
    if isinstance(name, str) and name in eps:
        try:
            cls = eps[name].load()
        except Exception as exc:
            raise ControllerError(f"controller {name!r} (entry point {eps[name].value}) failed to "
                                  f"load: {type(exc).__name__}: {exc}") from exc
        _REGISTRY.setdefault(name, cls)
        return cls
    raise ControllerError(f"unknown controller {name!r}; available: {', '.join(available())}")


# ---------------------------------------------------------------------- the seed protocol
def takes_seed(cls: type) -> bool:
    """Whether the controller class takes a keyword parameter ``seed`` (the seed protocol).

    Examples
    --------
    >>> takes_seed(get("barrier-actor-critic"))
    True
    >>> class NoDraws:
    ...     def __init__(self, *, gain: float = 1.0) -> None: ...
    >>> takes_seed(NoDraws)
    False
    """
    try:
        params = inspect.signature(cls).parameters.values()
    except (TypeError, ValueError):
        return False
    return any(p.name == "seed" and p.kind in (inspect.Parameter.KEYWORD_ONLY,
                                               inspect.Parameter.POSITIONAL_OR_KEYWORD)
               for p in params)


def seeded_params(cls: type, params: Any, seed: int | None) -> dict[str, Any]:
    """The parameters to build ``cls`` with in a run whose seed is ``seed``.

    ``seed`` is passed as the controller's ``seed`` parameter when the class takes one
    (:func:`takes_seed`) and ``params`` does not set it; ``params`` is otherwise unchanged.
    (An explicit ``--seed`` has already replaced every ``seed`` in the mission's parameters:
    see :func:`ltlplan.execute.apply_overrides`.)

    Examples
    --------
    >>> cls = get("barrier-actor-critic")
    >>> seeded_params(cls, {"Q": 800}, 7)
    {'Q': 800, 'seed': 7}
    >>> seeded_params(cls, {"seed": 3}, 7)
    {'seed': 3}
    """
    out = dict(params)
    if seed is not None and "seed" not in out and takes_seed(cls):
        out["seed"] = int(seed)
    return out


def seed_stream(seed: int, stream: int) -> np.random.Generator:
    """An independent random generator number ``stream`` of the controller seed ``seed``.

    Streams of one seed are statistically independent of each other and of
    ``np.random.default_rng(seed)`` (``numpy.random.SeedSequence`` spawn keys).

    Examples
    --------
    >>> a = seed_stream(0, 1).uniform(size=3)
    >>> bool((a == seed_stream(0, 1).uniform(size=3)).all()), bool((a == seed_stream(1, 1).uniform(size=3)).any())
    (True, False)
    """
    return np.random.default_rng(np.random.SeedSequence(int(seed), spawn_key=(int(stream),)))
