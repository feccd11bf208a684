"""The actor-critic's simulation: one loop integrates the plant, the reference, the critic and
the cost, locates the event as the first armed condition crossing zero, calls the parts
(:mod:`~ltlplan.control.triggers`, :mod:`~ltlplan.control.holds`,
:mod:`~ltlplan.control.supervisor`) and records.
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import ControllerDivergedError, ControllerError
from .base import LearningResult, Monitor, event_aware
from .basis import QuadraticBasis
from .critic import CriticEngine, convergence, gradient_rate
from .holds import FaceGuard, PracticalZone, PredictedHold, Prediction, SlidingHold
from .integrate import _P as _DP_P
from .integrate import DormandPrince
from .plant import PlantModel
from .setup import Setup
from .state import Held, StepOutputs
from .supervisor import SimplexSupervisor
from .triggers import TriggerContext, get_trigger, resolve_trigger

__all__ = ["Simulation", "simulate"]


def _root(fun, a: float, b: float, fa: float, fb: float, xtol: float) -> float:
    """Illinois (modified regula falsi) root of ``fun`` on ``[a, b]`` with ``fa < 0 < fb``;
    returns the left end of the final bracket's right point so that ``fun(root) >= 0``."""
    side = 0
    for _ in range(60):
        if b - a <= xtol:
            break
        c = b - fb * (b - a) / (fb - fa)
        if not a < c < b:
            c = 0.5 * (a + b)
        fc = fun(c)
        if fc >= 0.0:
            b, fb = c, fc
            if side == 1:
                fa *= 0.5
            side = 1
        else:
            a, fa = c, fc
            if side == -1:
                fb *= 0.5
            side = -1
    return b


def _partial_record(rec_t, rec_y, rec_u, events, T, i_s: slice, i_z: slice, m: int) -> dict:
    """What a run recorded before it stopped (``t, x, z, u, event_times``), for the report."""
    if not rec_t:
        return {}
    Y = np.asarray(rec_y)
    with np.errstate(all="ignore"):
        return {"t": np.asarray(rec_t, float), "x": T.to_x(Y[:, i_s]), "z": Y[:, i_z].copy(),
                "u": np.asarray(rec_u, float).reshape(-1, m),
                "event_times": np.asarray(events, float)}


def _dense_x(stepper: DormandPrince, T, i_s: slice, t_prev: float, t: float):
    """The accepted step's quartic interpolant on ``[t_prev, t]``, in plant coordinates:
    ``fn(ts) -> (len(ts), n)`` (the monitor's ``dense`` argument, see :func:`event_aware`)."""
    if stepper.K is None or stepper._y is None:  # pragma: no cover - called after a step
        raise ControllerError("internal: dense output before the first solver step")
    K, t0, h, y0 = stepper.K.copy(), stepper._t, stepper._h, stepper._y.copy()
    KP = K.T @ _DP_P

    def fn(ts: np.ndarray) -> np.ndarray:
        w = (np.asarray(ts, float) - t0) / h
        Y = y0[None, :] + h * (np.stack([w, w * w, w ** 3, w ** 4], axis=1) @ KP.T)
        return T.to_x(Y[:, i_s])

    return fn


