"""Names of every slot the kernel reads or writes, and the one bundle of arrays it works on.

The kernel exchanges plain float arrays with the runner: ``par`` (parameters, set once, a few
updated by the clamping provider), ``acc`` (state carried between calls and outputs of the last
call), ``seg_out`` / ``band_out`` (per-segment and per-band-node diagnostics, recorded) and
``scratch`` (per-segment work values of one call). Each slot is a module-level integer constant
below (numba freezes them at compile time, so a named slot costs nothing); the name tables
(``PAR_NAMES``, ``P``, ...) are generated from the same constants, so the two cannot drift.
Units are SI.

Coordinates (absolute, planar, the order of multibody.system.add_bodies): segment k ->
``q[3k: 3k + 3]`` = (x, y, theta) of its pitch point; band node j -> ``q[3n + 2j: 3n + 2j + 2]``;
then the ``N_DRIVE`` drive coordinates at the offsets ``D_*`` from ``3n + 2nb``.
"""
from __future__ import annotations

from typing import NamedTuple

import numpy as np

# --- parameters par[P_*] ----------------------------------------------------------------------
P_SEG_LEN = 0            # rigid segment length along the belt [m]
P_FLANK_X = 1            # flank points at +- this along the segment [m]
P_FLANK_Y = 2            # flank points below the pitch line [m]
P_FACE_H = 3             # upper face point above the rocking edge [m]
P_BAND_H = 4             # band-pack centre line above the pitch line [m]
P_EAR_CLEAR = 5          # radial play of the band pack under the ears [m]
P_BLEND = 6              # half width of the smooth support drop at each saddle end [m]
P_ALPHA = 7              # half wedge angle of the sheaves [rad]
P_MU = 8                 # segment-sheave friction coefficient
P_MU_B = 9               # band-saddle friction coefficient
P_K_W = 10               # wedge normal stiffness per flank and flank point [N/m]
P_C_W = 11               # wedge normal damping [N s/m]
P_K_E = 12               # face contact stiffness per face point [N/m]
P_C_E = 13               # face contact damping [N s/m]
P_K_SAD = 14             # band node on saddle / ear stiffness [N/m]
P_C_SAD = 15             # band node on saddle / ear damping [N s/m]
P_V_EPS = 16             # regularisation velocity of every Coulomb contact [m/s]
P_K_BAND = 17            # band link stiffness EA / l0 [N/m]
P_C_BAND = 18            # band link damping [N s/m]
P_L0_BAND = 19           # band link rest length [m]
P_CENTER_DISTANCE = 20   # pulley centre distance C (primary at x = 0, secondary at x = C) [m]
P_RG0_P = 21             # primary wedge reference radius at zero sheave travel [m]
P_RG0_S = 22             # secondary wedge reference radius at zero sheave travel [m]
P_DELTA0_P = 23          # primary radial wedge pre-penetration: running radius = R_g - delta0 [m]
P_DELTA0_S = 24          # secondary radial wedge pre-penetration [m]
P_SERVO_K = 25           # primary speed servo: angle gain [N m/rad]
P_SERVO_D = 26           # primary speed servo: speed gain [N m s/rad]
P_OMEGA_SET = 27         # primary set speed (servo) / motor synchronous speed [rad/s]
P_THETA_P0 = 28          # primary servo angle at t = 0 [rad]
P_DRIVE_MOTOR = 29       # 1: induction motor and primary shaft (ERRATA 25), 0: speed servo
P_MOTOR_SLOPE = 30       # motor torque per rad/s below synchronous speed [N m s/rad]
P_SHAFT_K_P = 31         # primary shaft stiffness [N m/rad]
P_SHAFT_D_P = 32         # primary shaft damping [N m s/rad]
P_SHAFT_K_S = 33         # secondary shaft stiffness [N m/rad]
P_SHAFT_D_S = 34         # secondary shaft damping [N m s/rad]
P_LOAD_TORQUE = 35       # brake torque on the load at full ramp [N m]
P_RAMP_START = 36        # load ramp start [s]
P_RAMP_DURATION = 37     # load ramp duration (0: a step at ramp_start) [s]
P_BRAKE_OMEGA = 38       # brake regularisation speed: torque ~ tanh(omega_l / this) [rad/s]
P_CLAMP_S = 39           # secondary clamping force [N]
P_CLAMP_P_FF = 40        # primary clamping feed-forward (the t = 0 reaction) [N]
P_CTRL_K = 41            # ratio controller proportional gain [N/m]
P_CTRL_I = 42            # ratio controller integral gain [N/(m s)]
P_RATIO_TARGET = 43      # target geometric ratio
P_CTRL_ON = 44           # 1: the controller's force clamps the primary, 0: P_CLAMP_P_EXT does
P_CLAMP_P_EXT = 45       # primary clamping force from an external provider [N]
P_SHEAVE_DAMPING = 46    # moveable sheave damping [N s/m]
P_MAX_PENETRATION = 47   # watchdog: deepest contact penetration allowed [m]
P_MAX_BAND_STRAIN = 48   # watchdog: largest band link strain allowed
P_MAX_SPEED = 49         # watchdog: largest segment speed allowed [m/s]
P_CTRL_RELEASE = 50      # "force" control: from this time the primary takes P_CLAMP_P_SET [s]
P_CLAMP_P_SET = 51       # "force" control: primary clamping force after P_CTRL_RELEASE [N]
P_SEG_MASS = 52          # segment mass (implicit friction's local solve) [kg]
P_SEG_INERTIA = 53       # segment in-plane inertia about its pitch point [kg m^2]
P_BAND_NODE_MASS = 54    # band node mass [kg]
P_FRICTION_STEP = 55     # step h of the local implicit friction (0: friction explicit) [s]
P_SHEAVE_ELASTIC = 56    # 1: elastic sheaves (groove opening and tilt, kernel.sheave), 0: rigid
P_K_OPEN_P = 57          # primary groove-opening modal stiffness (0: held at 0) [N m/rad]
P_K_OPEN_S = 58          # secondary groove-opening modal stiffness [N m/rad]
P_K_TILT_P = 59          # primary sheave-tilt modal stiffness (0: held at 0) [N m/rad]
P_K_TILT_S = 60          # secondary sheave-tilt modal stiffness [N m/rad]
P_C_OPEN_P = 61          # primary groove-opening modal damping [N m s/rad]
P_C_OPEN_S = 62          # secondary groove-opening modal damping [N m s/rad]
P_C_TILT_P = 63          # primary sheave-tilt modal damping [N m s/rad]
P_C_TILT_S = 64          # secondary sheave-tilt modal damping [N m s/rad]
P_BAND_STEP = 65         # substep of the band nodes integrated by the kernel (band_substeps;
                         # 0: the band nodes are the solver's, on its step) [s]
