"""Baseline solver: the modal equations integrated by scipy.integrate.solve_ivp (DOP853).

The same model as the modal solver (cylimpact.simulate): separated state = inner then outer
cylinder modes (2N oscillators), contact state = total-cylinder modes (N); at each event the
field is projected onto the new basis (physics notes §5).  What differs is the time
integration: instead of advancing each free oscillator in closed form and locating events by a
certified root search, this is what a careful user would write first --

  * the first-order system y = (q, qdot), q'' = -omega^2 q + F(t), with the forcing
    F = -<d^2 u_s/dt^2, U> = particular (omega^2 + alpha^2) P(t)  (zero for a step load, alpha = 0),
    integrated by solve_ivp(method='DOP853', rtol, atol);
  * terminal event functions: impact = the gap g = Delta_e + Ue2 - Ue1 crossing 0 downward in
    the separated state, separation = P2e crossing 0 downward in contact;
  * after each event, the projection written here in numpy from the eigen-table
    (ModalModel.P_IT, P_OT and the projections of the unit quasi-static fields), then a restart.

Variables are scaled: qs = q * 1e12 / p0 (so that the first modes are O(1), like Ue), and the
absolute tolerance of qdot_j is atol * omega_j.  Interface quantities use the ModalModel rows
X = X0 + X1 P + W q (rows: event function, Ue1, Ue2, P2e; q in m^2).

Event rule (the same as the modal solver's): a search starting with the event function f > 0 is
armed (the next downward zero is the event); one starting with f <= 0 (e.g. a gap that the
truncated projection leaves slightly negative after a separation) is disarmed: f must first
become positive, and if it does not within ARM_GUARD_PERIODS periods of the top mode of the
state the event is forced at that time (flag `forced`).  As in the modal solver (reproduction
notes A20), no event is searched before the load's wave front reaches the interface,
t_a = (b1 - a1)/C: until then the truncated modal sum only rings there.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
from scipy.integrate import solve_ivp

from cylimpact.solvers.modal.model import SCALE, ModalModel, State

IMPACT, SEPARATION = 1, 2
ARM_GUARD_PERIODS = 4  # as simulate.ARM_GUARD_PERIODS


@dataclass
class IVPResult:
    """Events, samples and cost of one solve_ivp run (scaled units, s)."""

    event_time: np.ndarray            # s
    event_kind: np.ndarray            # 1 impact, 2 separation
    event_forced: np.ndarray          # 1 if forced by the disarm guard
    t: np.ndarray                     # sample times (s), those reached
    Ue1: np.ndarray
    Ue2: np.ndarray
    wall_s: float
    status: str = "complete"          # complete | max_events
    t_stop: float = 0.0
    nfev: int = 0
    n_segments: int = 0
    params: dict = field(default_factory=dict)

    @property
    def events(self) -> dict:
        """Event table shaped like solvers.base.Run.events (time, kind, forced)."""
        return {"time": self.event_time, "kind": self.event_kind, "forced": self.event_forced}


class _Segment:
    """Right-hand side, event function and outputs of one state (scaled q)."""

    def __init__(self, st: State, model: ModalModel, s: float, rtol: float, atol: float):
        self.st = st
        self.M = len(st.omega)
        self.om2 = st.omega**2
        self.alpha = model.alpha
        # forcing amplitude in scaled units: F(t) = fvec * exp(alpha t)
        self.fvec = st.particular * (st.omega**2 + model.alpha**2) * s
        self.W = st.W / s                       # per unit scaled q
        self.X0, self.X1 = st.X0, st.X1
        self.atol = np.concatenate([np.full(self.M, atol), atol * st.omega])
        self.rtol = rtol
        self.guard = ARM_GUARD_PERIODS * 2 * np.pi / st.omega.max()

    def rhs(self, t, y):
        M = self.M
        acc = -self.om2 * y[:M]
        if self.alpha != 0.0:
            acc = acc + self.fvec * np.exp(self.alpha * t)
        return np.concatenate([y[M:], acc])

    def value(self, row, t, y):
        return self.X0[row] + self.X1[row] * np.exp(self.alpha * t) + self.W[row] @ y[:self.M]

    def event_fn(self, t, y):
        return self.value(0, t, y)


def _project(model: ModalModel, to_contact: bool, y, t, s):
    """Project the state vector y (scaled q, qdot of the old state) at time t onto the new basis.

    u = u_s + sum U q with u_s = p1 phi (separated) or p1 psi_p + Delta psi_d (contact); the new
    q = <u - u_s_new, V> over a1..b2, term by term with the tabulated inner products.
    """
    N = model.n_modes
    I, O, T = model.eig.inner, model.eig.outer, model.eig.total
    P = np.exp(model.alpha * t)
    p1 = model.p0 * P * s                # scaled: the projections are per Pa, q is scaled
    p1dot = model.p0 * model.alpha * P * s
    d = model.delta * s
    if to_contact:
        q_in, q_out = y[:N], y[N:2 * N]
        v_in, v_out = y[2 * N:3 * N], y[3 * N:]
        dphi = T.proj["phi"] - T.proj["psi_p"]
        q = model.P_IT @ q_in + model.P_OT @ q_out + p1 * dphi - d * T.proj["psi_d"]
        v = model.P_IT @ v_in + model.P_OT @ v_out + p1dot * dphi
        return np.concatenate([q, v])
    q, v = y[:N], y[N:]
    di = I.proj["psi_p"] - I.proj["phi"]
    qi = model.P_IT.T @ q + p1 * di + d * I.proj["psi_d"]
    vi = model.P_IT.T @ v + p1dot * di
    qo = model.P_OT.T @ q + p1 * O.proj["psi_p"] + d * O.proj["psi_d"]
    vo = model.P_OT.T @ v + p1dot * O.proj["psi_p"]
    return np.concatenate([qi, qo, vi, vo])


def _initial(model: ModalModel, s):
    """Rest with p1 applied at t = 0: q = -<u_s, U>, qdot = -<du_s/dt, U> (scaled)."""
    a = model.alpha
    if model.delta > 0.0:
        proj = np.concatenate([model.eig.inner.proj["phi"], np.zeros(model.n_modes)])
        in_contact = False
    else:
        proj = model.eig.total.proj["psi_p"]
        in_contact = True
    q = -model.p0 * proj * s
    return np.concatenate([q, a * q]), in_contact


def simulate_ivp(model: ModalModel, t_end: float, rtol: float = 1e-8, atol: float | None = None,
                 max_events: int = 10_000, t_eval=None, method: str = "DOP853",
                 quiet_until: float | None = None) -> IVPResult:
    """Integrate 0 <= t <= t_end (s) with solve_ivp; events restart the integration.

    rtol: relative tolerance; atol: absolute tolerance of the scaled modal coordinates
    (default 1e-3 rtol; the first modes are O(1) in these units), atol * omega_j for their rates.
    t_eval: sample times (s) of Ue1, Ue2 (default none).  Stops after max_events events.
    quiet_until: no event before this time (s); default the wave arrival (b1 - a1)/C.
    """
    if not (np.isfinite(t_end) and t_end > 0):
        raise ValueError(f"t_end = {t_end!r} must be a finite time > 0 (s)")
    if not rtol > 0:
        raise ValueError("rtol must be > 0")
    atol = 1e-3 * rtol if atol is None else float(atol)
    geo = model.eig.geometry
    t_quiet = (geo.b1 - geo.a1) / model.eig.material.wave_speed if quiet_until is None else quiet_until
    wall0 = time.perf_counter()
    s = SCALE / model.p0
    segs = {False: _Segment(model.separated, model, s, rtol, atol),
            True: _Segment(model.contact, model, s, rtol, atol)}
    t_eval = np.zeros(0) if t_eval is None else np.asarray(t_eval, float)
    y, contact = _initial(model, s)
    t = 0.0
    ev_t, ev_k, ev_f = [], [], []
    ts, u1, u2 = [], [], []
    nfev = nseg = 0
    status = "complete"
    k_eval = 0

    def record(sol, seg):
        nonlocal k_eval
        n = np.size(sol.t)
        if n:
            ts.append(sol.t)
            u1.append(seg.X0[1] + seg.X1[1] * np.exp(model.alpha * sol.t) + seg.W[1] @ sol.y[:seg.M])
            u2.append(seg.X0[2] + seg.X1[2] * np.exp(model.alpha * sol.t) + seg.W[2] @ sol.y[:seg.M])
        k_eval += n

    while t < t_end:
        seg = segs[contact]
        if t < t_quiet:  # before the wave front reaches the interface: no event search
            t_lim = min(t_end, t_quiet)
            te_list = t_eval[k_eval:]
            sol = solve_ivp(seg.rhs, (t, t_lim), y, method=method, rtol=rtol, atol=seg.atol,
                            t_eval=te_list[te_list <= t_lim], dense_output=True)
            nfev += sol.nfev
            nseg += 1
            record(sol, seg)
            if sol.status == -1:
                raise RuntimeError(f"solve_ivp failed at t = {t:.6g} s: {sol.message}")
            t, y = t_lim, sol.sol(t_lim)
            continue
        armed = seg.event_fn(t, y) > 0.0
        fall = lambda tt, yy: seg.event_fn(tt, yy)
        fall.terminal, fall.direction = True, -1.0
        t_lim = t_end if armed else min(t_end, t + seg.guard)
        te_list = t_eval[k_eval:]
        sol = solve_ivp(seg.rhs, (t, t_lim), y, method=method, rtol=rtol, atol=seg.atol,
                        events=[fall], t_eval=te_list[te_list <= t_lim], dense_output=not armed)
        nfev += sol.nfev
        nseg += 1
        record(sol, seg)
        if sol.status == -1:
            raise RuntimeError(f"solve_ivp failed at t = {t:.6g} s: {sol.message}")
        forced = 0
        if sol.status == 1:  # terminal event
            te, ye = sol.t_events[0][0], sol.y_events[0][0]
        elif t_lim >= t_end:
            break
        else:  # end of the disarm guard
            te, ye = t_lim, sol.sol(t_lim)
            if seg.event_fn(te, ye) > 0.0:  # armed within the guard: continue in the same state
                t, y = te, ye
                continue
            forced = 1
        ev_t.append(te)
        ev_k.append(SEPARATION if contact else IMPACT)
        ev_f.append(forced)
        y = _project(model, not contact, ye, te, s)
        contact = not contact
        t = te
        if len(ev_t) >= max_events:
            status = "max_events"
            break
    cat = lambda xs: np.concatenate(xs) if xs else np.zeros(0)
    return IVPResult(np.array(ev_t), np.array(ev_k, np.int8), np.array(ev_f, np.int8),
                     cat(ts), cat(u1), cat(u2), time.perf_counter() - wall0, status, t,
                     nfev, nseg,
                     dict(N=model.n_modes, delta_e=model.delta * SCALE / model.p0, rtol=rtol,
                          atol=atol, method=method, t_end_s=t_end, alpha_per_s=model.alpha,
                          quiet_until_s=t_quiet))

