"""Helpers the kernel tests share."""
import numpy as np

from multibody import kernel as K


def crown_share(par, q, v, n, hint, alpha):
    """dV/dx of each sheave travel through the crowns (sum dV/dkappa dkappa/dR_run
    dR_run/dx, dR_run/dx = 1 / (2 tan alpha)): what crown_forces leaves off the sheaves."""
    buf = K.make_buffers(par, n, hint)
    K.belt_forces(0.0, q, v, *buf)
    sc = buf.scratch
    return [float(np.sum(sc[:, K.SC_DV_DKAPPA] * sc[:, K.SC_KAPPA_DRUN_P + j]))
            / (2.0 * np.tan(alpha)) for j in range(2)]


def assert_forces_are_the_gradient(f, q, idx, potential, step_of, unapplied=None):
    """f[i] = -dV/dq_i by central differences for every i in idx (``potential(q)`` -> V,
    ``step_of(i)`` -> the difference step), less any share the kernel deliberately leaves off a
    coordinate (``unapplied``: {index: dV/dq_i share}, the crowns on the sheave travels): each
    within 2e-3 of max(1, |f_i|) plus 1e-2 N, the worst relative error below 2e-3."""
    unapplied = unapplied or {}
    worst = 0.0
    for i in idx:
        step = step_of(i)
        qp, qm = q.copy(), q.copy()
        qp[i] += step
        qm[i] -= step
        grad = (potential(qp) - potential(qm)) / (2 * step) - unapplied.get(i, 0.0)
        scale = max(1.0, abs(f[i]))
        worst = max(worst, abs(f[i] + grad) / scale)
        assert abs(f[i] + grad) < 2e-3 * scale + 1e-2, (i, f[i], -grad)
    assert worst < 2e-3
