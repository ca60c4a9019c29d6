"""Fingerprint of short runs: a refactoring that claims "results do not change" must keep the
state arrays of the uncoupled runs bit for bit (sha256 of their bytes), and every array to
1e-12 (1e-9 for the coupled circuit) by three weighted sums. Cases: the default (i = 1,
72 segments) and the i = 2 case of the slow tests (80 segments, h = 5e-7 s), each for a few
milliseconds with the load ramped in, so every contact law, the drive, the controller and the
recorder take part; and a coupled-circuit run with the induction-motor driveline.

A change that is meant to move the physics regenerates the fingerprints deliberately
(``python tests/regression/test_fingerprint.py --write --reference`` on each kind of machine it
knows, see CROSS_HOST_RTOL) and says so in its commit message.
"""
from __future__ import annotations

import hashlib
import json
import sys
from pathlib import Path

import numpy as np
import pytest

FILE = Path(__file__).with_name("fingerprints.json")
SHORT = ["solver.end_time=0.004", "solver.steady_window=0.002", "operating.load_ramp_start=0",
         "operating.load_ramp_duration=0.002", "solver.sample_period=2e-4"]
CASES = {
    "default": SHORT,
    # the band chain implicit, its nodes in the kernel (issue 13)
    "band_implicit": SHORT + ['solver.band_integration="implicit"'],
    # the band nodes on the kernel's own substeps (issue 13)
    "band_substeps": SHORT + ['solver.band_integration="substeps"'],
    "ratio_2": SHORT + ["operating.ratio=2", "belt.n_elements=80", "solver.step_size=5e-7",
                        "operating.load_torque=59"],
    # the coupled circuit (48 kN from the line pressure) and the induction-motor driveline
    "hydraulic_motor": ["solver.end_time=0.002", "solver.steady_window=0.001",
                        "operating.load_ramp_start=0", "operating.load_ramp_duration=0.001",
                        "solver.sample_period=1e-4", "solver.step_size=2.5e-7",
                        "hydraulics.enabled=true", "operating.drive=\"motor\""],
}


# Bit for bit holds where a run's arithmetic is the kernel's and Exudyn's alone. Found on a fresh
# machine (numpy 2.4): the scalar series (energies and powers summed by numpy) moved in their
# last bits, and the coupled circuit (its stepper's numpy / scipy arithmetic feeds the clamping
# forces back) moved every array a little, while the uncoupled runs' states stayed identical.
# So every array also gets three weighted sums, compared to MOMENT_RTOL of its magnitude: the
# scalars of every case and all arrays of the coupled case are checked by those; the uncoupled
# cases' state arrays stay bit for bit.
MOMENT_RTOL = {"exact": 1e-12, "coupled": 1e-9}
COUPLED = {"hydraulic_motor"}
# Bit for bit holds on one kind of CPU only: numba compiles the kernel for the host, and the
# math library picks its routines by the CPU's features, so another CPU rounds differently and
# 4 ms of a belt in micro-slip grow that (measured on an AMD EPYC znver3 against the
# fingerprints of the earlier machine, the same code, of each array's magnitude: positions
# 9e-7 to 2.5e-4, velocities 4e-3, contact forces 1.5e-2 as contacts flicker on and off, scalar
# series 9e-3). So fingerprints are kept per host ("hosts": llvm's CPU name and a hash of its
# features); a host with its own set is held bit for bit to it, any other host to the reference
# set (the first one written) within CROSS_HOST_RTOL, four times the spread measured.
CROSS_HOST_RTOL = {"time": 1e-12, "segment_pose": 1e-3, "band_position": 1e-3,
                   "segment_velocity": 2e-2, "band_forces": 6e-2, "segment_forces": 6e-2,
                   "scalars": 4e-2}
REFERENCE = "reference"


def moments(x) -> list[float]:
    """Three weighted sums of an array (weights fixed), the last one sum |x|: a change of the
    physics moves them by far more than rounding does."""
    x = np.asarray(x, dtype=float).ravel()
    i = np.arange(x.size)
    return [float(np.dot(x, 1.0 + i / max(x.size, 1))), float(np.dot(x, np.cos(0.37 * i))),
            float(np.abs(x).sum())]


def fingerprint(overrides) -> dict:
    """sha256 of every state array and moments of every array of the run's result (metadata
    and wall time excluded; the scalar series have no hash, their numpy sums are not bit-stable)."""
    from pushbelt.simulation import simulate
    from pushbelt.case import load_case

    result = simulate(load_case(None, overrides))
    arrays = {"time": result.time, "scalars": result.scalars,
              "segment_pose": result.segment_pose, "segment_velocity": result.segment_velocity,
              "segment_forces": result.segment_forces, "band_position": result.band_position,
              "band_forces": result.band_forces}
    return {"sha256": {k: hashlib.sha256(np.ascontiguousarray(v).tobytes()).hexdigest()
                       for k, v in sorted(arrays.items()) if k != "scalars"},
            "moments": {k: moments(v) for k, v in sorted(arrays.items())}}


def host() -> str:
    """The CPU numba compiles the kernel for: llvm's name for it and a hash of its features."""
    import llvmlite.binding as llvm

    features = hashlib.sha256(str(llvm.get_host_cpu_features()).encode()).hexdigest()[:12]
    return f"{llvm.get_host_cpu_name()}-{features}"


def stored(name) -> tuple[dict, bool]:
    """The fingerprint of case ``name`` for this host and True; else the reference set's (or,
    for a case added after it, the first host's that has it) and False."""
    sets = json.loads(FILE.read_text())["hosts"]
    here = host()
    if name in sets.get(here, {}):
        return sets[here][name], True
    for key in [REFERENCE, *sorted(sets)]:
        if name in sets[key]:
            return sets[key][name], False
    raise KeyError(f"no fingerprint of {name}: write them (--write)")


@pytest.mark.parametrize("name", sorted(CASES))
def test_short_run_is_bit_identical_to_its_fingerprint(name):
    expected, own = stored(name)
    got = fingerprint(CASES[name])
    coupled = name in COUPLED
    for key, want in expected["moments"].items():
        rtol = MOMENT_RTOL["coupled" if coupled else "exact"] if own else CROSS_HOST_RTOL[key]
        have = got["moments"][key]
        scale = max(abs(want[2]), 1e-300)
        off = max(abs(a - b) for a, b in zip(have, want)) / scale
        assert off <= rtol, f"{key} moved by {off:.3g} of its magnitude (allowed {rtol:g})"
    if own and not coupled:
        assert got["sha256"] == expected["sha256"]


if __name__ == "__main__" and "--write" in sys.argv:
    # --write: this host's set (the reference too with --reference); the others stay
    data = json.loads(FILE.read_text()) if FILE.exists() else {"hosts": {}}
    new = {k: fingerprint(v) for k, v in CASES.items()}
    data["hosts"][host()] = new
    if "--reference" in sys.argv or REFERENCE not in data["hosts"]:
        data["hosts"][REFERENCE] = new
    tmp = FILE.with_suffix(".tmp")
    tmp.write_text(json.dumps(data, indent=1) + "\n")
    tmp.replace(FILE)
    print(f"wrote {FILE} for {host()}")
