"""The belt's force laws in one compiled kernel (numba), called once per force evaluation.

One module per law family, each law an inlined ``@numba.njit`` helper whose docstring names its
DESIGN.md section or equation, assembled in :mod:`.assembly`:

- :mod:`.slots`: the name of every slot of ``par``, ``acc``, ``seg_out``, ``band_out``,
  ``scratch`` and of the drive coordinates; :class:`KernelBuffers` and :func:`make_buffers`.
- :mod:`.penalty`: the compression-only penalty law, the smooth step, point velocity.
- :mod:`.wedge`: flank points on the sheaves, with the tangent-point reference shift and
  flank friction; the groove radii from the sheave travel; the strand angle.
- :mod:`.faces`: rocking edge and upper face point on the next segment.
- :mod:`.band`: band links, band nodes on the crowned saddles and under the ears, the crown's
  gradient terms.
- :mod:`.band_substeps`: the band nodes on their own substeps of the solver's step.
- :mod:`.band_implicit`: the band chain's stiffness implicit (its modified-mass kick).
- :mod:`.band_flow`: the flowing band (belt.band_model = "flow", experimental): no band nodes,
  a massless band on the saddle points whose material flows over them; its state in ``flow``.
- :mod:`.drive`: speed servo or induction motor and primary shaft (ERRATA 25), secondary shaft,
  load inertia and brake (ERRATA 26), ratio controller and sheave clamping.
- :mod:`.bookkeeping`: watchdog, outputs, works and time integrals.

Coordinates (absolute, planar): segment k -> (x, y, theta) at its pitch point, tangent
t = (cos theta, sin theta), outward normal u = (sin theta, -cos theta) (the belt runs
counter-clockwise); band node j -> (x, y); then theta_p, theta_s (pulleys), x_p, x_s (moveable
sheave travel, positive closing the groove), theta_m (motor), theta_l (load).

Every elastic force is the exact gradient of the energy the law adds to ``A_POTENTIAL``
(tests/unit/test_multibody_kernel.py checks it by finite differences): a law whose reference
geometry moves with a coordinate (the tangent-point shift, the crown) adds that derivative too.

Usage: ``buf = make_buffers(par, n_segments, hint)``, then ``belt_forces(t, q, qd, *buf)``;
with the band nodes in the kernel (par[P_BAND_STEP] > 0) also
``catch_up(q_solver, v_half, q_from, q_to, q, qd, *buf, first)`` before each call (it runs
``band_substeps``) and ``band_kick(...)`` after it, the kick's accelerations f / m or, with the
chain implicit, ``solve_chain(q, f, out, par, band_out, work, ib, h)`` (multibody.simulate).
Velocity Verlet's half-kicks around a call with the band in Exudyn: ``half_step_velocity``
and ``complete_kick`` (kernel.verlet).
"""
from __future__ import annotations

import hashlib
import os
from pathlib import Path

from multibody.kernel import slots as _slots
from multibody.kernel.assembly import belt_forces
from multibody.kernel.band_implicit import W_COLUMNS as BAND_CHAIN_COLUMNS
from multibody.kernel.band_flow import place_band
from multibody.kernel.band_implicit import solve_chain
from multibody.kernel.band_substeps import band_kick, band_substeps, catch_up
from multibody.kernel.verlet import complete_kick, half_step_velocity
from multibody.kernel.slots import *  # noqa: F401,F403 - the slot names are the kernel's API

__all__ = ["belt_forces", "band_substeps", "catch_up", "band_kick", "solve_chain", "place_band",
           "BAND_CHAIN_COLUMNS", "half_step_velocity", "complete_kick", *_slots.__all__]


def _dependencies() -> list[Path]:
    """Every source compiled into belt_forces: this package and variator/geometry.py (the strand
    angle)."""
    import variator.geometry

    here = Path(__file__).resolve().parent
    return sorted(here.glob("*.py")) + [Path(variator.geometry.__file__).resolve()]


def _refresh_stale_cache(stamp: Path | None = None, flush=None) -> bool:
    """Flush the numba caches of belt_forces and band_substeps when a source compiled into
    them changed.

    numba's cache watches only the file of the cached function (assembly.py); the inlined laws
    and the frozen slot numbers come from the other modules, so an edit there would otherwise
    run the old machine code. The stamp (sha256 of every dependency) sits next to the cache.
    Returns whether it flushed."""
    digest = hashlib.sha256()
    for path in _dependencies():
        digest.update(path.read_bytes())
    value = digest.hexdigest()
    if stamp is None:
        stamp = Path(belt_forces.stats.cache_path) / "belt_forces.sources.sha256"
    try:
        if stamp.read_text() == value:
            return False
    except OSError:
        pass
    if flush is None:
        belt_forces.recompile()  # drops the cached code; compiles at the next call
        band_substeps.recompile()
        solve_chain.recompile()
        catch_up.recompile()
        band_kick.recompile()
        place_band.recompile()
    else:
        flush()
    try:
        stamp.parent.mkdir(parents=True, exist_ok=True)
        tmp = stamp.with_name(f"{stamp.name}.{os.getpid()}.tmp")
        tmp.write_text(value)
        os.replace(tmp, stamp)
    except OSError:  # a read-only install: nothing was cached there either
        pass
    return True


if hasattr(belt_forces, "stats"):  # not under NUMBA_DISABLE_JIT
    _refresh_stale_cache()
