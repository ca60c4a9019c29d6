"""Read a results folder (one multibody run) or a sweep folder into a small validated object.

A run folder holds ``results.npz`` (arrays + ``metadata_json``) and ``summary.json`` as written by
``pushbelt simulate``; a sweep folder holds ``sweep.csv`` and ``points/<id>/``. Whatever is wrong
with a folder (missing, truncated, written by another version, wrong keys or shapes) becomes a
:class:`ResultsError` with ``exit_status = 2`` and a message that says what and where, never a
traceback. This module imports numpy and the standard library only (not pushbelt): the case is
read back from the TOML text in the metadata with :mod:`tomllib`.
"""
from __future__ import annotations

import csv
import io
import json
import math
import tomllib
import zipfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

RESULTS_NAME = "results.npz"
SUMMARY_NAME = "summary.json"
SWEEP_NAME = "sweep.csv"
# Results format this reader understands; a file that declares another one is refused.
SUPPORTED_FORMATS = (1,)

ARRAY_KEYS = ("time", "scalars", "segment_pose", "segment_velocity", "segment_forces",
              "band_position", "band_forces", "scalar_names", "segment_force_names",
              "band_force_names", "metadata_json")
SCALAR_NAMES = ("omega_p", "omega_s", "ratio_geo", "torque_in", "torque_belt_p",
                "torque_belt_s", "clamp_p", "clamp_s", "power_in", "power_out")
SEGMENT_FORCE_NAMES = ("face_rock", "face_top", "gap", "wedge_p", "wedge_s", "fric_t_p",
                       "fric_t_s", "slide_p", "slide_s")
BAND_FORCE_NAMES = ("tension",)
RUN_META_KEYS = ("r_running", "wraps", "half_wedge_angle", "friction", "window_start",
                 "window_end", "segment_length")
HYDRAULICS_PREFIX = "hydraulics_"  # results arrays of the coupled circuit (multibody.clamping)
TEXT_COLUMNS = frozenset({"point_id", "model", "status", "error", "regime", "warnings"})


class ResultsError(Exception):
    """A results or sweep folder that cannot be read (missing, truncated, other version)."""

    exit_status = 2


@dataclass
class RunResults:
    """One multibody run: time series by name, per-segment and per-band-link arrays by name,
    the run metadata, the summary and the case (nested dict parsed from the TOML text)."""

    path: Path
    time: np.ndarray
    scalars: dict[str, np.ndarray]
    segment_pose: np.ndarray       # (T, N, 3): x, y, theta of each segment's pitch point
    segment_velocity: np.ndarray   # (T, N, 3)
    segment: dict[str, np.ndarray]  # name -> (T, N)
    band_position: np.ndarray      # (T, Nb, 2)
    band: dict[str, np.ndarray]    # name -> (T, Nb)
    meta: dict
    summary: dict
    case: dict
    status: str = "complete"
    notes: list[str] = field(default_factory=list)
    # the coupled circuit's series (hydraulics.enabled): name -> array at every coupling step
    # ("time" [s], "p_primary", "p_secondary", ... [Pa], "spool" [-1, 1], forces [N]); empty
    # for a run without the circuit
    hydraulics: dict[str, np.ndarray] = field(default_factory=dict)

    @property
    def n_segments(self) -> int:
        return self.segment_pose.shape[1]

    def window(self) -> np.ndarray:
        """Mask of the samples in the steady window [window_start, window_end]."""
        t0 = float(self.meta["window_start"])
        t1 = float(self.meta["window_end"])
        return (self.time >= t0 - 1e-12) & (self.time <= t1 + 1e-12)

    def case_value(self, dotted: str, default=None):
        section, _, key = dotted.partition(".")
        return self.case.get(section, {}).get(key, default)

    @property
    def center_distance(self) -> float:
        return float(self.case_value("variator.center_distance"))


@dataclass
class SweepResults:
    """A sweep folder: its table rows (parsed), the columns, and the base case when a point's
    metadata carries one (else an empty dict)."""

    path: Path
    rows: list[dict]
    columns: list[str]
    case: dict
    notes: list[str] = field(default_factory=list)

    def point_dir(self, row) -> Path:
        return self.path / "points" / str(row.get("point_id"))

    def case_value(self, dotted: str, default=None):
        section, _, key = dotted.partition(".")
        return self.case.get(section, {}).get(key, default)


def load(path) -> RunResults | SweepResults:
    """A run folder (results.npz) or a sweep folder (sweep.csv); ResultsError otherwise."""
    folder = Path(path)
    if not folder.exists():
        raise ResultsError(f"{folder}: no such folder")
    if not folder.is_dir():
        raise ResultsError(f"{folder}: not a folder (give the folder that holds "
                           f"{RESULTS_NAME} or {SWEEP_NAME})")
    if (folder / SWEEP_NAME).is_file():
        return load_sweep(folder)
    if (folder / RESULTS_NAME).exists():
        return load_run(folder)
    raise ResultsError(f"{folder}: neither {RESULTS_NAME} (a run folder, from `pushbelt simulate "
                       f"--out`) nor {SWEEP_NAME} (a sweep folder, from `pushbelt sweep --out`)")


