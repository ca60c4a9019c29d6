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
