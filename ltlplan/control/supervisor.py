"""The Simplex supervisor (Seto, Krogh, Sha & Chutinan, ACC 1998; Sha 2001): which actor is
applied, the learned one or the verified backup (the LQR warm start).

At a sample the learned actor is *certified* on the critic's extrapolation points around the
state (:meth:`SimplexSupervisor.certificate`: the relative Bellman RMS of the actor and of the
critic's greedy policy, and the decrease ``delta_i / r_i``) and measured against the backup on
the model (:meth:`SimplexSupervisor.cheaper`, a safe-policy-improvement test); it takes over
when both pass with the switch-on margins and hands back when they fail the looser margins to
stay on (hysteresis), or near a face.  :meth:`SimplexSupervisor.deploy` is the fresh decision at
the end of a run (the policy deployed after it).

The supervisor reads the critic engine only through ``points(X)``, ``evaluate(Xp, th_u[, th_c,
policy])`` and ``rollout_cost(Xp, weights, horizon)``
(:class:`~ltlplan.control.critic.CriticEngine`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Callable

import numpy as np

from .state import Held

__all__ = ["SimplexSupervisor", "PerformanceCache"]


@dataclass(eq=False)
class PerformanceCache:
    """The last performance check: its time, whether it was the test to stay on, its verdict."""

    t: float | None = None
    keep: bool | None = None
    ok: bool = False
    why: str = ""


@dataclass(eq=False)
class SimplexSupervisor:
    """Decides at each sample whether ``held.th_app`` is the learned actor or the backup.

    Parameters
    ----------
    engine : CriticEngine
        The critic's engine (extrapolation points, Bellman residuals, model rollouts).
    th_backup : ndarray
        The backup's actor weights.
    held : Held
        The simulation's held state (``held.mode`` is switched here).
    certify_tol : float
        Relative Bellman RMS to switch on (``2 certify_tol`` to stay on).
    horizon : float
        Seconds of the performance check (0: none).
    s_back : float
        Largest barrier coordinate at which the learned actor may be applied.
    identity : bool
        No safe set (no margin condition).
    sbar_max : callable
        ``y -> max |s_i|`` over the barrier rows.

    Examples
    --------
    The switch's hysteresis with a fake engine whose certificate is a given residual:

    >>> import numpy as np
    >>> from types import SimpleNamespace
    >>> eng = SimpleNamespace(points=lambda X: np.zeros((3, 2)),
    ...                       evaluate=lambda Xp, th, *a, **k: (np.zeros((3, 1)), np.ones(3), None, None))
    >>> held = SimpleNamespace(mode="backup")
    >>> sup = SimplexSupervisor(eng, np.zeros(1), held, certify_tol=0.1, horizon=0.0, s_back=3.0,
    ...                         identity=True, sbar_max=None)
    >>> sup.switch(0.0, None, np.zeros(2), np.zeros(1), np.zeros(1)); held.mode
    'backup'
    >>> sup.certificate(np.zeros(2), np.zeros(1), np.zeros(1))   # delta = r: rel 1, dec 1
    (1.0, 1.0, 1.0)
    """

    engine: Any
    th_backup: np.ndarray
    held: Held
    certify_tol: float
    horizon: float
    s_back: float
    identity: bool
    sbar_max: Callable[[np.ndarray], float] | None
    #: the relative cost margin of the performance check (2x to stay on)
    perf_tol: float = 1e-3
    #: seconds between two performance checks with the same verdict
    perf_every: float = 0.5
    cache: PerformanceCache = field(default_factory=PerformanceCache)
    n_checks: int = 0
    log: list = field(default_factory=list)          # (time, "learned" | "backup", reason)

    def certificate(self, X: np.ndarray, th_u: np.ndarray, th_c: np.ndarray) -> tuple[float, float, float]:
        """(relative Bellman RMS of the actor, of the critic's greedy policy, max_i (delta_i / r_i))
        at the extrapolation points around X: delta_i / r_i <= 1/2 is V' <= gamma V - r/2."""
        eng = self.engine
        Xp = eng.points(X)  # the diagnostics' points (one cached evaluation serves both)
        om_a, r_a, _, _ = eng.evaluate(Xp, th_u)
        d_a = om_a @ th_c + r_a
        om_g, r_g, _, _ = eng.evaluate(Xp, th_c, th_c, policy="critic")
        d_g = om_g @ th_c + r_g
        ra, rg = float(np.sqrt(np.mean(r_a * r_a))), float(np.sqrt(np.mean(r_g * r_g)))
        if not (ra > 0 and rg > 0):
            return math.inf, math.inf, math.inf
        rel_a = float(np.sqrt(np.mean(d_a * d_a))) / ra
        rel_g = float(np.sqrt(np.mean(d_g * d_g))) / rg
        dec = float(np.max(d_a / np.maximum(r_a, 1e-12 * ra)))
        return rel_a, rel_g, dec

    def cheaper(self, t: float, X: np.ndarray, th_u: np.ndarray, keep: bool) -> tuple[bool, str]:
        """The performance check of the switch (safe policy improvement): the discounted cost of
        the learned actor's and of the backup's closed loop over ``horizon`` seconds from
        X and its extrapolation points, integrated on the model; the learned actor passes where it
        is cheaper in total and at X (by ``perf_tol`` to switch on; within ``2 perf_tol`` to stay on).
        Evaluated at most once every ``perf_every`` seconds per mode (the verdict is kept between)."""
        c = self.cache
        if c.t is not None and c.keep == keep and t - c.t < self.perf_every:
            return c.ok, c.why
        eng, perf_h = self.engine, self.horizon
        Xp = np.concatenate([X[None, :], eng.points(X)])
        Ja, Jb = eng.rollout_cost(Xp, [th_u, self.th_backup], perf_h)
        fin = np.isfinite(Jb)
        tol = self.perf_tol * (2.0 if keep else 1.0)
        if not fin[0] or not np.any(fin):
            ok, why = keep, "backup's cost not finite"
        else:
            sa, sb = float(np.sum(Ja[fin])), float(np.sum(Jb[fin]))
            # at the state itself within tol of the larger of its cost and the points' mean
            # (the state can sit where both costs vanish)
            slack = tol * max(float(Jb[0]), sb / int(np.sum(fin)))
            ok = bool(np.isfinite(sa) and sa <= (1.0 + (tol if keep else -tol)) * sb
                      and Ja[0] <= Jb[0] + slack)
            why = (f"model cost over {perf_h:g} s: learned/backup {sa / max(sb, 1e-300):.4g} (points), "
                   f"{Ja[0]:.4g} vs {Jb[0]:.4g} (state)")
        # a pass of the stricter switch-on test also passes the test to stay on
        c.t, c.keep, c.ok, c.why = float(t), keep or ok, ok, why
        self.n_checks += 1
        return ok, why

    def margin_ok(self, y: np.ndarray) -> bool:
        """Far enough from every face for the learned actor (``max |s_i| < s_back``)."""
        return self.identity or self.sbar_max(y) < self.s_back  # type: ignore[misc]

    def switch(self, t: float, y: np.ndarray, X: np.ndarray, th_u: np.ndarray, th_c: np.ndarray,
               force: bool = False) -> None:
        """Decide at a sample whether the learned actor or the LQR backup is applied."""
        held, cert_tol, s_back = self.held, self.certify_tol, self.s_back
        if not (np.all(np.isfinite(th_u)) and np.all(np.isfinite(th_c))):
            ok_on = ok_keep = False
            why = "non-finite weights"
        else:
            rel_a, rel_g, dec = self.certificate(X, th_u, th_c)
            margin_ok = self.margin_ok(y)
            ok_on = margin_ok and rel_a <= cert_tol and rel_g <= cert_tol and dec <= 0.5
            ok_keep = margin_ok and rel_a <= 2 * cert_tol and rel_g <= 2 * cert_tol and dec <= 1.0
            why = (f"relative Bellman RMS {rel_a:.3g} (actor), {rel_g:.3g} (greedy), "
                   f"max delta/r {dec:.3g}" + ("" if margin_ok else f", |s| >= {s_back:g}"))
            # the certificate says the learned actor is stabilising; the performance check
            # that it is cheaper than the backup (only where a switch is considered)
            if self.horizon > 0 and (ok_on if held.mode == "backup" else ok_keep):
                if force:
                    self.cache.t = None
                ok_p, why_p = self.cheaper(t, X, th_u, held.mode == "learned")
                why += "; " + why_p
                if held.mode == "backup":
                    ok_on = ok_p
                else:
                    ok_keep = ok_p
        if held.mode == "backup" and ok_on:
            held.mode = "learned"
            self.log.append((float(t), "learned", why))
        elif held.mode == "learned" and not ok_keep:
            held.mode = "backup"
            self.log.append((float(t), "backup", why))

    def deploy(self, t: float, y: np.ndarray, Xf: Callable[[], np.ndarray], th_u: np.ndarray,
               th_c: np.ndarray, safety_stop: bool) -> tuple[str, str]:
        """The policy deployed after the run, ``("learned" | "backup", note)``: a fresh decision
        at the final state.  The learned actor is deployed where it is measurably cheaper than
        the backup (the performance check, switch-on margin) and decreases V at every point
        (V' <= gamma V); the Bellman RMS tolerance, which gates the switch during the run, is
        not required here: the cost comparison is the direct test of what the deployment is for.
        ``Xf()``: the final sample (evaluated only where the state is finite)."""
        ok = not safety_stop and bool(np.all(np.isfinite(y)) and np.all(np.isfinite(th_u)))
        why = "the run ended in a safety stop or with non-finite values"
        if ok:
            X = Xf()
            dec = self.certificate(X, th_u, th_c)[2]
            ok = self.margin_ok(y) and dec <= 1.0
            why = f"max delta/r {dec:.3g}"
            if ok and self.horizon > 0:
                self.cache.t = None
                ok, why_p = self.cheaper(t, X, th_u, False)
                why += "; " + why_p
        return ("learned" if ok else "backup",
                f"simplex: deployed after the run: the {'learned actor' if ok else 'LQR backup'} ({why})")