class Simulation:
    """One run of the actor-critic (``learn`` or ``run``): the parts, built once, and the loop.

    The state vector is ``y = [s; z; theta_c; Gamma; J; eta]`` (barrier coordinates, the
    reference, the critic's weights, the least-squares gain, the cost, the dynamic trigger's
    filter).  :meth:`run` integrates it with the adaptive Dormand-Prince stepper; after every
    accepted step the event is located as the first crossing of zero of :meth:`trig` (the armed
    conditions: the rule of :mod:`~ltlplan.control.triggers` or the hold that replaces it, with
    the sliding hold's and the face guard's), at a face the run stops, and :meth:`event` takes
    the sample: the actor's update, the Simplex decision, the holds, the rule's arming.
    """

    def __init__(self, S: Setup, x0: np.ndarray, t0: float, duration: float, th_c0: np.ndarray,
                 th_u0: np.ndarray, *, learning: bool, explore, explore_off: float | None,
                 monitor: Monitor | None, predict: PredictedHold | None = None) -> None:
        self.S, self.learning, self.explore, self.explore_off = S, learning, explore, explore_off
        self.th_c0 = th_c0
        self.monitor = event_aware(monitor)  # called as monitor(t, x, event)
        self.ctrl = ctrl = S.ctrl
        self.T = T = S.T
        k, n, m, p = S.k, S.n, S.m, S.basis.size
        self.k, self.n, self.m = k, n, m
        self.ident = T.identity
        self.kb = k if self.ident else T.k_barrier  # barrier rows come first; the rest are identity rows
        self.gamma1, self.lam = S.gamma1, S.lam
        self.alpha = float(ctrl.critic_rate) if learning else 0.0
        self.alpha_u = alpha_u = float(ctrl.actor_rate) if learning else 0.0
        self.pull = pull = float(ctrl.actor_pull)
        self.basis = S.basis
        self.sampling = sampling = S.sampling
        self.continuous = sampling == "continuous"
        self.critic_actor = S.actor_kind == "critic"
        # the actor's pull: in weight space when the actor shares the critic's weights, else towards
        # the least-squares fit of the critic's policy at the sample and the extrapolation points
        self.pull_on = learning and alpha_u > 0.0 and pull > 0.0
        self.notes = list(S.notes)
        self.t0, self.t_end = t0, t0 + duration
        # the loop's sampling state
        self.period = float(ctrl.period)
        self.dwell = float(ctrl.min_dwell)
        self.next_sample = t0 + self.period
        self.tol_t = 1e-12 * max(1.0, abs(self.t_end))
        self.n_dwell = 0
        self.s_max = float(ctrl.s_max)
        self.zero_m = np.zeros(m)
        self.s0 = s0 = T.to_s(x0)
        self.z0 = z0 = np.asarray(S.problem.reference.sample(t0), dtype=float)
        X0 = np.concatenate((s0 - T.to_s(z0), T.to_s(z0)))
        self.eng = eng = CriticEngine(S, X0, learning=learning and self.alpha > 0.0)
        self.ext = eng.active
        eng.t_vi_end = t0 + float(eng.spec.vi_time)
        ng = eng.size
        self.i_s, self.i_z, self.i_th = slice(0, k), slice(k, k + n), slice(k + n, k + n + p)
        self.i_G, self.i_J = slice(k + n + p, k + n + p + ng), k + n + p + ng
        self.i_eta = self.i_J + 1                    # the dynamic trigger's filter state
        self.ff = S.feedforward
        # the plant in barrier coordinates, its input map and cost (ltlplan.control.plant)
        self.PM = PM = PlantModel(S)
        # hold "reference" (Lunze & Lehmann 2010): only the sampled error e_k is held; the policy is
        # evaluated at X~(t) = [e_k; z_s(t)], the reference generated by the exosystem model
        self.hold_ref = hold_ref = (not self.continuous) and ctrl.hold == "reference"
        # ---- Simplex (Seto et al. 1998): the LQR backup is applied until the learned actor is certified
        self.th_b = th_b = S.backup_weights()
        # held (sampled) quantities (ltlplan.control.state); with feedforward u = u_d(z) + mu,
        # mu = lam_mu tanh(v / lam_mu); u_c, R_c: the learned actor's held input and cost (the critic
        # evaluates that policy); they differ from u, R (the applied ones) only while the Simplex
        # backup is applied
        self.held = held = Held.initial(th_u0, m, k, self.lam, t0, th_b)
        self.events = [t0]               # the sample times (the trigger's horizon reads them)
        self.perf_h = float(ctrl.certify_horizon)
        self.ev_backup: list = []
        self.ev_L: list = []
        self.ev_v: list = []
        self.ev_sig: list = []
        self.ev_guard: list = []
        self.ev_rule: list = []
        self.ev_e: list = []
        self.ev_pm: list = []
        self.aux = StepOutputs(self.zero_m, self.zero_m, 0.0)
        self.quad_actor = self.critic_actor and isinstance(self.basis, QuadraticBasis)
        self._parts(ctrl, predict, learning)
        self.rec_t: list = []
        self.rec_y: list = []
        self.rec_u: list = []
        self.rec_uh: list = []
        self.rec_thu: list = []
        self.rec_ec: list = []
        self.rec_diag: list = []

    def _parts(self, ctrl, predict: PredictedHold | None, learning: bool) -> None:
        """The event rule, the holds and the supervisor of this run."""
        S, PM, held, lam, sampling = self.S, self.PM, self.held, self.lam, self.sampling
        # ---- the trigger (docs/theory/trigger.md "How the trigger is derived"; ltlplan.control.triggers)
        guard_on = (ctrl.safety_guard is not None) and (not self.ident) and sampling == "event" and lam is not None
        s_guard = float(ctrl.safety_guard) if guard_on and ctrl.safety_guard is not None else math.inf
        lam_guard = float(lam) if guard_on and lam is not None else 0.0  # guard_on needs an input bound
        s_release = s_guard - 1.0
        s_fade0 = s_guard - 2.0
        self.s_guard = s_guard
        self.sig2 = sig2 = float(ctrl.model_decrease)
        self.dyn_on = dyn_on = sampling == "event" and ctrl.dynamic_theta is not None and lam is not None
        dyn_theta = float(ctrl.dynamic_theta) if dyn_on and ctrl.dynamic_theta is not None else math.inf
        self.dyn_rate = float(ctrl.dynamic_rate)
        tol = getattr(S.problem, "tolerance", None)
        tol_f = float(tol) if tol is not None else 0.0
        pfrac = float(ctrl.practical_fraction)
        practical = sampling == "event" and tol is not None and pfrac > 0 and S.qmin > 0
        # the event rule (ltlplan.control.triggers; "auto": resolve_trigger)
        trig_ctx = TriggerContext(PM, held, self.held_live, self.events, gamma1=self.gamma1,
                                  beta=float(ctrl.beta), floor=float(ctrl.trigger_floor),
                                  hold_ref=self.hold_ref, model_decrease=sig2, dyn_on=dyn_on,
                                  dyn_theta=dyn_theta, i_eta=self.i_eta, explore=self.explore,
                                  lipschitz=ctrl.lipschitz, lipschitz_safety=float(ctrl.lipschitz_safety),
                                  max_step=float(ctrl.max_step))
        self.trigger_rule = get_trigger(resolve_trigger(ctrl.trigger, not learning or S.admissible_start))(trig_ctx)
        # ---- the sliding hold (equivalent control; V. Utkin, Sliding Modes in Control and
        # Optimization, Springer 1992, ch. 2): see docs/theory/holds.md "Events that chatter"
        # deployment only: the hold's excess cost at the sample is budgeted with the model rule's
        # identity, which needs V to be the held actor's value (assumption (a): after learning)
        self.slide_on = bool(ctrl.sliding_hold) and sampling == "event" and lam is not None and not learning
        self.slider = SlidingHold(PM, held, model_decrease=sig2, s_fade0=s_fade0)
        # ---- the model-based hold (ltlplan.control.holds.predicted), the practical zone and the
        # face guard (ltlplan.control.holds)
        pred_on = predict is not None and sampling == "event" and not learning
        self.prediction = (Prediction(predict, PM, held, t_end=self.t_end, min_dwell=float(ctrl.min_dwell),
                                      s_release=s_release if guard_on else None)
                           if pred_on and predict is not None else None)
        self.zone = PracticalZone(PM, held, on=practical, tolerance=tol_f, fraction=pfrac, qmin=S.qmin,
                                  t_end=self.t_end, min_dwell=float(ctrl.min_dwell), hold_ref=self.hold_ref)
        self.guard = FaceGuard(PM, held, s_guard=s_guard, lam=lam_guard) if guard_on else None
        s_back = (s_guard - 2.0) if guard_on else 3.0
        # the Simplex supervisor (ltlplan.control.supervisor): the learned actor or the LQR backup
        th_b = self.th_b
        self.sup = SimplexSupervisor(self.eng, th_b, held, certify_tol=float(ctrl.certify_tol),
                                     horizon=self.perf_h, s_back=s_back, identity=self.ident,
                                     sbar_max=PM.sbar_max) if th_b is not None else None
        self.simplex_log = self.sup.log if self.sup is not None else []

    # ------------------------------------------------------------------ the vector field
    def held_live(self, X, z):
        """``(v, u, R, u_c, R_c, ud, lam_mu)`` of the held policy now.  ``hold="state"`` (and
        the safeguard's push-back): the values sampled at the event.  ``hold="reference"``: the
        held actor at ``[e_k; z_s(t)]`` with ``u_d(z(t))`` and ``lambda - |u_d(z(t))|``."""
        held = self.held
        if not held.follow:   # the values sampled at the event
            return held.v, held.u, held.R, held.u_c, held.R_c, held.ud, held.lam
        PM = self.PM
        applied, Rcost, v_tilde = PM.applied, PM.Rcost, PM.v_tilde
        Xt = np.concatenate((held.e, X[self.k:]))
        ud = PM.ud_of(z) if self.ff else self.zero_m
        lv = PM.lam_of(ud)
        v = v_tilde(Xt, held.th_app, held.Pa)
        u = applied(v, ud, lv)
        R = Rcost(v, lv)
        if held.th_app is held.th_u:
            return v, u, R, u, R, ud, lv
        v_c = v_tilde(Xt, held.th_u, held.Pc)
        return v, u, R, applied(v_c, ud, lv), Rcost(v_c, lv), ud, lv

    def _continuous_policy(self, X, z, G):
        """``(v, u, R, u_c, R_c, ud, lam_mu)`` of the actor evaluated at the state (continuous sampling)."""
        S, PM, held, k, gamma1, basis = self.S, self.PM, self.held, self.k, self.gamma1, self.basis
        applied, Rcost = PM.applied, PM.Rcost
        Ga = np.zeros((2 * k, self.m))
        Ga[:k] = G
        th_a = held.th_app
        if self.critic_actor:
            v_hat = -(basis.input_features(X, Ga) @ th_a) / (2.0 * gamma1)
        else:
            v_hat = S.actor_features(X, Ga) @ th_a
        ud = PM.ud_of(z) if self.ff else self.zero_m
        lv = PM.lam_of(ud)
        u_hat = applied(v_hat, ud, lv)
        R_hat = Rcost(v_hat, lv)
        if th_a is held.th_u:
            u_c, R_c = u_hat, R_hat
        else:  # Simplex backup applied: the critic still evaluates the learned actor
            th_l = held.th_u
            v_c = (-(basis.input_features(X, Ga) @ th_l) / (2.0 * gamma1) if self.critic_actor
                   else S.actor_features(X, Ga) @ th_l)
            u_c = applied(v_c, ud, lv)
            R_c = Rcost(v_c, lv)
        return v_hat, u_hat, R_hat, u_c, R_c, ud, lv

    def rhs(self, t, y):
        """``y'``: the plant under the applied input, the reference, the critic's law, the cost."""
        PM, held, explore, continuous, eng = self.PM, self.held, self.explore, self.continuous, self.eng
        applied, Rcost = PM.applied, PM.Rcost
        i_s, i_z, i_th, i_G, i_J, i_eta = self.i_s, self.i_z, self.i_th, self.i_G, self.i_J, self.i_eta
        s = y[i_s]
        z = y[i_z]
        F, G, zsd, e, X, hz = PM.plant_terms(s, z)
        if continuous:
            v_hat, u_hat, R_hat, u_c, R_c, ud, lv = self._continuous_policy(X, z, G)
        elif self.prediction is not None and held.pred is not None:
            v_hat, u_hat, R_hat, u_c, R_c, ud, lv = self.prediction.live(t)
        else:
            v_hat, u_hat, R_hat, u_c, R_c, ud, lv = self.held_live(X, z)
        if continuous or held.follow or held.pred is not None:
            v_base = v_hat
        else:
            v_base = held.v_app
        if explore is not None and held.sigma > 0.0:
            v_app = v_base + held.sigma * explore(t)
            u = applied(v_app, ud, lv)
            R_app = Rcost(v_app, lv)
        elif continuous or not held.guard:
            u, R_app = u_hat, R_hat
        else:  # the safeguard pushes back with the whole bound
            u, R_app = PM.sat(v_base, self.lam), Rcost(v_base, self.lam)
        sdot = F + G @ u
        Q_diag = PM.Q_diag
        eQe = float(Q_diag @ (e * e)) if Q_diag is not None else float(e @ PM.Qm @ e)
        out = np.empty_like(y)
        out[i_s] = sdot
        out[i_z] = hz
        th = y[i_th]
        Xd = np.concatenate((F + G @ u_c - zsd, zsd))
        om = PM.omega_of(X, Xd)
        ec = float(th @ om) + eQe + R_c
        if self.ext:
            if eng.phase == "vi":
                out[i_th] = eng.rates_vi(X, th)
                out[i_G] = 0.0
            else:
                out[i_th], out[i_G] = eng.rates(X, om, ec, th, y[i_G], held.th_u)
        elif self.alpha > 0.0:
            out[i_th] = gradient_rate(self.alpha, ec, om)
        else:
            out[i_th] = 0.0
        out[i_J] = eQe + R_app
        if self.dyn_on:  # Girard's filter of the trigger's slack: eta' = -rate eta + slack
            out[i_eta] = -self.dyn_rate * y[i_eta] + (
                self.filter_slack(t, y, X, e, R_hat))
        else:
            out[i_eta] = 0.0
        aux = self.aux
        aux.u, aux.u_hat, aux.ec = u, u_hat, ec
        return out

    def filter_slack(self, t, y, X, e, R_hat):
        """The input of Girard's filter: the armed rule's slack; ``0`` under the model-based
        hold (its own trigger), ``sigma (q_f - e^T Q e)`` in the practical zone (unless the rule
        keeps its slack there)."""
        held = self.held
        tr = held.trigger
        if tr is not None and held.pred is None and (tr.slack_in_zone or not held.ball):
            return tr.slack(t, y, X, e, R_hat)
        if held.pred is not None:
            return 0.0      # the model-based hold has its own trigger (trig)
        return self.zone.slack(e, self.sig2)

    # ------------------------------------------------------------------ the armed conditions
    def trig(self, t, y):
        """The armed conditions' maximum (``> 0``: an event): the rule, or the hold that
        replaces it (the prediction's tube, the zone, the guard's push-back), with the sliding
        hold's and the face guard's."""
        held, guard = self.held, self.guard
        if held.pred is not None:
            assert self.prediction is not None  # held.pred is set by the prediction only
            g_ = self.prediction.condition(t, y)
            return max(g_, guard.condition(y)) if guard is not None else g_
        X, e = self.PM.X_at(y)
        d = held.X - X
        dd = float(d @ d)
        if guard is not None and held.guard:
            return guard.active_condition(y, dd)
        if self.hold_ref:  # the held policy follows the reference: the gap is the error's alone
            d = held.e - e
            dd = float(d @ d)
        if held.ball:
            g_ = self.zone.condition(e)       # the zero-error input until e leaves the ellipsoid
        else:
            g_ = held.trigger.condition(t, y, X, e, dd)
        if held.slide is not None:
            # the sliding hold is kept while the error's cost does not grow above its sample's
            g_ = max(g_, self.slider.condition(e))
        if guard is not None:
            g_ = max(g_, guard.condition(y))
        return g_

    def wall(self, y):
        """``> 0``: a barrier coordinate is beyond ``s_max`` (on a face)."""
        return self.PM.sbar_max(y) - self.s_max

    # ------------------------------------------------------------------ the sample
    def _actor_update(self, t, y, X):
        """The actor's jump at a sample (learning): the paper's normalised step towards the
        critic's policy, then the pull towards the critic's weights."""
        S, held, eng, i_th, alpha_u = self.S, self.held, self.eng, self.i_th, self.alpha_u
        th_u = held.th_u
        Ga = S.G_aug(X)
        Psi = S.actor_features(X, Ga)
        target = (Psi if self.critic_actor else S.critic_features(X, Ga)) @ y[i_th]
        if self.ext:
            th_u = eng.actor_step(X, th_u, y[i_th], alpha_u, Psi, target)
        else:
            err = Psi @ th_u - target
            nrm = float(np.linalg.eigvalsh(Psi @ Psi.T).max()) if self.m > 1 else float(Psi[0] @ Psi[0])
            th_u = th_u - (alpha_u / (1.0 + nrm)) * (Psi.T @ err)
        dt = t - held.t_a
        if self.pull_on and dt > 0.0:
            # the pull towards the critic (Vamvoudakis & Lewis 2010; Kamalapurkar, Walters &
            # Dixon 2016): th_u' = -k (th_u - th_c), integrated exactly over the time since
            # the actor's last update with th_c at its current value
            pull = self.pull
            w = math.exp(-pull * dt) if math.isfinite(pull) else 0.0
            if self.critic_actor:
                th_u = y[i_th] + w * (th_u - y[i_th])
            else:  # th_u' = -k M^+ grad E_u over the points: the same flow towards the LS fit
                th_u = eng.actor_step(X, th_u, y[i_th], 1.0 - w, Psi, target)
        held.th_u = th_u

    def event(self, t, y):
        """A sample: the actor's update, the Simplex decision and (sampled holds) the held input."""
        X, _ = self.PM.X_at(y)
        held = self.held
        if self.learning and self.alpha_u > 0.0:
            self._actor_update(t, y, X)
        th_u = held.th_u
        held.t_a = t
        held.X = X
        if self.sup is not None:
            self.sup.switch(t, y, X, th_u, y[self.i_th])
            self.ev_backup.append(held.mode == "backup")
        th_a = held.th_app = self.th_b if held.mode == "backup" else th_u
        if not self.continuous:
            self._hold(t, y, X, th_u, th_a)

    def _hold(self, t, y, X, th_u, th_a):
        """What is held until the next sample: the prediction, the zone or the sampled policy
        (the sliding hold's), the armed rule, the guard's push-back; recorded per sample."""
        S, PM, held, k, basis, sampling = self.S, self.PM, self.held, self.k, self.basis, self.sampling
        applied, Rcost = PM.applied, PM.Rcost
        held.ball = False
        held.pred = None
        if self.quad_actor:   # v = -G^T (P X~)_{1..k} / gamma1 (the reference hold, the model rule)
            assert isinstance(basis, QuadraticBasis) and th_a is not None  # quad_actor: quadratic basis
            held.Pa = basis.matrix(th_a)[:k].copy()
            held.Pc = None if th_a is th_u else basis.matrix(th_u)[:k].copy()
        # the model-based hold where its prediction is certified; else the zone, else the rule
        pm = self.prediction.sample(t, y) if self.prediction is not None else None
        if sampling == "event" and held.pred is None:
            self.zone.sample(t, y, X)
        # inside the practical ellipsoid the zero-error input is held (a dead zone on e_s)
        Xv = np.concatenate((np.zeros(k), X[k:])) if held.ball else X
        held.e = Xv[:k].copy()
        Psi_a = S.actor_features(Xv)
        v = Psi_a @ th_a
        ud = PM.ud_of(y[self.i_z]) if self.ff else self.zero_m
        lv = PM.lam_of(ud)
        if self.slide_on and self.trigger_rule.sliding and not held.ball and held.pred is None:
            v = self.slider.sample(y, X, v, ud, lv)
        else:
            held.slide = None
        held.v, held.R, held.ud, held.lam = v, Rcost(v, lv), ud, lv
        held.u = applied(v, ud, lv)
        if th_a is th_u:
            held.u_c, held.R_c = held.u, held.R
        else:
            v_c = Psi_a @ th_u
            held.u_c, held.R_c = applied(v_c, ud, lv), Rcost(v_c, lv)
        if sampling == "event" and not held.ball and held.pred is None:
            held.trigger = self.trigger_rule
            self.trigger_rule.arm(t, y, X, Xv, th_a)
        # safeguard: near a face, push back; exploration fades out before that
        v_app = v
        sig = 1.0
        if self.guard is not None:
            v_g, sig = self.guard.sample(y)
            if v_g is not None:
                held.pred, pm = None, None
                v_app = v_g
        held.v_app, held.sigma = v_app, sig
        # the held input follows the reference only if it moves (h(z_k) = 0: z stays at z_k,
        # and the generated input is the sampled one)
        if held.guard:
            held.slide = None
        held.follow = (self.hold_ref and not held.guard and held.slide is None
                       and bool(np.any(PM.hfun(y[self.i_z]))))
        self.ev_L.append(math.nan if held.L is None or held.ball or held.pred is not None
                         else held.L)
        self.ev_pm.append(math.nan if pm is None else pm)
        self.ev_v.append(np.array(v_app, dtype=float))
        self.ev_sig.append(sig)
        self.ev_guard.append(bool(held.guard))
        self.ev_e.append(np.full(k, math.nan) if held.guard or not self.hold_ref or held.slide is not None
                         else held.e.copy())
        self.ev_rule.append(held.rule())

    # ------------------------------------------------------------------ recording and stops
    def diverged(self, msg, t, y):
        """Raise ControllerDivergedError with the time, the last state and the weights."""
        T, i_s, i_th, held = self.T, self.i_s, self.i_th, self.held
        x_last = T.to_x(y[i_s]) if np.all(np.isfinite(y[i_s])) else None
        err = ControllerDivergedError(
            f"controller diverged at t = {t:.6g}: {msg}; last finite state x = "
            f"{None if x_last is None else np.round(x_last, 6).tolist()}, critic weights = "
            f"{np.round(y[i_th], 6).tolist()}, actor weights = {np.round(held.th_u, 6).tolist()}",
            time=t, state=x_last, weights={"critic": y[i_th].copy(), "actor": held.th_u.copy()})
        err.partial = _partial_record(self.rec_t, self.rec_y, self.rec_u, self.events, T, i_s, self.i_z, self.m)
        raise err

    def record(self, t, y):
        """Record the accepted state (and the step's outputs, the critic's diagnostics)."""
        aux, held, i_th = self.aux, self.held, self.i_th
        self.rec_t.append(t)
        self.rec_y.append(y.copy())
        self.rec_u.append(np.array(aux.u, dtype=float))
        self.rec_uh.append(np.array(aux.u_hat, dtype=float))
        self.rec_thu.append(held.th_u.copy())
        self.rec_ec.append(aux.ec)
        if np.all(np.isfinite(y)):
            Xr, _ = self.PM.X_at(y)
            self.rec_diag.append(self.eng.diagnose(Xr, y[i_th], y[self.i_G] if self.ext else None, held.th_u))
        else:  # pragma: no cover - diverged runs raise before recording
            self.rec_diag.append((math.nan, math.nan, math.nan))

    def face_reached(self, t, y, how):
        """The safety violation's description (and its note) where the state reached a face."""
        i_s, s_max, P_safe = self.i_s, self.s_max, self.S.problem.safe_set
        sb = y[i_s][:self.kb]
        sb = np.where(np.isfinite(sb), sb, np.sign(sb) * np.inf)
        i = int(np.argmax(np.abs(sb)))
        side = "upper" if sb[i] > 0 else "lower"
        name = P_safe.names[i] if P_safe is not None and i < len(P_safe.names) else f"row {i + 1}"
        x_last = self.T.to_x(np.clip(y[i_s], -s_max, s_max))
        info = {"time": float(t), "row": i, "name": str(name), "side": side,
                "state": [float(v) for v in x_last]}
        self.notes.append(f"safety violation at t = {t:.6g}: the state reached the {side} face of "
                          f"row {i + 1} ({name}) of the safe set ({how}); x = "
                          f"{np.round(x_last, 6).tolist()}")
        return info

    # ------------------------------------------------------------------ the loop
    def _locate(self, stepper, t, y, tn, yn):
        """``(tn, yn, is_event, hit_wall)`` of an accepted step ``[t, tn]``: cut at a face (the
        wall's root) or, event sampling, at the first crossing of zero of the armed conditions
        (not earlier than ``min_dwell`` after the previous sample); periodic: at the sample time."""
        is_event = False
        hit_wall = False
        wall, trig, tol_t = self.wall, self.trig, self.tol_t
        if not self.ident and wall(yn) >= 0.0:
            w0 = wall(y)
            tw = _root(lambda tt: wall(stepper.dense(tt)), t, tn, w0, wall(yn), 1e-12) if w0 < 0 else t
            tn, yn = tw, stepper.dense(tw) if tw > t else y
            hit_wall = True
        elif self.sampling == "event":
            g_end = trig(tn, yn)
            if g_end > 0.0:
                t_min = self.events[-1] + self.dwell
                if t_min < tn:
                    a = max(t, t_min)
                    ya = stepper.dense(a) if a > t else y
                    ga = trig(a, ya)
                    if ga >= 0.0:
                        te = a
                        if a > t + tol_t:
                            self.n_dwell += 1
                    else:
                        te = _root(lambda tt: trig(tt, stepper.dense(tt)), a, tn, ga, g_end,
                                   1e-8 * max(1.0, abs(tn)))
                    if te < tn:
                        tn, yn = te, stepper.dense(te)
                    is_event = True
        elif self.sampling == "periodic":
            if tn >= self.next_sample - tol_t:
                tn = self.next_sample
                is_event = True
                self.next_sample = tn + self.period
        else:  # continuous
            is_event = True
        return tn, yn, is_event, hit_wall

    def _project(self, yn, hit_wall):
        """``(yn, projected, hit_wall)``: the gain back into its bounds, ``s`` onto the image of
        the barrier map (a safe set with more rows than states)."""
        projected = False
        if self.ext:
            gp = self.eng.project(yn[self.i_G])
            if gp is not None:
                yn = yn.copy()
                yn[self.i_G] = gp
                projected = True
        if not self.ident and self.k > self.n:
            sp = self.T.project(yn[self.i_s])
            if not np.all(np.isfinite(sp)):
                hit_wall = True
            else:
                yn = yn.copy()
                yn[self.i_s] = sp
                projected = True
        return yn, projected, hit_wall

    def run(self) -> LearningResult:
        """Integrate from the initial state to the end (or a stop) and return the result."""
        ctrl, eng, T, i_s, i_th = self.ctrl, self.eng, self.T, self.i_s, self.i_th
        t0, monitor, rhs = self.t0, self.monitor, self.rhs
        # initial state
        y = np.concatenate((self.s0, self.z0, self.th_c0.astype(float), eng.initial_gain(), [0.0, 0.0]))
        t = t0
        atol = np.full(y.size, float(ctrl.atol))
        if self.ext:  # the gain's own scale: its error control must not throttle the step
            atol[self.i_G] = float(ctrl.rtol) * float(eng.spec.gain)
        stepper = DormandPrince(rhs, rtol=float(ctrl.rtol), atol=atol, max_step=float(ctrl.max_step))
        self.event(t, y)
        fcur = rhs(t, y)
        self.record(t, y)
        if not np.all(np.isfinite(fcur)):
            self.diverged("the vector field is not finite at the initial state", t, y)
        h = stepper.initial_step(t, y, fcur)
        if not (np.isfinite(h) and h > 0):
            self.diverged("no valid initial step (the vector field is not finite near the initial state)", t, y)
        n_steps = 0
        stop = "duration"
        violation = None
        t_end = self.t_end
        breaks = [b for b in ([self.explore_off] if self.explore_off is not None else []) if t0 < b < t_end]
        th_big = 1e12
        tol_t = self.tol_t
        if monitor is not None and monitor(t, T.to_x(y[i_s]), True):  # t0 is the first sample
            stop = "monitor"
            t_end = t  # skip the loop
        with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
            while t < t_end - tol_t:
                t_lim = t_end
                for b in breaks:
                    if b > t + tol_t:
                        t_lim = min(t_lim, b)
                        break
                if self.sampling == "periodic":
                    t_lim = min(t_lim, self.next_sample)
                h = min(h, t_lim - t)
                ok, tn, yn, fn, h_next = stepper.step(t, y, fcur, h)
                if not ok:
                    if not h_next >= 1e-12 * max(1.0, abs(t)):  # also catches NaN
                        if not self.ident and self.PM.sbar_max(y) >= 10.0:
                            # finite-time blow-up of s: the plant is driven into a face
                            stop = "safety"
                            violation = self.face_reached(t, y, "growing faster than the solver can follow")
                            break
                        self.diverged("step size underflow (the solution is not finite or blows up)", t, y)
                    h = h_next
                    continue
                if not np.all(np.isfinite(yn)):
                    self.diverged("non-finite state or weights", t, y)
                if np.max(np.abs(yn[i_th])) > th_big:
                    self.diverged(f"critic weights exceed {th_big:g}", t, y)
                tn, yn, is_event, hit_wall = self._locate(stepper, t, y, tn, yn)
                yn, projected, hit_wall = self._project(yn, hit_wall)
                truncated = tn != t + h
                t_prev = t
                t, y = tn, yn
                n_steps += 1
                if hit_wall:
                    fcur = rhs(t, y)
                    self.record(t, y)
                    stop = "safety"
                    violation = self.face_reached(t, y, f"|s| reached s_max = {self.s_max:g}")
                    break
                if is_event:
                    if not self.continuous:
                        self.events.append(t)
                    self.event(t, y)
                    fcur = rhs(t, y)
                elif truncated or projected:
                    fcur = rhs(t, y)
                else:
                    fcur = fn
                if self.ext and eng.maybe_switch(t, y[i_th], fcur[i_th]):  # value iteration -> least squares
                    self.notes.append(f"critic: value-iteration phase ended at t = {t:.4g}; least-squares "
                                      "extrapolation law from there")
                    fcur = rhs(t, y)
                self.record(t, y)
                h = h_next
                # continuous sampling: every accepted step is a sample (an "event"); the monitor
                # gets the step's dense output to check the predicates on all of [t_prev, t]
                if monitor is not None and monitor(t, T.to_x(y[i_s]), bool(is_event or self.continuous),
                                                   dense=_dense_x(stepper, T, i_s, t_prev, t)):
                    stop = "monitor"
                    break
        return self._result(t, y, n_steps, stop, violation)

    # ------------------------------------------------------------------ the result
    def _final_notes(self, t, y, stop) -> str:
        """The run's notes (the critic's phases, the dwell, the Simplex and the holds); returns
        the deployed policy (``"learned"`` or ``"backup"``)."""
        eng, notes, sup, held = self.eng, self.notes, self.sup, self.held
        if self.ext:
            notes.append("critic: least-squares evaluation of the actor's policy from the start (policy "
                         "iteration from the admissible LQR warm start)" if eng.kappa == 0.0 else
                         f"critic: value iteration (rate {eng.kappa:g}) from t = {self.t0:.4g}"
                         + ("" if eng.margin is None or not eng.n_vi else
                            f"; residual safeguard blended in at {eng.n_residual} of {eng.n_vi} evaluations"))
        if eng.n_projected:
            notes.append(f"the least-squares gain was projected back into [gain_min, gain_max] at "
                         f"{eng.n_projected} steps")
        if self.n_dwell:
            notes.append(f"{self.n_dwell} events were delayed to the minimum dwell time min_dwell = "
                         f"{self.dwell:g} s (the triggering rule asked for faster sampling)")
        deployed = "learned"
        if sup is not None:
            deployed, note = sup.deploy(t, y, lambda: self.PM.X_at(y)[0], held.th_u, y[self.i_th],
                                        stop == "safety")
            notes.append(note)
        pred_note = self.prediction.note() if self.prediction is not None else None
        if pred_note:
            notes.append(pred_note)
        if sup is not None and sup.n_checks:
            notes.append(f"simplex: {sup.n_checks} performance checks (learned vs backup, model cost over "
                         f"{self.perf_h:g} s)")
        return deployed

    def _result(self, t, y, n_steps, stop, violation) -> LearningResult:
        """The LearningResult of the run (its records and notes)."""
        S, ctrl, T, k, m, held, notes = self.S, self.ctrl, self.T, self.k, self.m, self.held, self.notes
        continuous, sampling, i_th = self.continuous, self.sampling, self.i_th
        rec_t, simplex, simplex_log, eng = self.rec_t, self.sup is not None, self.simplex_log, self.eng
        events = self.events
        if continuous:
            events = list(rec_t[:-1]) if len(rec_t) > 1 else [self.t0]
        deployed = self._final_notes(t, y, stop)
        ev_arr = np.asarray(events, dtype=float)
        bk = np.asarray(self.ev_backup[:ev_arr.size], dtype=bool) if simplex else np.zeros(ev_arr.size, bool)
        t_last = float(rec_t[-1])
        backup_time = float(np.sum(np.diff(np.append(ev_arr[:bk.size], t_last))[bk])) if bk.size else 0.0
        if simplex:
            on = [t_ for t_, mode, _ in simplex_log if mode == "learned"]
            notes.append(f"simplex: LQR backup applied for {backup_time:.4g} s of {t_last - self.t0:.4g} s; "
                         + (f"learned actor certified at t = {on[0]:.4g}" if on else
                            "the learned actor was never certified")
                         + (f", {len(simplex_log)} switches" if len(simplex_log) > 1 else ""))
        if self.guard is not None and self.guard.n_samples:
            notes.append(f"safeguard: {self.guard.n_samples} samples near a face (|s_i| >= {self.s_guard:g}) "
                         "held the push-back input instead of the actor's")
        Y = np.asarray(self.rec_y)
        ts = np.asarray(rec_t)
        xs = T.to_x(Y[:, self.i_s])
        zs_ = Y[:, self.i_z]
        U = np.asarray(self.rec_u).reshape(-1, m)
        Uh = np.asarray(self.rec_uh).reshape(-1, m)
        ev = np.asarray(events, dtype=float)
        iet = np.diff(ev)
        P = S.problem.safe_set
        th_c = Y[-1, i_th].copy()
        th_u = held.th_u.copy()
        diag = np.asarray(self.rec_diag, dtype=float).reshape(-1, 3)
        converged, rule = convergence(ts, Y[:, i_th], diag[:, 1], learning=self.learning and self.alpha > 0.0)
        return LearningResult(
            t=ts, x=xs, z=zs_, u=U, u_hat=Uh, tracking_error=np.linalg.norm(xs - zs_, axis=1),
            event_times=ev, n_steps=n_steps, n_events=int(ev.size),
            min_inter_event_time=float(iet.min()) if iet.size else math.nan,
            mean_inter_event_time=float(iet.mean()) if iet.size else math.nan,
            critic_history=Y[:, i_th].copy(), actor_history=np.asarray(self.rec_thu),
            critic_error=np.asarray(self.rec_ec, dtype=float),
            min_safety_margin=float(np.min(P.margin(xs))) if P is not None else math.inf,
            max_abs_u=float(np.abs(U).max()) if U.size else 0.0, cost=float(Y[-1, self.i_J]),
            stop_reason=stop, t_final=float(ts[-1]), x_final=xs[-1].copy(), critic_weights=th_c,
            actor_weights=th_u, basis_labels=tuple(self.basis.labels),
            controller=getattr(type(ctrl), "registered_name", type(ctrl).__name__), notes=tuple(notes),
            lipschitz=np.asarray(self.ev_L[:ev.size], dtype=float) if not continuous else np.full(ev.size, math.nan),
            held_input=(np.asarray(self.ev_v[:ev.size], dtype=float).reshape(-1, m) if not continuous
                        else np.zeros((0, m))),
            explore_scale=np.asarray(self.ev_sig[:ev.size], dtype=float) if not continuous else np.ones(ev.size),
            guard_active=(np.asarray(self.ev_guard[:ev.size], dtype=bool) if not continuous
                          else np.zeros(ev.size, bool)),
            event_rule=tuple(self.ev_rule[:ev.size]) if sampling == "event" else (),
            hold="" if continuous else str(ctrl.hold),
            held_error=(np.asarray(self.ev_e[:ev.size], dtype=float).reshape(-1, k) if not continuous
                        else np.zeros((0, k))),
            predicted_margin=(np.asarray(self.ev_pm[:ev.size], dtype=float) if sampling == "event"
                              else np.zeros(0)),
            safety_violation=violation,
            critic_law=S.law if self.learning else "frozen", bellman_rms=diag[:, 0],
            bellman_rms_relative=diag[:, 1],
            rank_condition=diag[:, 2], converged=converged, convergence_rule=rule,
            extrapolation_points=eng.N, extrapolation_radius=eng.radius,
            tracking="feedforward" if S.feedforward else "paper",
            backup_active=bk, backup_time=backup_time,
            simplex_switches=tuple((float(a), str(b), str(c)) for a, b, c in simplex_log),
            deployed=deployed)


def simulate(S: Setup, x0: np.ndarray, t0: float, duration: float, th_c0: np.ndarray,
             th_u0: np.ndarray, *, learning: bool, explore, explore_off: float | None,
             monitor: Monitor | None, predict: PredictedHold | None = None) -> LearningResult:
    """One run of the actor-critic from ``x0`` at ``t0`` for ``duration`` (:class:`Simulation`)."""
    return Simulation(S, x0, t0, duration, th_c0, th_u0, learning=learning, explore=explore,
                      explore_off=explore_off, monitor=monitor, predict=predict).run()
