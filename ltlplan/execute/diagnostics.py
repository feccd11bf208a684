"""What a run says about itself beyond its verdict: targets the input cannot hold (warnings
before the run), why a stage timed out, and the short texts of states, letters and stages.

Examples
--------
>>> fmt_vec([1.0, 0.5]), fmt_letter(frozenset({"b", "a"}))
('[1, 0.5]', '{a, b}')
"""

from __future__ import annotations

import numpy as np

from ..control.feedforward import steady_input
from ..results.stats import stage_goal

__all__ = ["unreached_modes", "holding_hint", "critic_history", "fmt_vec", "fmt_letter",
           "stage_name"]


def unreached_modes(mission, stages) -> list[str]:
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
            out.append(f"stage {st.index} ({name} at {fmt_vec(z)}): the linearisation there has "
                       f"modes the input cannot stabilise (eigenvalue(s) {lams} of df/dx with "
                       f"rank [A - lambda I, g(z)] < {n}; {why}); the LQR warm start cannot hold "
                       "this target; check system.g (and system.f) if that is not intended")
    return out


def holding_hint(system, lam: float | None, stage, t: float) -> str:
    """Why a stage may never reach its goal: holding the reference needs an input beyond the
    controller's bound (``|u_d,j| >= lambda`` with ``u_d = g(z)^+ (h(z) - f(z))`` exact at the
    reference, ``z`` at ``t``; ``lam`` the controller's input bound); ``""`` when it does not, or when that cannot be said."""
    ref = getattr(stage, "reference", None)
    if lam is None or ref is None or not hasattr(ref, "sample") or not hasattr(ref, "h"):
        return ""
    try:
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


def critic_history(ch, t: np.ndarray):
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


def fmt_vec(x) -> str:
    return "[" + ", ".join(f"{float(v):.4g}" for v in np.asarray(x).reshape(-1)) + "]"


def fmt_letter(letter) -> str:
    return "{" + ", ".join(sorted(letter)) + "}"


def stage_name(stage) -> str:
    goal = stage_goal(stage)
    g = f", goal {goal}" if goal is not None else ""
    return f"{stage.source} -> {stage.target}{g}"