P_STOP_K = 66            # moveable sheaves' end stops: stiffness (0: no stops) [N/m]
P_STOP_C = 67            # end stops: damping while pressed [N s/m]
P_STOP_P_LO = 68         # primary sheave travel at its open stop (variator.ratio_max) [m]
P_STOP_P_HI = 69         # primary sheave travel at its closed stop (variator.ratio_min) [m]
P_STOP_S_LO = 70         # secondary sheave travel at its open stop (variator.ratio_min) [m]
P_STOP_S_HI = 71         # secondary sheave travel at its closed stop (variator.ratio_max) [m]
P_BAND_FLOW = 72         # 1: the band is the flowing band of kernel.band_flow (no band nodes)
P_BAND_EA = 73           # flowing band: the pack's axial stiffness EA [N]
P_BAND_C_MAT = 74        # flowing band: damping per unit strain rate, link damping x l0 [N s]
P_BAND_MPL = 75          # flowing band: the pack's mass per length m' [kg/m]
P_BAND_K_TILT = 76       # flowing band: a saddle's tilt stiffness against the band [N m/rad]

# --- accumulators acc[A_*]: carried between calls, and the outputs of the last call -----------
A_T_LAST = 0             # time of the last call that advanced the integrals [s]
A_WORK_IN = 1            # integral of the input power [J]
A_WORK_OUT = 2           # integral of the brake power [J]
A_WORK_DISS = 3          # integral of every dissipated power [J]
A_WORK_CLAMP = 4         # integral of the clamping forces' power on the sheaves, and of the
                         # crowns' share of the groove motion (band.crown_forces) [J]