def _read_npz(file: Path) -> dict[str, np.ndarray]:
    try:
        with np.load(file, allow_pickle=False) as data:
            return {k: data[k] for k in data.files}
    except FileNotFoundError:
        raise ResultsError(f"{file}: missing") from None
    except (zipfile.BadZipFile, EOFError, OSError, ValueError, KeyError) as err:
        raise ResultsError(f"{file}: truncated or not a results file ({type(err).__name__}: "
                           f"{err}); rerun the simulation") from None


def _names(arrays, key, file, required) -> list[str]:
    names = [str(n) for n in np.asarray(arrays[key]).ravel()]
    missing = [n for n in required if n not in names]
    if missing:
        raise ResultsError(f"{file}: {key} lacks {', '.join(missing)}; written by another "
                           f"version of pushbelt (rerun the simulation with this one)")
    return names


def load_run(path) -> RunResults:
    """Read and check one run folder."""
    folder = Path(path)
    if not folder.is_dir():
        raise ResultsError(f"{folder}: no such folder")
    file = folder / RESULTS_NAME
    arrays = _read_npz(file)
    if "law_slip" in arrays and "segment_pose" not in arrays:
        raise ResultsError(f"{file}: a point of the analytic sweep model, which has no belt to "
                           f"post-process; give the sweep folder (with {SWEEP_NAME}) instead")
    missing = [k for k in ARRAY_KEYS if k not in arrays]
    if missing:
        raise ResultsError(f"{file}: lacks the arrays {', '.join(missing)}; not a multibody "
                           f"results file of this version of pushbelt")
    try:
        meta_all = json.loads(str(arrays["metadata_json"]))
    except (json.JSONDecodeError, TypeError) as err:
        raise ResultsError(f"{file}: unreadable metadata_json ({err})") from None
    fmt = meta_all.get("results_format", 1)
    if fmt not in SUPPORTED_FORMATS:
        raise ResultsError(f"{file}: results format {fmt!r}; this version reads "
                           f"{', '.join(map(str, SUPPORTED_FORMATS))}")
    run = meta_all.get("run")
    if not isinstance(run, dict):
        raise ResultsError(f"{file}: metadata lacks the run description ('run'); written by "
                           f"another version of pushbelt")
    lacking = [k for k in RUN_META_KEYS if k not in run]
    if lacking:
        raise ResultsError(f"{file}: run metadata lacks {', '.join(lacking)}; written by another "
                           f"version of pushbelt")
    try:
        case = tomllib.loads(meta_all.get("case_toml", ""))
    except tomllib.TOMLDecodeError as err:
        raise ResultsError(f"{file}: the case in its metadata is not valid TOML ({err})") from None
    if "variator" not in case or "center_distance" not in case["variator"]:
        raise ResultsError(f"{file}: the metadata carries no case (variator.center_distance)")
    s_names = _names(arrays, "scalar_names", file, SCALAR_NAMES)
    f_names = _names(arrays, "segment_force_names", file, SEGMENT_FORCE_NAMES)
    b_names = _names(arrays, "band_force_names", file, BAND_FORCE_NAMES)
    time = np.asarray(arrays["time"], dtype=float)
    n_t = time.shape[0]
    shapes = {"scalars": (n_t, len(s_names)), "segment_forces": (n_t, None, len(f_names)),
              "segment_pose": (n_t, None, 3), "segment_velocity": (n_t, None, 3),
              "band_position": (n_t, None, 2), "band_forces": (n_t, None, len(b_names))}
    for key, want in shapes.items():
        got = arrays[key].shape
        if len(got) != len(want) or any(w is not None and g != w for g, w in zip(got, want)):
            raise ResultsError(f"{file}: {key} has shape {got}, expected "
                               f"{tuple('N' if w is None else w for w in want)}")
    n = arrays["segment_pose"].shape[1]
    if arrays["segment_forces"].shape[1] != n or arrays["segment_velocity"].shape[1] != n:
        raise ResultsError(f"{file}: per-segment arrays disagree on the segment count")
    if n_t < 2:
        raise ResultsError(f"{file}: holds {n_t} sample(s); the run stopped at once")
    summary = meta_all.get("summary") or {}
    sfile = folder / SUMMARY_NAME
    if sfile.exists():
        try:
            summary = json.loads(sfile.read_text())
        except (json.JSONDecodeError, UnicodeDecodeError) as err:
            raise ResultsError(f"{sfile}: not valid JSON ({err})") from None
    scal = {name: np.asarray(arrays["scalars"][:, i], dtype=float) for i, name in enumerate(s_names)}
    seg = {name: np.asarray(arrays["segment_forces"][:, :, i], dtype=float)
           for i, name in enumerate(f_names)}
    band = {name: np.asarray(arrays["band_forces"][:, :, i], dtype=float)
            for i, name in enumerate(b_names)}
    status = str(meta_all.get("status", summary.get("status", "complete")))
    res = RunResults(path=folder, time=time, scalars=scal,
                     segment_pose=np.asarray(arrays["segment_pose"], dtype=float),
                     segment_velocity=np.asarray(arrays["segment_velocity"], dtype=float),
                     segment=seg, band_position=np.asarray(arrays["band_position"], dtype=float),
                     band=band, meta=run, summary=summary, case=case, status=status,
                     hydraulics={k[len(HYDRAULICS_PREFIX):]: np.asarray(v, dtype=float)
                                 for k, v in arrays.items() if k.startswith(HYDRAULICS_PREFIX)})
    if status != "complete":
        res.notes.append(f"the run is {status}: {summary.get('message', '')}".rstrip(": "))
    if res.window().sum() < 2:
        res.notes.append("the run stopped before its steady window; steady values are taken "
                         "over its last fifth instead")
        t_end = float(time[-1])
        res.meta = {**run, "window_start": t_end - 0.2 * (t_end - float(time[0])),
                    "window_end": t_end}
    return res


