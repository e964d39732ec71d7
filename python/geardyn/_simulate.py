# SPDX-License-Identifier: GPL-3.0-or-later
"""geardyn.simulate and geardyn.read: a simulate run, in memory or into an OUTDIR, and the
outputs of an OUTDIR read back."""
from __future__ import annotations

import ctypes
import json
import math
import os
from ctypes import byref, c_size_t, c_void_p
from typing import Any, Iterator, Optional, Union

import numpy as np

from . import _lib
from ._case import Case, case_error
from ._lib import GD_COLUMNS, GeardynError

PathLike = Union[str, "os.PathLike[str]"]

COLUMNS: tuple[str, ...] = tuple(_lib.lib.gd_column_name(i).decode() for i in range(GD_COLUMNS))
UNITS: dict[str, str] = {COLUMNS[i]: _lib.lib.gd_column_unit(i).decode()
                         for i in range(GD_COLUMNS)}
_INDEX = {name: i for i, name in enumerate(COLUMNS)}


class Series:
    """Rows of the time-series columns (t, y1 ... thx2, dy1 ... dthx2, T1, T2, k_m, p, h,
    mesh_force, dte; SI units, UNITS gives them), held as one row-major (n, len(COLUMNS))
    float64 array, .data. Item access gives a column as a view of it: s["y1"] (m)."""

    def __init__(self, data: np.ndarray) -> None:
        self.data = data

    def __getitem__(self, name: str) -> np.ndarray:
        try:
            return self.data[:, _INDEX[name]]
        except KeyError:
            raise KeyError(f"{name}: no such column; the columns are {', '.join(COLUMNS)}") \
                from None

    def __contains__(self, name: object) -> bool:
        return name in _INDEX

    def __len__(self) -> int:
        return int(self.data.shape[0])

    def __iter__(self) -> Iterator[str]:
        return iter(COLUMNS)

    def keys(self) -> tuple[str, ...]:
        return COLUMNS

    @property
    def units(self) -> dict[str, str]:
        return UNITS

    def __repr__(self) -> str:
        return f"<geardyn.Series {len(self)} rows x {len(COLUMNS)} columns>"


class Result(Series):
    """What a simulate run gives: its time series (item access, r["y1"]: the column, m),
    r.summary (summary.json as a dict), r.poincare (the Poincaré samples, a Series: what
    poincare.csv holds), r.case (the Case run) and r.outdir (the OUTDIR written or read; None
    for a run in memory). r.status is summary["status"]: "complete", "diverged" or
    "interrupted"."""

    def __init__(self, data: np.ndarray, summary: dict, poincare: Series, case: Case,
                 outdir: Optional[str] = None, summary_text: Optional[str] = None) -> None:
        super().__init__(data)
        self.summary = summary
        self.poincare = poincare
        self.case = case
        self.outdir = outdir
        self.summary_text = summary_text

    @property
    def status(self) -> str:
        return str(self.summary.get("status", ""))

    def __repr__(self) -> str:
        return (f"<geardyn.Result {self.status}: {len(self)} rows, "
                f"{len(self.poincare)} Poincaré samples>")


# ---------------------------------------------------------------- running

def _check_case(case: Optional[Case]) -> Case:
    if case is None:
        return Case()
    if not isinstance(case, Case):
        raise TypeError(f"geardyn: expected a geardyn.Case, got {type(case).__name__}")
    err = _lib.new_error()
    rc = _lib.lib.gd_case_validate(case._ptr, byref(err))
    if rc != _lib.GD_OK:
        raise case_error(err, rc, case.path or "")
    return case


def _refusal(err: _lib.Error, case: Case, code: Optional[int] = None) -> Exception:
    """The exception of a case the model or a run refuses: CaseError, as the program exits 2
    for it (MemoryError when out of memory)."""
    code = code if code is not None else (err.code or _lib.GD_EINVAL)
    if code == _lib.GD_ENOMEM:
        return MemoryError(_lib.message(err, code))
    return case_error(err, code, case.path or "")


def _rows_of_strobes(ptr: Any, n: int) -> np.ndarray:
    if n == 0 or not ptr:
        return np.empty((0, GD_COLUMNS))
    return np.ctypeslib.as_array(ptr, shape=(n, GD_COLUMNS)).copy()