A_CTRL_INT = 5           # integral of the ratio controller's travel error [m s]
A_STATUS = 6             # first watchdog status (OK, BAD_*), latched
A_BAD_INDEX = 7          # segment index where it tripped
A_BAD_VALUE = 8          # penetration [m] or strain that tripped it
A_POTENTIAL = 9          # elastic energy stored in every contact, link and shaft [J]
A_TORQUE_IN = 10         # input torque on the primary (servo or primary shaft) [N m]
A_TORQUE_BELT_P = 11     # belt friction torque on the primary pulley [N m]
A_TORQUE_BELT_S = 12     # belt friction torque on the secondary pulley [N m]
A_TORQUE_OUT = 13        # brake torque on the load [N m]
A_CLAMP_P = 14           # primary clamping force applied [N]
A_CLAMP_S = 15           # secondary clamping force applied [N]
A_AXIAL_P = 16           # axial wedge reaction on the primary moveable sheave [N]
A_AXIAL_S = 17           # axial wedge reaction on the secondary moveable sheave [N]
A_POWER_IN = 18          # input power [W]
A_POWER_OUT = 19         # brake power [W]
A_POWER_DISS = 20        # dissipated power [W]
A_POWER_CLAMP = 21       # clamping power [W]
A_SHAFT_S = 22           # secondary shaft torque [N m]
A_RATIO_GEO = 23         # geometric ratio from the sheave positions (chordal radii)
A_CALLS = 24             # number of calls
A_BAD_KIND = 25          # contact kind (KIND_*) of the deepest penetration when tripped
# time integrals (window means are differences of these, exact for any sampling)
A_INT_TORQUE_IN = 26
A_INT_TORQUE_BELT_P = 27
A_INT_TORQUE_BELT_S = 28
A_INT_POWER_BELT_S = 29
A_INT_CLAMP_P = 30
A_INT_CLAMP_S = 31
A_INT_OMEGA_P = 32
A_INT_OMEGA_S = 33
A_INT_RATIO_GEO = 34
A_CLAMP_P_DES = 35       # primary force the ratio controller demands [N]
A_FRICTION_ITERS = 36    # Newton iterations of the implicit friction in the last call
A_BAND_SUB_DISS = 37     # energy the band dissipated in the substeps before this call [J]
A_BAND_SUB_CROWN = 38    # the crowns' work on the groove motion in those substeps [J]

# --- per-segment diagnostics seg_out[k, S_*] --------------------------------------------------
S_FACE_ROCK = 0          # face force at the rocking edge on the next segment [N]
S_FACE_TOP = 1           # face force at the upper face point [N] (S_FACE_ROCK + 1)
S_GAP = 2                # gap to the next segment at its nearer face point (< 0: pressed) [m]
S_WEDGE_P = 3            # flank normal force N summed over the flank points, primary [N]
S_WEDGE_S = 4            # the same on the secondary (S_WEDGE_P + 1)
S_FRIC_T_P = 5           # tangential friction force, primary [N]
S_FRIC_T_S = 6           # (S_FRIC_T_P + 1)
S_SLIDE_P = 7            # tangential sliding speed against the sheave, primary [m/s]
S_SLIDE_S = 8            # (S_SLIDE_P + 1)

# --- per-band-node diagnostics band_out[j, B_*] -----------------------------------------------
B_TENSION = 0            # tension of the link from node j to node j + 1 [N]
B_SADDLE_NORMAL = 1      # saddle normal force on the node [N]
B_SADDLE_FRICTION = 2    # saddle friction force on the node [N]
B_SLIDE = 3              # weighted sliding speed of the node on the saddles [m/s]