def parse_cell(text: str, column: str = ""):
    """A sweep.csv cell: '' -> None, true/false, int, float, else the text."""
    if text == "":
        return None
    if column in TEXT_COLUMNS:
        return text
    if text in ("true", "false"):
        return text == "true"
    for kind in (int, float):
        try:
            return kind(text)
        except ValueError:
            pass
    return text


def load_sweep(path) -> SweepResults:
    """Read DIR/sweep.csv (a torn last line is dropped and noted) and the base case of the
    first point whose results carry one."""
    folder = Path(path)
    file = folder / SWEEP_NAME
    try:
        data = file.read_bytes()
    except FileNotFoundError:
        raise ResultsError(f"{file}: missing") from None
    notes = []
    if data and not data.endswith(b"\n"):
        data = data[:data.rfind(b"\n") + 1]
        notes.append(f"{SWEEP_NAME}: the last line was torn (a sweep killed mid-write) and is "
                     f"left out")
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError:
        raise ResultsError(f"{file}: not a UTF-8 text table") from None
    reader = csv.reader(io.StringIO(text))
    header = next(reader, None)
    if not header:
        raise ResultsError(f"{file}: empty (no header); the sweep wrote nothing yet")
    if "point_id" not in header or "status" not in header:
        raise ResultsError(f"{file}: no point_id/status columns; not a pushbelt sweep table")
    rows = []
    for n, cells in enumerate(reader, start=2):
        if len(cells) != len(header):
            notes.append(f"{SWEEP_NAME} line {n}: {len(cells)} cells for {len(header)} columns, "
                         f"left out")
            continue
        rows.append({k: parse_cell(c, k) for k, c in zip(header, cells)})
    case: dict = {}
    for row in rows:
        case = _point_case(folder / "points" / str(row["point_id"]))
        if case:
            break
    return SweepResults(path=folder, rows=rows, columns=list(header), case=case, notes=notes)


def _point_case(point: Path) -> dict:
    """The case of one sweep point from its case.toml, results metadata or summary, {} when
    absent."""
    toml_file = point / "case.toml"
    if toml_file.exists():
        try:
            return tomllib.loads(toml_file.read_text())
        except Exception:  # noqa: BLE001 - fall back on the other files
            pass
    file = point / RESULTS_NAME
    if file.exists():
        try:
            with np.load(file, allow_pickle=False) as data:
                if "metadata_json" in data.files:
                    meta = json.loads(str(data["metadata_json"]))
                    if meta.get("case_toml"):
                        return tomllib.loads(meta["case_toml"])
        except Exception:  # noqa: BLE001 - a damaged point file only loses the base case
            pass
    sfile = point / SUMMARY_NAME
    if sfile.exists():
        try:
            summary = json.loads(sfile.read_text())
            if isinstance(summary.get("case"), dict):
                return summary["case"]
        except Exception:  # noqa: BLE001
            pass
    return {}


def column(rows, key, default=math.nan) -> np.ndarray:
    """One numeric column of sweep rows as floats (None and text -> default)."""
    out = []
    for r in rows:
        v = r.get(key)
        out.append(float(v) if isinstance(v, (int, float)) and not isinstance(v, bool) else default)
    return np.array(out, dtype=float)