class _Inputs:
    """gd_inputs from numpy arrays and Python callables, kept alive for the run; a callable's
    exception is kept and raised after the run (the library sees NaN: GD_ECALLBACK)."""

    def __init__(self, mesh_table: Any, drive_table: Any, drive: Any, load: Any) -> None:
        self.struct = _lib.Inputs()
        self.keep: list = []
        self.error: Optional[BaseException] = None
        if mesh_table is not None:
            self.struct.mesh_theta, self.struct.mesh_k, self.struct.mesh_n = \
                self._pair(mesh_table, "mesh_table")
        if drive_table is not None:
            self.struct.drive_t, self.struct.drive_T1, self.struct.drive_n = \
                self._pair(drive_table, "drive_table")
        if drive is not None:
            self.struct.drive = self._callback(drive, "drive")
        if load is not None:
            self.struct.load = self._callback(load, "load")

    def _pair(self, table: Any, name: str) -> tuple:
        try:
            x, y = table
        except (TypeError, ValueError):
            raise TypeError(f"{name}: a pair of equal-length 1-D arrays (x, y)") from None
        x = np.ascontiguousarray(x, dtype=np.float64)
        y = np.ascontiguousarray(y, dtype=np.float64)
        if x.ndim != 1 or y.shape != x.shape:
            raise TypeError(f"{name}: a pair of equal-length 1-D arrays (x, y), got shapes "
                            f"{x.shape} and {y.shape}")
        self.keep += [x, y]
        dp = ctypes.POINTER(ctypes.c_double)
        return x.ctypes.data_as(dp), y.ctypes.data_as(dp), x.size

    def _callback(self, fn: Any, name: str) -> Any:
        if not callable(fn):
            raise TypeError(f"{name}: a callable f(t, q, v) -> torque in N m")

        def call(ctx: Any, t: float, s: Any) -> float:
            if self.error is not None:
                return math.nan
            try:
                st = s.contents
                return float(fn(t, np.array(st.q), np.array(st.v)))
            except BaseException as e:  # kept, raised after the run
                self.error = e
                return math.nan

        cb = _lib.TorqueFn(call)
        self.keep.append(cb)
        return cb


def _simulate_memory(case: Case, inputs: Optional[_Inputs] = None) -> Result:
    lib = _lib.lib
    err = _lib.new_error()
    r = lib.gd_runner_create(case._ptr, byref(inputs.struct) if inputs else None, byref(err))
    if not r:
        if inputs is not None and inputs.error is not None:
            raise inputs.error
        raise _refusal(err, case)
    try:
        n = int(lib.gd_runner_rows_total(r))
        # the rows go straight from the library into this array: no copy
        data = np.empty((n, GD_COLUMNS), dtype=np.float64)
        written = c_size_t(0)
        total = 0
        rc = _lib.GD_OK
        with _lib.Interruptible() as guard:
            cb = guard.progress()
            lib.gd_runner_set_stop(r, byref(guard.flag))
            lib.gd_runner_set_progress(r, cb, None)
            while total < n and not lib.gd_runner_done(r):
                rc = lib.gd_runner_advance_rows(r, math.inf, data[total:].ctypes.data,
                                                n - total, byref(written), byref(err))
                total += written.value
                if rc != _lib.GD_OK or written.value == 0:
                    break
            lib.gd_runner_set_progress(r, _lib.ProgressFn(), None)
            lib.gd_runner_set_stop(r, None)
            if guard.hit:
                return None  # type: ignore[return-value]  # the guard raises KeyboardInterrupt
        if inputs is not None and inputs.error is not None:
            raise inputs.error
        if rc not in (_lib.GD_OK, _lib.GD_EDIVERGE, _lib.GD_ENOCONV):
            raise GeardynError(_lib.message(err, rc), _lib.status_name(rc))
        ptr = c_void_p()
        rc2 = lib.gd_runner_summary_json(r, byref(ptr), byref(err))
        _lib.check(rc2, err)
        text = _lib.take_text(ptr)
        ns = c_size_t(0)
        pc = _rows_of_strobes(lib.gd_runner_strobes(r, byref(ns)), ns.value)
    finally:
        lib.gd_runner_free(r)
    return Result(data[:total], json.loads(text), Series(pc), case.copy(), None, text)


def _run_outdir(case: Case, outdir: str, force: bool) -> None:
    lib = _lib.lib
    err = _lib.new_error()
    opts = _lib.RunOpts()
    opts.outdir = os.fsencode(outdir)
    opts.force = force
    # the case and the model first, then OUTDIR: as the program refuses them, before any work
    m = lib.gd_model_create(case._ptr, byref(err))
    if not m:
        raise _refusal(err, case)
    lib.gd_model_free(m)
    rc = lib.gd_run_check_outdir(byref(opts), byref(err))
    _lib.check(rc, err)
    res = _lib.RunResult()
    with _lib.Interruptible() as guard:
        cb = guard.progress()
        opts.stop = ctypes.pointer(guard.flag)
        opts.progress = cb
        rc = lib.gd_run(case._ptr, byref(opts), byref(res), byref(err))
    if rc not in (_lib.GD_OK, _lib.GD_EDIVERGE, _lib.GD_ENOCONV, _lib.GD_EINTERRUPT):
        if rc in (_lib.GD_EINVAL, _lib.GD_ERANGE, _lib.GD_EFORMAT, _lib.GD_EGEOMETRY):
            raise _refusal(err, case, rc)
        raise GeardynError(_lib.message(err, rc), _lib.status_name(rc))