# --- the flowing band (kernel.band_flow) flow[k, FL_*]: span k (saddle k -> k + 1), saddle k --
FL_REST = 0              # state: rest length of the band material in span k [m]
FL_SLIP = 1              # state: slip rate of the band over saddle k, forward positive [m/s]
FL_TENSION = 2           # state: tension of span k at the last call [N]
FL_X = 3                 # saddle point of segment k, x [m]
FL_Y = 4                 # saddle point of segment k, y [m]
FL_L = 5                 # path length of span k [m]
FL_LDOT = 6              # its rate [m/s]
FL_G0X = 7               # d L_k / d P of the four points its curve runs through:
FL_G0Y = 8               # saddles k - 1 (G0), k (G1), k + 1 (G2), k + 2 (G3)
FL_G1X = 9
FL_G1Y = 10
FL_G2X = 11
FL_G2Y = 12
FL_G3X = 13
FL_G3Y = 14
FL_BX = 15               # work: sum over the spans of d L / d P_k at saddle k (the turning)
FL_BY = 16
FL_A = 17                # work: d T_k / d (dm_k/dt) = (h EA + c l0) / m_k [N s/m]
FL_T0 = 18               # work: tension of span k at zero slip [N]
FL_MU_N = 19             # work: friction capacity mu_b N of saddle k [N]
FL_DIAG = 20             # work: Newton matrix diagonal
FL_R = 21                # work: residual r_k
FL_DW = 22               # work: Newton step
FL_WORK_C = 23           # work: cyclic Thomas sweep
FL_WORK_Y = 24
FL_WORK_Z = 25

# --- per-segment work values of one call scratch[k, SC_*] -------------------------------------
SC_COS = 0               # cos theta
SC_SIN = 1               # sin theta
SC_KAPPA = 2             # saddle crown curvature [1/m]
SC_KAPPA_DX = 3          # d kappa / d x [1/m^2]
SC_KAPPA_DY = 4          # d kappa / d y [1/m^2]
SC_DV_DKAPPA = 5         # d V / d kappa summed over the band nodes on this saddle [J m]
SC_N_FLANK = 6           # flank normal force N of the flank point (pulley j, side i) in column
SC_N_FLANK_P1 = 7        # SC_N_FLANK + 2 j + i [N] (read by the implicit flank friction)
SC_N_FLANK_S0 = 8
SC_N_FLANK_S1 = 9
SC_KAPPA_DRUN_P = 10     # d kappa / d R_run of the primary (the crown follows the running circle)
SC_KAPPA_DRUN_S = 11     # the same for the secondary (SC_KAPPA_DRUN_P + 1)

# --- drive coordinates, offsets from 3 n + 2 nb -----------------------------------------------
D_THETA_P = 0            # primary pulley angle [rad]
D_THETA_S = 1            # secondary pulley angle [rad]
D_X_P = 2                # primary moveable sheave travel, positive closing the groove [m]
D_X_S = 3                # secondary moveable sheave travel [m]
D_THETA_M = 4            # motor rotor angle [rad]
D_THETA_L = 5            # load inertia angle [rad]
# groove half-angle change of each pulley (both sheaves mirror-symmetric, kernel.sheave):
# delta_beta(phi) = e + a cos(phi) + b sin(phi), phi the polar angle about the pulley centre
D_OPEN_P = 6             # primary uniform groove opening e [rad]
D_TILT_A_P = 7           # primary load-following tilt, cos term a [rad]
D_TILT_B_P = 8           # primary load-following tilt, sin term b [rad]
D_OPEN_S = 9             # secondary e [rad]
D_TILT_A_S = 10          # secondary a [rad]
D_TILT_B_S = 11          # secondary b [rad]
N_RIGID_DRIVE = D_THETA_L + 1  # drive coordinates of the rigid model (pulleys, sheaves, motor, load)

# --- watchdog status codes and the contact kinds it names -------------------------------------
OK, BAD_NUMBER, BAD_PENETRATION, BAD_STRAIN, BAD_SPEED = 0, 1, 2, 3, 4
KIND_NAMES = ("", "wedge", "face", "saddle", "ear")
KIND_WEDGE, KIND_FACE, KIND_SADDLE, KIND_EAR = 1, 2, 3, 4


def _table(prefix: str) -> tuple[str, ...]:
    """Names of the constants ``prefix*`` in slot order (lower case, prefix dropped); refuses
    a table whose slots are not 0, 1, ..., n - 1 (a duplicate or a hole)."""
    items = sorted((v, k[len(prefix):].lower()) for k, v in globals().items()
                   if k.startswith(prefix) and isinstance(v, int))
    if [v for v, _ in items] != list(range(len(items))):
        raise RuntimeError(f"slot constants {prefix}* are not 0..{len(items) - 1}: {items}")
    return tuple(name for _, name in items)


