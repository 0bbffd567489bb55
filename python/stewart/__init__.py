"""stewart: Stewart-Gough hexapods from Python, NumPy arrays in and out.

The kinematics, workspaces and studies of the ``stewart`` command-line tool
(the same library, compiled in), after D. Jakobovic and L. Jelenkovic, "The
forward and inverse kinematics problems for Stewart parallel mechanisms".

Units: lengths in the design's unit (the paper's tables use one unitless
length), angles in degrees. A pose is ``[x, y, z, roll, pitch, yaw]``: the
tool point in the base frame and R = Rz(yaw) Ry(pitch) Rx(roll).

    >>> import numpy as np, stewart
    >>> d = stewart.Design.preset("table1")
    >>> L = stewart.ik(d, [[0, 0, 70, 0, 0, 0], [5, 0, 72, 10, 0, 0]])
    >>> L.lengths.shape, L.reachable.tolist()
    ((2, 6), [True, True])

Every call releases the GIL while it computes (batches of more than 4096
poses also run on all cores, smaller ones on the calling thread), so calls
from several Python threads run at the same time; an array passed in must
not be changed by another thread while a call reads it. A long ``lengths``,
``ik`` or ``fk`` stops on Ctrl-C (KeyboardInterrupt). Float64 NumPy arrays
go through as they are; anything else is converted first. Bad input raises
``ValueError`` with the command line's message.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any, NamedTuple, Optional, Union

import numpy as np

from ._stewart import FAILURE_NAMES, Design, __version__
from . import _stewart

__all__ = [
    "Design",
    "FAILURE_NAMES",
    "IkResult",
    "FkResult",
    "lengths",
    "ik",
    "statics",
    "fk",
    "fk_all",
    "workspace",
    "run_study",
    "report",
    "read_table",
    "__version__",
]

PathLike = Union[str, "os.PathLike[str]"]


_F64 = np.dtype(np.float64)


def _numbers(a: Any, what: str) -> np.ndarray:
    """``a`` as a float64 array; a complex array (whose imaginary part a
    conversion would drop) is a TypeError, and so is a bool array (whose
    True and False would be read as 1 and 0), naming ``what`` and the dtype."""
    arr = np.asarray(a)
    if arr.dtype.kind == "c":
        raise TypeError(
            f"{what}: an array of dtype {arr.dtype} (allowed: real numbers; "
            "pass its .real to drop the imaginary part)"
        )
    if arr.dtype.kind == "b":
        raise TypeError(f"{what}: an array of dtype bool (allowed: numbers, not True/False)")
    return np.asarray(arr, dtype=np.float64)


def _rows6(a: Any, what: str) -> tuple[np.ndarray, bool]:
    """(n, 6) C-contiguous float64 rows, and whether the input was one row."""
    # A float64 array as the native half takes it goes through as it is:
    # the checks below cost more than a call of a few poses.
    if type(a) is np.ndarray and a.dtype is _F64 and (f := a.flags).c_contiguous and f.aligned:
        if a.ndim == 2 and a.shape[1] == 6:
            return a, False
        if a.shape == (6,):
            return a[None], True
    arr = _numbers(a, what)
    single = arr.ndim == 1
    if single:
        arr = arr[None, :]
    if arr.ndim != 2 or arr.shape[1] != 6:
        raise ValueError(f"{what}: shape {np.shape(a)} (allowed: (6,) or (n, 6))")
    f = arr.flags
    if not f.c_contiguous:
        arr = np.ascontiguousarray(arr)
    elif not f.aligned:  # contiguous but unaligned: ascontiguousarray keeps it as it is
        arr = arr.copy()
    return arr, single


def _pose6(p: Any, what: str) -> Optional[list]:
    """One pose [x, y, z, roll, pitch, yaw] as six floats (None stays None)."""
    if p is None:
        return None
    if type(p) is np.ndarray and p.dtype is _F64 and p.shape == (6,):
        return p.tolist()
    arr = _numbers(p, what)
    if arr.shape != (6,):
        raise ValueError(f"{what}: shape {arr.shape} (allowed: (6,), a pose x, y, z, roll, pitch, yaw)")
    return [float(v) for v in arr]


class IkResult(NamedTuple):
    """Batch inverse kinematics (``ik``): one entry per pose (for a single
    pose of shape (6,): its (6,) lengths and Python scalars)."""

    lengths: Union[np.ndarray, Any]
    """(n, 6) strut lengths (model 1, the design's length unit) or slider
    parameters s (model 2: 0 at the guideway start, 1 at its end; outside
    [0, 1] where the pose is out of the guideway's range, NaN where the
    guideway quadratic has no real root)."""
    reachable: Union[np.ndarray, bool]
    """(n,) bool: every constraint holds."""
    failure: Union[np.ndarray, int]
    """(n,) uint8: the first constraint that fails (``FAILURE_NAMES``; 0 none)."""
    condition: Union[np.ndarray, float]
    """(n,) condition number of the strut lines, dimensionless (NaN unless
    ``condition=True``)."""


class FkResult(NamedTuple):
    """Forward kinematics (``fk``): one entry per set of lengths (for a
    single set of shape (6,): its (6,) pose and Python scalars)."""

    poses: Union[np.ndarray, Any]
    """(n, 6) poses [x, y, z, roll, pitch, yaw], angles in degrees, unwrapped
    along the rows (continuous, so they may pass ±180°)."""
    converged: Union[np.ndarray, bool]
    """(n,) bool: the solver met its tolerance with finite numbers."""
    iterations: Union[np.ndarray, int]
    """(n,) uint32 solver iterations."""
    max_length_error: Union[np.ndarray, float]
    """(n,) max_i | |t + R p_i - b_i| - q_i | at the solved pose (length unit)."""


def lengths(design: Design, poses: Any, out: Optional[np.ndarray] = None) -> np.ndarray:
    """Strut lengths (model 1) or slider parameters (model 2) of poses, and
    nothing else: the fastest call. ``poses``: (6,) or (n, 6) rows of
    [x, y, z, roll, pitch, yaw], angles in degrees. ``out``: a C-contiguous
    (n, 6) float64 array to write into (a loop that calls this often saves
    the allocation); it is returned."""
    arr, single = _rows6(poses, "poses")
    if out is not None:
        if single or not isinstance(out, np.ndarray) or out.dtype != _F64:
            raise ValueError("out: a C-contiguous (n, 6) float64 array, for (n, 6) poses")
        if not out.flags.writeable:
            raise ValueError("out: a read-only array (allowed: a writeable C-contiguous (n, 6) float64 array)")
    res = _stewart.lengths(design, arr, out)
    return res[0] if single else res


def ik(design: Design, poses: Any, *, strut_diameter: float = 0.0, condition: bool = False) -> IkResult:
    """Inverse kinematics of (n, 6) poses with every workspace constraint
    (strut or guideway limits, joint cones, strut distance when
    ``strut_diameter`` > 0, base collision), as ``stewart ik --poses``.

    Returns ``IkResult(lengths, reachable, failure, condition)``; for one
    pose of shape (6,), each field is that pose's value."""
    arr, single = _rows6(poses, "poses")
    r = IkResult(*_stewart.ik(design, arr, float(strut_diameter), bool(condition)))
    if single:
        return IkResult(r.lengths[0], r.reachable.item(0), r.failure.item(0), r.condition.item(0))
    return r


def statics(
    design: Design,
    poses: Any,
    *,
    speed_mm_s: Optional[float] = None,
    rate_deg_s: Optional[float] = None,
) -> dict:
    """The datasheet figures of poses, as ``stewart ik --poses --statics``:
    a dict of (n,) float64 arrays named as its columns (``force_1_n`` …
    ``force_6_n``, ``force_worst_max_n``, ``stiffness_min_n_per_um``,
    ``deflection_um``, ``pose_error_um``, ``payload_max_kg``, …: the figures
    the design's ``units``/``load``/``actuators`` allow; NaN where a figure
    has no value) and ``reachable`` (bool). ``speed_mm_s``, ``rate_deg_s``:
    the size of a tool twist, for ``strut_speed_max_mm_s``. Forces are
    tension positive. For one pose of shape (6,), each value is a float
    (a bool for ``reachable``). See docs/statics.md."""
    arr, single = _rows6(poses, "poses")
    speed = None if speed_mm_s is None else float(speed_mm_s)
    rate = None if rate_deg_s is None else float(rate_deg_s)
    d = _stewart.statics(design, arr, speed, rate)
    if single:
        return {k: (bool(v[0]) if k == "reachable" else float(v[0])) for k, v in d.items()}
    return d


def fk(
    design: Design,
    lengths: Any,
    guess: Any = None,
    formulation: Optional[str] = None,
    method: str = "nr",
    *,
    tol: Optional[float] = None,
    max_iter: Optional[int] = None,
) -> FkResult:
    """Forward kinematics of one set (6,) or (n, 6) sets of strut lengths
    (model 2: slider parameters in [0, 1]).

    Row k starts from the solution of row k - 1 (a tracking replay, as
    ``stewart fk --lengths-file``); the first from ``guess`` (a pose) or the
    home pose. ``formulation``: f1, f2, f3 or f5 (default f3 for a planar
    platform, else f1); ``method``: nr, nr-const, powell, hooke-jeeves,
    steepest or dfp."""
    arr, single = _rows6(lengths, "lengths")
    g = _pose6(guess, "guess")
    r = FkResult(*_stewart.fk(design, arr, g, formulation, method, tol, max_iter))
    if single:
        return FkResult(r.poses[0], r.converged.item(0), r.iterations.item(0), r.max_length_error.item(0))
    return r


def fk_all(design: Design, lengths: Any, reference: Any = None, method: str = "lengths") -> dict:
    """Every real assembly mode of one set of strut lengths (model 2: slider
    parameters) by polynomial homotopy, nearest to ``reference`` (default
    the home pose) first.

    Returns a dict: ``poses`` (m, 6), ``condition`` (m,), ``distance`` (m,)
    to the reference (position difference + angle difference in radians ×
    the platform radius, length units), ``max_length_error`` (m,),
    ``singular`` (m,) (a double or near-double root), and the counts ``real``,
    ``finite``, ``paths``, ``at_infinity``, ``failed``, ``generic_count``,
    ``design_count``, with ``layout``, ``deficient``, ``degenerate``,
    ``complete`` (every finite solution of the design accounted for; when
    ``False`` a real mode may be missing and ``complete_reason`` says why,
    else ``None``) and ``notes``. ``method``: lengths (default), parameter or
    total-degree."""
    q = _numbers(lengths, "lengths")
    if q.shape != (6,):
        raise ValueError(f"lengths: shape {q.shape} (allowed: (6,))")
    ref = _pose6(reference, "reference")
    return _stewart.fk_all(design, [float(v) for v in q], ref, method)


def workspace(design: Design, *, points: bool = False, **settings: Any) -> dict:
    """The constrained workspace (paper section 6): volume per cone level.

    ``settings`` are the keys of a study's ``workspace:`` section
    (``grid_step``, ``theta_max_deg``, ``theta_step_deg``, ``azimuths``,
    ``strut_diameter``, ``spin_search_deg``, ``tilt``, ``condition``,
    ``max_condition``, ``max_points``, ``certify``, ``certify_gap``,
    ``certify_max_boxes``, ...).

    Lengths in the design's unit (``grid_step``), angles in degrees, volumes
    in units³. Returns a dict: ``theta_deg`` and ``volume`` per level, ``volume_top``
    (V at theta_max), ``grid_points``, ``failure_counts``, ``seconds``, with
    ``certify=True`` also ``volume_inner``, ``volume_outer`` and ``gap``
    (with ``gap_reached``, ``certify_stopped``; ``certify_budget_reached``
    when the refinement stopped at ``certify_max_boxes``: the bounds proven
    so far); Ctrl-C during the grid or the certification raises
    KeyboardInterrupt;
    with ``points=True`` a ``points`` dict of per-node arrays ``x``, ``y``,
    ``z``, ``level`` (int8: the largest level fully reachable, -1 none) and
    ``failure`` (uint8 codes, ``FAILURE_NAMES``); with ``statics=True`` (a
    design with a ``load`` or ``actuators`` section) per level the worst of
    each datasheet figure over the level's points and orientations, under
    the names of ``stewart workspace --statics`` (``force_worst_max_n``,
    ``stiffness_min_n_per_um``, ``deflection_max_um``, …; docs/workspace.md),
    and with ``statics_twist={"speed_mm_s": 10, "rate_deg_s": 5}`` (as
    ``--twist``) also ``strut_speed_max_mm_s``."""
    return _stewart.workspace(design, bool(points), settings)


def run_study(
    path: PathLike,
    out: Optional[PathLike] = None,
    threads: Optional[int] = None,
    progress: bool = True,
) -> tuple[Path, dict]:
    """Runs (or resumes) a study file, as ``stewart run``: the output
    directory and the run's report (units, evaluated, failed, rows,
    elapsed_s, files, notes, summary). Progress goes to stderr as plain
    lines, as ``stewart run --progress plain`` writes them (one at the start,
    one every 30 s, one at the end). Ctrl-C stops the run once the
    designs already running are journaled (KeyboardInterrupt); calling it
    again resumes."""
    d, report = _stewart.run_study_file(
        os.fspath(path), None if out is None else os.fspath(out), threads, bool(progress)
    )
    report["dir"] = Path(report["dir"])
    report["files"] = [Path(f) for f in report["files"]]
    return Path(d), report


def report(directory: PathLike, out: Optional[PathLike] = None) -> Path:
    """Writes the report page of a results directory, as ``stewart report``:
    one self-contained HTML file (default ``directory/report.html``) with the
    answer, the tables, plots and a 3-D view, that opens with no network
    (docs/report.md). Returns its path; a directory that is not a study's
    results is a ValueError naming it."""
    return Path(
        _stewart.report(os.fspath(directory), None if out is None else os.fspath(out))
    )


_MAIN_TABLE = {
    "workspace": "designs",
    "optimize": "evaluations",
    "fk_static": "fk_static",
    "track": "track_summary",
}


def read_table(directory: PathLike, table: Optional[str] = None):
    """A study's table as a polars DataFrame (pandas when polars is not
    installed). ``table``: the table's name (default the study kind's main
    table: ``designs``, ``evaluations``, ``fk_static`` or
    ``track_summary``); Parquet is read when present, else CSV."""
    d = Path(directory)
    if table is None:
        try:
            kind = json.loads((d / "run.json").read_text())["kind"]
        except (OSError, ValueError, KeyError) as e:
            raise ValueError(f"{d}: not a study output directory (no readable run.json: {e})") from None
        table = _MAIN_TABLE.get(kind)
        if table is None:
            raise ValueError(f"{d}: unknown study kind {kind!r}; name the table")
    for ext in ("parquet", "csv"):
        f = d / f"{table}.{ext}"
        if f.is_file():
            break
    else:
        have = sorted(p.stem for p in d.glob("*.parquet")) or sorted(p.stem for p in d.glob("*.csv"))
        raise ValueError(f"{d}: no table {table!r} (tables there: {', '.join(have) or 'none'})")
    try:
        import polars as pl
    except ImportError:
        try:
            import pandas as pd
        except ImportError:
            raise ImportError("read_table needs polars or pandas: pip install polars") from None
        return pd.read_parquet(f) if ext == "parquet" else pd.read_csv(f)
    return pl.read_parquet(f) if ext == "parquet" else pl.read_csv(f)
