"""Band-pack tension, element compression and the clamping forces in steady running (paper
eq. 13-21, ERRATA (15), (19)-(21), "No-load clamping and tension").

Model (quasi-static, steady speeds, no gross slip; the paper's angular-acceleration term gamma
vanishes in steady running and is dropped):

Band pack. The bands run on the element saddles at ``R_j + delta`` (delta = saddle height above the
pitch line plus half the pack thickness), so the saddles on pulley j move at ``omega_j (R_j + delta)``
while the band ring, nearly inextensible, has one speed v_b. With no slip ``omega_j R_j = v`` on
both pulleys, so the saddles of the smaller pulley (smaller wrap) are faster than those of the
larger by ``v delta (1/R_small - 1/R_large)``: the band cannot grip both. It grips the saddles of
the larger-wrap pulley (v_b = their speed) and slides over the whole wrap of the smaller one.
Friction acts on the band along the relative motion; where the saddles outrun the band it drags
the band forward and the tension falls in the direction of travel, ``dT/ds = -f``. Radial balance of
a band element with its centripetal term gives the normal load ``(T - m' v_b^2) dtheta``, so over a
sliding arc (Euler-Eytelwein with the centrifugal term, ERRATA (20)-(21))

    (T(theta) - m' v_b^2) = (T_in - m' v_b^2) exp(-+ mu_b theta).

The loop must close, so on the larger-wrap pulley the band creeps over an active arc of the same
angle as the smaller wrap, where the tension comes back up; over the rest (the idle arc) it sticks
and the tension is constant. As in the creep theory of belts (Johnson, Contact Mechanics, 1985,
sec. 8.6; Gerbert, "Belt slip - a unified approach", 1996) the idle arc lies at the entry and the
active arc at the exit. Hence with i > 1 the tension falls through the driver and rises through the
driven (paper Fig. 8), and in overdrive (i < 1) the other way round (ERRATA); at i = 1 (or
delta = 0) nothing slides and the tension is constant. The shape of T is thus fixed up to its
level; the level comes from the secondary clamp (below).

Element compression (pushing force Q). Tangential balance of the elements in a wrap (ERRATA (15),
(19)): ``dQ/dtheta = f_sheave + dT/dtheta``, since the band friction on the elements per radian is the
reaction of the tension change; so the sheave friction changes ``Q - T``. The element chain carries
compression only: the slack strand has gaps (Q = 0) and the other strand carries Q. The strand
values follow from the moment balance of the belt arc on each pulley (compression at the pitch
radius R_j, tension at R_j + delta):

    T_shaft,j = R_j (Q_exit - Q_entry) * s_j + (R_j + delta)(T_entry - T_exit) * s_j,

(s_j = +1 on the driver, whose shaft torque drives the belt, -1 on the driven), so under load the
pushing force builds up in the strand from the driver to the driven pulley. Along each wrap the
active/idle split of the classic quasi-static push-belt analyses (Fujii et al., SAE 930666, 1993;
Kobayashi et al., SAE 980822, 1998; the paper's ref. [4]) is used: elements enter and stick to the
sheave (idle arc, Q constant, the sheave friction just balancing the band friction); over the
active arc at the exit they creep on the sheave and its friction is saturated at
``q = 2 mu F_j / (beta_j cos(alpha))`` per radian (the clamping load taken as uniform over the wrap
for the friction capacity; its integral over a whole wrap gives the slip-limit torque
2 mu F R / cos(alpha) of eq. 22).

Clamping forces: radial balance of the elements. Free body of the elements on dtheta of a wrap
(the radial balance of the paper's eq. 16-18, written out as in Sun, "Power transmission of a metal
V-belt CVT", ASME J. Mech. Trans. Autom. Des. 110, 1988; Fujii et al. 1993; Kobayashi et al. 1998):
inward, the band pressure ``(T - m' v_b^2) dtheta`` on the saddles; outward, the compression of the
curved element chain ``Q dtheta`` (the two faces push at +-dtheta/2, as a tension pulls inward with
``T dtheta``) and the flank normal forces ``2 dN sin(alpha)``; the elements' centripetal acceleration
needs ``(m_e/t_e) v^2 dtheta`` net inward. The flanks carry ``dN cos(alpha)`` axially onto each
sheave, so, friction's axial/radial part neglected (ERRATA),

    2 F_j tan(alpha) = integral over beta_j of [T - m' v_b^2 - Q - (m_e/t_e) v^2] dtheta.

At no load (Q = 0) this is the ERRATA formula ``T_0 = 2 F tan(alpha) / beta`` (plus the centrifugal
terms) and the thrust ratio ``beta_p / beta_s``. Under load the pushing strand delivers Q into the
driven pulley's idle arc, which unloads its groove: at a given F_s the band tension level rises
with the torque. The level is the root of the secondary's balance (a 1-D root find, since Q on the
secondary depends on the level through the strand values). F_p then follows from the primary's
balance, again a 1-D root, since the primary's active arc (hence its Q) depends on F_p through q.
Its upper root (the one that tends to the no-load value) is taken; when no F_p satisfies the
balance the primary cannot hold the ratio (at that tension level every clamp either pushes the
belt outward or gives too little friction): treated as the primary's slip limit. The thrust ratio
``F_p / F_s`` under load is a result (the paper's stated result, Sec. 6; ERRATA conventions).
When the active arc would need more than a whole wrap the belt slips grossly: :class:`GrossSlip`.

Torques: the moment balance above is exact for the belt arc; the sheave friction integrated over a
wrap is ``Delta(Q - T)``, so ``R_j`` times it differs from the shaft torque by ``delta Delta T`` (the
moment of the band friction about the pitch line, carried by a shift of the flank contact).

Loss: with this split the only dissipation is the band sliding over the smaller wrap, so
``omega_p T_p - omega_s T_s = |Delta T| v delta (1/R_small - 1/R_large)``; :func:`belt_forces`
returns it through the torques (tests check it against that sliding power).

Limits left as they are: the friction capacity per radian uses the mean clamping load, not the
local one (which the Q term makes non-uniform; :func:`primary_local_slip_clamp` gives the
primary's slip limit with the local one, an upper estimate of the clamping a torque needs); the elements' radial sliding (spiral running) and
its friction are not modelled.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
from scipy.optimize import brentq, minimize_scalar

from variator.kinematics import band_speed


class GrossSlip(ValueError):
    """The load needs more sheave friction than a whole wrap can give (beyond the slip limit)."""

    def __init__(self, load_torque: float, limit: float, pulley: str):
        self.load_torque, self.limit, self.pulley = load_torque, limit, pulley
        super().__init__(f"load torque {load_torque:g} N m exceeds the slip-limit load "
                         f"{limit:.4g} N m on the secondary shaft (gross slip on the {pulley})")


@dataclass(frozen=True)
class BandPack:
    """Band-pack properties the tension model needs (plain SI floats)."""

    friction: float                 # mu_b, band-saddle friction coefficient
    mass_per_length: float          # m' [kg/m]
    radial_offset: float            # delta [m]: band centre line above the pitch line
    element_mass_per_length: float = 0.0  # m_e / t_e [kg/m]: element centrifugal in the clamp balance


@dataclass(frozen=True)
class ArcForces:
    """Tension and compression along one wrap, angle measured from the wrap entry along travel."""

    angle: np.ndarray        # [rad]
    tension: np.ndarray      # band-pack tension [N]
    compression: np.ndarray  # element pushing force [N]
    wrap: float              # [rad]
    band_active_start: float         # band slides over [band_active_start, wrap] (wrap: nowhere)
    compression_active_start: float  # sheave friction saturated over [.., wrap] (wrap: nowhere)
    sheave_friction_capacity: float  # q [N/rad]
    compression_integral: float = 0.0  # integral of Q over the wrap [N rad] (radial balance)


@dataclass(frozen=True)
class BeltForces:
    """Steady band tension, element compression, clamping forces and the torques they carry at
    one operating point.

    Strand "a" runs from the primary exit to the secondary entry, strand "b" from the secondary
    exit to the primary entry. Torques are on the shafts, positive driving on the primary and
    resisting (load) on the secondary. ``clamp_primary`` is the primary clamping force that holds
    the ratio (primary radial balance); ``clamp_primary_no_load`` the ERRATA no-load value
    ``F_s beta_p / beta_s`` for comparison.
    """

    primary: ArcForces
    secondary: ArcForces
    ratio: float                 # R_s / R_p
    omega_primary: float
    omega_secondary: float
    element_speed: float         # pitch-line speed v = omega_p R_p
    band_speed: float
    centrifugal_tension: float   # m' v_b^2
    tension_level: float         # mean tension over the secondary wrap [N]
    tension_strand_a: float
    tension_strand_b: float
    compression_strand_a: float
    compression_strand_b: float
    torque_primary: float
    torque_secondary: float
    clamp_primary: float
    clamp_secondary: float
    band_sliding_pulley: str     # "primary", "secondary" or "none"
    band_sliding_speed: float    # saddle minus band speed on that pulley [m/s]
    slip_limit_load: float       # largest secondary load torque without gross slip [N m]
    slip_limit_pulley: str = ""  # pulley that slips first as the load rises: "primary"/"secondary"
    clamp_primary_no_load: float = float("nan")  # F_s beta_p / beta_s (ERRATA) [N]
    tension_level_no_load: float = float("nan")  # ERRATA level with Q = 0 at this F_s [N]

    @property
    def thrust_ratio(self) -> float:
        """F_p / F_s that holds the ratio at this load (primary and secondary radial balances)."""
        return self.clamp_primary / self.clamp_secondary

    @property
    def thrust_ratio_no_load(self) -> float:
        """beta_p / beta_s (ERRATA), the Q = 0 limit of :attr:`thrust_ratio`."""
        return self.clamp_primary_no_load / self.clamp_secondary

    @property
    def power_loss(self) -> float:
        """omega_p T_p - omega_s T_s [W] (eq. 24)."""
        return self.omega_primary * self.torque_primary - self.omega_secondary * self.torque_secondary

    @property
    def efficiency(self) -> float:
        """omega_s T_s / (omega_p T_p) (eq. 23); NaN at zero input power."""
        p_in = self.omega_primary * self.torque_primary
        return self.omega_secondary * self.torque_secondary / p_in if p_in != 0.0 else float("nan")


@dataclass(frozen=True)
class _Shape:
    """g(theta) = start * exp(rate * max(theta - active_from, 0)) on [0, wrap]; T = c + A g."""

    start: float
    rate: float
    active_from: float
    wrap: float

    def __call__(self, theta):
        return self.start * np.exp(self.rate * np.maximum(np.asarray(theta) - self.active_from, 0.0))

    def at(self, theta: float) -> float:
        """Scalar g(theta) (fast path for the root finds)."""
        return self.start * math.exp(self.rate * max(theta - self.active_from, 0.0))

    def integral(self, a: float, b: float) -> float:
        """Integral of g over [a, b], a <= b, in closed form."""
        k = self.active_from
        flat = max(min(b, k) - a, 0.0)
        lo = max(a, k)
        if b <= lo:
            return self.start * flat
        curved = (b - lo if self.rate == 0.0 else
                  (math.exp(self.rate * (b - k)) - math.exp(self.rate * (lo - k))) / self.rate)
        return self.start * (flat + curved)

    def mean(self) -> float:
        return self.integral(0.0, self.wrap) / self.wrap


def _band_shapes(r_primary, r_secondary, wrap_primary, wrap_secondary, band):
    """Tension shapes on both wraps (g = 1 at the primary entry) and the sliding pulley."""
    d = band.radial_offset
    if wrap_primary < wrap_secondary:
        slide = "primary"
        sigma = np.sign(d * (1.0 / r_primary - 1.0 / r_secondary))  # +1: saddles outrun the band
    elif wrap_secondary < wrap_primary:
        slide = "secondary"
        sigma = np.sign(d * (1.0 / r_secondary - 1.0 / r_primary))
    else:
        slide, sigma = "none", 0.0
    k = float(sigma) * band.friction  # tension falls at rate k through the sliding pulley
    if slide == "none" or k == 0.0:
        return (_Shape(1.0, 0.0, wrap_primary, wrap_primary),
                _Shape(1.0, 0.0, wrap_secondary, wrap_secondary), "none")
    if slide == "primary":
        prim = _Shape(1.0, -k, 0.0, wrap_primary)
        sec = _Shape(float(np.exp(-k * wrap_primary)), k, wrap_secondary - wrap_primary, wrap_secondary)
    else:
        sec = _Shape(float(np.exp(k * wrap_secondary)), -k, 0.0, wrap_secondary)
        prim = _Shape(1.0, k, wrap_primary - wrap_secondary, wrap_primary)
    return prim, sec, slide


def capstan(theta, tension_in, friction, centrifugal_tension, direction=-1.0):
    """Euler-Eytelwein with the centrifugal term (ERRATA (20)-(21)):
    T(theta) = c + (T_in - c) exp(direction mu_b theta), c = m' v^2; direction -1 where the tension
    falls along travel (saddles outrun the band), +1 where it rises."""
    c = centrifugal_tension
    return c + (tension_in - c) * np.exp(direction * friction * np.asarray(theta))


def _angles(wrap, breaks, n_points):
    grid = np.linspace(0.0, wrap, n_points)
    extra = [b for b in breaks if 0.0 < b < wrap]
    return np.unique(np.concatenate([grid, extra])) if extra else grid


@dataclass(frozen=True)
class _Active:
    """Idle/active split of Q on one wrap: Q = q_in on [0, start], then (active arc at the exit)
    d(Q - T)/dtheta = sign q, i.e. Q = q_in + A (g - g(start)) + sign q (theta - start)."""

    start: float
    sign: float
    integral: float   # of Q over the wrap [N rad]
    margin: float     # q beta - sign Delta(Q - T) [N]: >= 0 when the wrap holds the change


def _active_arc(wrap, shape, amp, q_in, q_out, capacity) -> _Active:
    """Start of the active arc and the integral of Q (closed form). When even a wholly active wrap
    cannot give the change the start is clipped at 0 (margin < 0): continuous for the root finds,
    reported as gross slip by the caller."""
    dq = q_out - q_in
    if dq == 0.0:
        return _Active(wrap, 0.0, q_in * wrap, capacity * wrap)
    sign = 1.0 if dq > 0.0 else -1.0
    g_end = shape.at(wrap)

    def residual(start):
        return dq - amp * (g_end - shape.at(start)) - sign * capacity * (wrap - start)

    margin = -sign * residual(0.0)
    start = 0.0 if margin <= 0.0 else brentq(residual, 0.0, wrap, xtol=1e-15, rtol=1e-15)
    span = wrap - start
    integral = (q_in * wrap + amp * (shape.integral(start, wrap) - shape.at(start) * span)
                + sign * capacity * 0.5 * span * span)
    return _Active(float(start), sign, float(integral), float(margin))


def _compression(theta, shape, amp, q_in, active: _Active, capacity):
    """Q(theta) along one wrap for the split ``active`` (see :class:`_Active`)."""
    th = np.asarray(theta, dtype=float)
    s = active.start
    on = q_in + amp * (shape(th) - shape.at(s)) + active.sign * capacity * (th - s)
    return np.where(th <= s, q_in, on)


@dataclass(frozen=True)
class _Problem:
    """Everything fixed at one operating point but the load: geometry, speeds, band shapes."""

    rp: float
    rs: float
    bp: float
    bs: float
    d: float
    tan_a: float
    cos_a: float
    mu: float
    fs: float
    c: float        # m' v_b^2
    ce: float       # (m_e / t_e) v^2
    g_p: _Shape
    g_s: _Shape

    @property
    def q_s(self) -> float:
        return 2.0 * self.mu * self.fs / (self.bs * self.cos_a)     # saturated sheave friction per rad

    def q_of(self, clamp, wrap) -> float:
        return 2.0 * self.mu * clamp / (wrap * self.cos_a)

    def strands(self, amp, load):
        """Tension drop across the secondary dT_s = T_b - T_a, push and the strand compressions."""
        dt_s = amp * (self.g_p.at(0.0) - self.g_p.at(self.bp))
        # moment balance of the belt arc on the secondary: T_s = R_s (Q_a - Q_b) + (R_s + delta) dT_s
        push = (load - (self.rs + self.d) * dt_s) / self.rs
        return dt_s, push, (push if push > 0.0 else 0.0), (-push if push < 0.0 else 0.0)

    def secondary(self, amp, load):
        """Residual of the secondary radial balance at amplitude amp, and the secondary split."""
        _, _, q_a, q_b = self.strands(amp, load)
        act = _active_arc(self.bs, self.g_s, amp, q_a, q_b, self.q_s)
        band = amp * self.g_s.integral(0.0, self.bs) - self.ce * self.bs
        return band - act.integral - 2.0 * self.fs * self.tan_a, act   # radial balance (module doc)

    def level(self, load) -> float:
        """Tension amplitude A (T = c + A g) that satisfies the secondary radial balance."""
        i_s = self.g_s.integral(0.0, self.bs)
        amp0 = (2.0 * self.fs * self.tan_a + self.ce * self.bs) / i_s     # Q = 0: ERRATA level
        r0, act0 = self.secondary(amp0, load)
        if r0 >= 0.0:
            return amp0
        step, hi = max(-r0 / i_s, 1e-12 * amp0), amp0
        for _ in range(200):  # the Q integral grows slower than the band term: a bracket exists
            hi = amp0 + step
            if self.secondary(hi, load)[0] >= 0.0:
                break
            step *= 2.0
        else:  # pragma: no cover - guarded by the argument above
            raise RuntimeError("no tension level balances the secondary clamp")
        return brentq(lambda a: self.secondary(a, load)[0], amp0, hi, xtol=1e-13 * amp0, rtol=1e-15)

    def primary(self, amp, q_a, q_b):
        """Primary clamp from its radial balance: h(F) = F - F0 + int Q_p(F) / (2 tan a) = 0,
        F0 the Q = 0 value. Returns (F_p or None when no F_p holds the ratio, feasibility margin
        -min h [N], F0)."""
        band = amp * self.g_p.integral(0.0, self.bp) - self.ce * self.bp
        f0 = band / (2.0 * self.tan_a)

        def split(f):
            return _active_arc(self.bp, self.g_p, amp, q_b, q_a, self.q_of(f, self.bp))

        def h(f):
            return f - f0 + split(f).integral / (2.0 * self.tan_a)

        dq = q_a - q_b
        if dq == 0.0:
            f = f0 - q_b * self.bp / (2.0 * self.tan_a)
            return (f, math.inf, f0) if f > 0.0 else (None, f, f0)
        sign = 1.0 if dq > 0.0 else -1.0
        d_t = amp * (self.g_p.at(self.bp) - self.g_p.at(0.0))
        f_min = max(sign * (dq - d_t), 0.0) * self.cos_a / (2.0 * self.mu)  # whole wrap active
        if f_min >= f0:
            return None, -h(f_min), f0
        h_top = h(f0)
        if h_top <= 0.0:  # pragma: no cover - int Q >= 0
            return f0, math.inf, f0
        lo = f_min if f_min > 0.0 else 1e-9 * f0
        h_lo = h(lo)
        if h_lo > 0.0:  # not at the bottom: look for the minimum of h in between
            best = minimize_scalar(h, bounds=(lo, f0), method="bounded",
                                   options={"xatol": 1e-10 * f0})
            lo, h_lo = (best.x, best.fun) if best.fun < h_lo else (lo, h_lo)
        if h_lo > 0.0:
            return None, -h_lo, f0
        f = brentq(h, lo, f0, xtol=1e-13 * f0, rtol=1e-15)
        return f, -h_lo, f0

    def driver_local_margin(self, load) -> float:
        """Largest push the primary (the driver) builds over a wholly active wrap when each
        element takes the friction of its own normal load, less the push the load asks [N]
        (>= 0 while it holds; see :func:`primary_local_slip_clamp`)."""
        amp = self.level(load)
        _, _, q_a, q_b = self.strands(amp, load)
        k = self.mu / (self.tan_a * self.cos_a)  # mu / sin(alpha): the V-belt's wedge factor
        # u = T - m' v_b^2 - (m_e / t_e) v^2 - Q, the elements' net radial load per radian, decays
        # as exp(-k theta) (V-belt Euler-Eytelwein); Q at the exit is what is left of T there
        u_entry = amp * self.g_p.at(0.0) - self.ce - q_b
        q_max = amp * self.g_p.at(self.bp) - self.ce - u_entry * math.exp(-k * self.bp)
        return q_max - q_a

    def margin(self, load, pulley: str) -> float:
        """Gross-slip margin [N] of one pulley at a load: >= 0 while it holds (module docstring)."""
        amp = self.level(load)
        _, act = self.secondary(amp, load)
        if pulley == "secondary":
            return act.margin
        _, _, q_a, q_b = self.strands(amp, load)
        return self.primary(amp, q_a, q_b)[1]

    def slip_limit(self):
        """Largest load (>= 0) with both margins >= 0, and the pulley that runs out first."""
        limits = {}
        guess = self.rs * self.q_s * self.bs  # eq. 22 on the secondary
        for name in ("secondary", "primary"):
            def m(load, name=name):
                return self.margin(load, name)
            if m(0.0) < 0.0:
                limits[name] = 0.0
                continue
            lo, hi = 0.0, guess
            for _ in range(60):
                if m(hi) < 0.0:
                    break
                lo, hi = hi, 2.0 * hi
            else:  # pragma: no cover
                limits[name] = math.inf
                continue
            limits[name] = brentq(m, lo, hi, xtol=1e-10 * guess, rtol=1e-15)
        name = min(limits, key=limits.get)
        return float(limits[name]), name


def _problem(r_primary, r_secondary, wrap_primary, wrap_secondary, omega_primary,
             clamp_secondary, half_wedge_angle, friction, band: BandPack):
    """The operating point's fixed part (:class:`_Problem`) and the band's sliding pulley."""
    rp, rs, bp, bs = (float(np.squeeze(a)) for a in (r_primary, r_secondary, wrap_primary,
                                                      wrap_secondary))
    wp, alpha, d = float(omega_primary), float(half_wedge_angle), band.radial_offset
    vb = float(band_speed(wp, rp, rs, bp, bs, d))
    g_p, g_s, slide = _band_shapes(rp, rs, bp, bs, band)
    pb = _Problem(rp=rp, rs=rs, bp=bp, bs=bs, d=d, tan_a=math.tan(alpha), cos_a=math.cos(alpha),
                  mu=float(friction), fs=float(clamp_secondary), c=band.mass_per_length * vb ** 2,
                  ce=band.element_mass_per_length * (wp * rp) ** 2, g_p=g_p, g_s=g_s)
    return pb, slide


def belt_forces(r_primary, r_secondary, wrap_primary, wrap_secondary, omega_primary, load_torque,
                clamp_secondary, half_wedge_angle, friction, band: BandPack, *,
                n_points=181) -> BeltForces:
    """Band tension, element compression and the primary clamp along both wraps at one operating
    point.

    Radii [m] and wraps [rad] from :func:`variator.geometry.geometry`; omega_primary [rad/s];
    load_torque [N m] on the secondary shaft; secondary clamping force [N]; half wedge angle
    [rad]; friction = element-sheave mu. The tension level and F_p come from the radial balances of
    the secondary and the primary wraps including the element compression (module docstring).
    Raises :class:`GrossSlip` beyond the slip limit.
    """
    pb, slide = _problem(r_primary, r_secondary, wrap_primary, wrap_secondary, omega_primary,
                         clamp_secondary, half_wedge_angle, friction, band)
    rp, rs, bp, bs, d, g_p, g_s = pb.rp, pb.rs, pb.bp, pb.bs, pb.d, pb.g_p, pb.g_s
    wp, fs, load = float(omega_primary), pb.fs, float(load_torque)
    ws = wp * rp / rs                                               # eq. 6-7, no slip
    v = wp * rp
    vb = float(band_speed(wp, rp, rs, bp, bs, d))
    c = pb.c

    amp = pb.level(load)
    dt_s, push, q_a, q_b = pb.strands(amp, load)
    _, act_s = pb.secondary(amp, load)
    fp = pb.primary(amp, q_a, q_b)[0]
    if act_s.margin < 0.0 or fp is None:
        raise GrossSlip(load, pb.slip_limit()[0], "secondary" if act_s.margin < 0.0 else "primary")
    q_p, q_s = pb.q_of(fp, bp), pb.q_s
    act_p = _active_arc(bp, g_p, amp, q_b, q_a, q_p)
    band_rate = band.friction * amp * max(g_p.start, g_s.start, g_p.at(bp), g_s.at(bs))
    if band_rate > min(q_p, q_s):
        raise ValueError(f"band friction {band_rate:.4g} N/rad exceeds the sheave friction capacity "
                         f"{min(q_p, q_s):.4g} N/rad: elements would slide in the idle arcs")
    limit, limit_pulley = pb.slip_limit()

    def t_p(th):
        return c + amp * g_p(th)

    def t_s(th):
        return c + amp * g_s(th)

    t_b, t_a = float(t_p(0.0)), float(t_p(bp))
    torque_p = rp * push + (rp + d) * dt_s                          # moment balance on the primary
    band_start_p = {"primary": 0.0, "secondary": g_p.active_from}.get(slide, bp)
    band_start_s = {"secondary": 0.0, "primary": g_s.active_from}.get(slide, bs)
    arcs = []
    for wrap, shape, tension, q_in, act, cap_j, band_start in (
            (bp, g_p, t_p, q_b, act_p, q_p, band_start_p), (bs, g_s, t_s, q_a, act_s, q_s, band_start_s)):
        theta = _angles(wrap, (band_start, act.start), n_points)
        arcs.append(ArcForces(angle=theta, tension=tension(theta),
                              compression=_compression(theta, shape, amp, q_in, act, cap_j), wrap=wrap,
                              band_active_start=float(band_start), compression_active_start=act.start,
                              sheave_friction_capacity=float(cap_j), compression_integral=act.integral))
    u = {"primary": wp * (rp + d) - vb, "secondary": ws * (rs + d) - vb}.get(slide, 0.0)
    level_no_load = c + pb.ce + 2.0 * fs * pb.tan_a / bs            # ERRATA, Q = 0
    return BeltForces(primary=arcs[0], secondary=arcs[1], ratio=rs / rp, omega_primary=wp,
                      omega_secondary=ws, element_speed=v, band_speed=vb, centrifugal_tension=c,
                      tension_level=c + amp * g_s.mean(), tension_strand_a=t_a, tension_strand_b=t_b,
                      compression_strand_a=q_a, compression_strand_b=q_b, torque_primary=torque_p,
                      torque_secondary=load, clamp_primary=float(fp), clamp_secondary=fs,
                      band_sliding_pulley=slide, band_sliding_speed=float(u),
                      slip_limit_load=float(limit), slip_limit_pulley=limit_pulley,
                      clamp_primary_no_load=fs * bp / bs, tension_level_no_load=level_no_load)


def primary_local_slip_clamp(r_primary, r_secondary, wrap_primary, wrap_secondary,
                             omega_primary, load_torque, half_wedge_angle, friction,
                             band: BandPack) -> float:
    """The smallest secondary clamping force [N] at which the primary (the driver) carries
    ``load_torque`` (on the secondary shaft) when each element takes the friction of its own
    normal load, not the wrap's mean as eq. 22 and :func:`belt_forces` do.

    Radial balance of the elements on dtheta (module docstring): 2 dN sin(alpha) =
    (T - m' v_b^2 - Q - (m_e / t_e) v^2) dtheta = u dtheta; with the sheave friction saturated,
    d(Q - T)/dtheta = 2 mu dN / dtheta = (mu / sin alpha) u, so du/dtheta = -(mu / sin alpha) u
    and u falls as exp(-mu theta / sin alpha) along the wrap: the V-belt form of
    Euler-Eytelwein (Johnson, Contact Mechanics, 1985, sec. 8.6, with the wedge factor
    1 / sin(alpha) of a V-belt), applied to the band tension less the pushing force. Over a
    wholly active primary wrap the push at the exit is at most
    T_exit - c - c_e - (T_entry - c - c_e - Q_entry) exp(-mu beta_p / sin alpha); where the
    pushing force approaches the band tension (a small driver at high load) this is reached
    before eq. 22's uniform capacity 2 mu F_p R_p / cos(alpha). The tension level is the one
    :func:`belt_forces` finds from the secondary's radial balance. An upper estimate of the
    clamping the element model needs (README, "The clamping a torque needs"), not a second
    reference: the secondary's friction is taken as in :func:`belt_forces`.
    """
    load = float(load_torque)
    if load <= 0.0:
        return 0.0

    # geometry, speeds and band shapes do not depend on the clamping: only F_s varies below
    fixed, _ = _problem(r_primary, r_secondary, wrap_primary, wrap_secondary, omega_primary,
                        1.0, half_wedge_angle, friction, band)

    def margin(clamp):
        return replace(fixed, fs=float(clamp)).driver_local_margin(load)

    guess = load * fixed.cos_a / (2.0 * fixed.mu * fixed.rs)  # eq. 22, secondary
    lo, hi = 0.25 * guess, guess
    while margin(lo) > 0.0:
        lo *= 0.5
    for _ in range(60):
        if margin(hi) >= 0.0:
            break
        lo, hi = hi, 2.0 * hi
    else:  # pragma: no cover - the push limit grows with the tension level
        raise RuntimeError("no secondary clamping lets the primary carry the load")
    return float(brentq(margin, lo, hi, xtol=1e-12 * guess, rtol=1e-14))