PAR_NAMES = _table("P_")
ACC_NAMES = _table("A_")
SEG_COLS = _table("S_")
BAND_COLS = _table("B_")
SCRATCH_COLS = _table("SC_")
FLOW_COLS = _table("FL_")
DRIVE_COORDS = _table("D_")
P = {name: i for i, name in enumerate(PAR_NAMES)}
A = {name: i for i, name in enumerate(ACC_NAMES)}
S = {name: i for i, name in enumerate(SEG_COLS)}
B = {name: i for i, name in enumerate(BAND_COLS)}
N_DRIVE = len(DRIVE_COORDS)
# the laws index the secondary's column as the primary's + j (j = 0 primary, 1 secondary)
assert S_WEDGE_S == S_WEDGE_P + 1 and S_FRIC_T_S == S_FRIC_T_P + 1 and S_SLIDE_S == S_SLIDE_P + 1
assert S_FACE_TOP == S_FACE_ROCK + 1 and SC_KAPPA_DRUN_S == SC_KAPPA_DRUN_P + 1
assert KIND_NAMES[KIND_WEDGE] == "wedge" and KIND_NAMES[KIND_EAR] == "ear"


def make_par(**values) -> np.ndarray:
    """The parameter vector, every slot named by its PAR_NAMES key (unset slots are 0)."""
    par = np.zeros(len(PAR_NAMES))
    for k, v in values.items():
        par[P[k]] = v
    return par


class KernelBuffers(NamedTuple):
    """Every array one ``belt_forces`` call works on, built once by :func:`make_buffers`.

    Call the kernel as ``belt_forces(t, q, qd, *buffers)`` (numba dispatches seven arrays
    faster than one named tuple: about 0.7 us of a 10 us call). The segment and band-node
    counts are the row counts of ``seg_out`` and ``band_out``."""

    f: np.ndarray         # (3 n + 2 nb + N_DRIVE,) generalised forces, RHS of M q'' = f
    par: np.ndarray       # (len(PAR_NAMES),) parameters, shared with the caller (not copied)
    hint: np.ndarray      # (nb,) int64: segment each band node rests on, updated every call
    acc: np.ndarray       # (len(ACC_NAMES),) accumulators
    seg_out: np.ndarray   # (n, len(SEG_COLS))
    band_out: np.ndarray  # (nb, len(BAND_COLS))
    scratch: np.ndarray   # (n, len(SCRATCH_COLS))
    flow: np.ndarray      # (n, len(FLOW_COLS)) with the flowing band, else (0, ...)

    def restart(self, hint) -> None:
        """Zero the accumulators and reset the band hints: the next call evaluates a state
        afresh, as if at the start of a run."""
        self.acc[:] = 0.0
        self.hint[:] = hint


def make_buffers(par: np.ndarray, n_segments: int, hint, flow_rest=None,
                 flow_tension: float = 0.0) -> KernelBuffers:
    """Buffers for a belt of ``n_segments`` segments and ``len(hint)`` band nodes; ``par`` is
    used as is (the caller may change its slots between calls), ``hint`` is copied. With the
    flowing band (par[P_BAND_FLOW] = 1) the band has no coordinates, ``len(hint)`` is n (its
    rows are the saddles), ``flow_rest`` (n,) is the material's rest length in each span and
    ``flow_tension`` the spans' tension the first call takes for the saddles' pressure."""
    n, nb = int(n_segments), len(hint)
    flowing = par[P_BAND_FLOW] != 0.0
    flow = np.zeros((n if flowing else 0, len(FLOW_COLS)))
    if flowing:
        flow[:, FL_REST] = flow_rest
        flow[:, FL_TENSION] = flow_tension
    return KernelBuffers(f=np.zeros(3 * n + (0 if flowing else 2 * nb) + N_DRIVE), par=par,
                         hint=np.array(hint, dtype=np.int64), acc=np.zeros(len(ACC_NAMES)),
                         seg_out=np.zeros((n, len(SEG_COLS))),
                         band_out=np.zeros((nb, len(BAND_COLS))),
                         scratch=np.zeros((n, len(SCRATCH_COLS))), flow=flow)


__all__ = [name for name in list(globals()) if name.isupper()] + [
    "make_par", "KernelBuffers", "make_buffers"]