def simulate(case: Optional[Case] = None, outdir: Optional[PathLike] = None, *,
             force: bool = False, mesh_table: Any = None, drive_table: Any = None,
             drive: Any = None, load: Any = None) -> Result:
    """Run case (None: the built-in default, Case()) as `geardyn simulate` does, with the
    same bits.

    Without outdir the run is held in memory: the library writes the time-series rows
    straight into the result's array (no files, no copy). With outdir it writes OUTDIR as
    `geardyn simulate CASE -o OUTDIR [--force]` does (case.yaml, timeseries.h5, poincare.csv,
    summary.json) and reads it back. A bad case raises CaseError before any work; a run that
    diverges is a result with status "diverged" (its rows up to there); Ctrl-C stops the run
    within about 0.5 s and raises KeyboardInterrupt. The call releases the GIL.

    In memory, the case's tables and torque laws may be replaced (gd_model_create_inputs,
    doc/api.md "Tables and torques from arrays or callbacks"): mesh_table = (theta1 [rad],
    k [N/m]) over one mesh period as mesh.table holds it, drive_table = (t [s], T1 [N m]) as
    drive.table holds it, and drive / load = f(t [s], q, v) -> T1 / T2 [N m], called once per
    sub-step with the state predicted at its midpoint (q, v: numpy copies of the 12 DOF, v
    absolute). A callable is called from this thread under the GIL: a run costs a few
    microseconds more per step. Its exception stops the run and is raised."""
    case = _check_case(case)
    given = [x is not None for x in (mesh_table, drive_table, drive, load)]
    if any(given):
        if outdir is not None:
            raise ValueError("simulate: mesh_table, drive_table, drive and load run in memory "
                             "only (outdir=None): an OUTDIR's case.yaml could not re-run them")
        return _simulate_memory(case, _Inputs(mesh_table, drive_table, drive, load))
    if outdir is None:
        return _simulate_memory(case)
    path = os.fspath(outdir)
    _run_outdir(case, path, force)
    return read_run(path)


# ---------------------------------------------------------------- reading an OUTDIR

def read_series(outdir: PathLike, which: str = "timeseries") -> Series:
    """OUTDIR's time series (which = "timeseries": timeseries.h5 or .csv) or its Poincaré
    samples (which = "poincare": poincare.csv), as gd_series_read reads them."""
    s = _lib.Series()
    err = _lib.new_error()
    rc = _lib.lib.gd_series_read(os.fsencode(os.fspath(outdir)), which.encode(), byref(s),
                                 byref(err))
    _lib.check(rc, err)
    try:
        n = int(s.n)
        data = np.empty((n, GD_COLUMNS), dtype=np.float64)
        if n:
            for i in range(GD_COLUMNS):
                data[:, i] = np.ctypeslib.as_array(s.col[i], shape=(n,))
    finally:
        _lib.lib.gd_series_free(byref(s))
    return Series(data)


def read_case(outdir: PathLike) -> Case:
    """OUTDIR/case.yaml (the resolved case a run stored) as a Case; CaseError if it is
    missing or refused."""
    c = _lib.Case_t()
    _lib.lib.gd_case_default(byref(c))
    err = _lib.new_error()
    rc = _lib.lib.gd_outdir_case(os.fsencode(os.fspath(outdir)), byref(c), byref(err))
    if rc != _lib.GD_OK:
        raise case_error(err, rc, os.path.join(os.fspath(outdir), "case.yaml"))
    return Case._from_struct(c, os.path.join(os.fspath(outdir), "case.yaml"))


def read_run(outdir: PathLike) -> "Result":
    """Load an OUTDIR of `geardyn simulate`: the time series, the Poincaré samples,
    summary.json and the case (geardyn.read also reads sweep OUTDIRs)."""
    path = os.fspath(outdir)
    if not os.path.exists(os.path.join(path, "summary.json")):
        raise GeardynError(f"{path}: no summary.json or sweep.yaml: not an output directory of "
                           f"geardyn simulate or geardyn sweep", "GD_EIO")
    with open(os.path.join(path, "summary.json"), "rb") as f:
        text = f.read().decode()
    ts = read_series(path, "timeseries")
    pc = read_series(path, "poincare")
    return Result(ts.data, json.loads(text), pc, read_case(path), path, text)
