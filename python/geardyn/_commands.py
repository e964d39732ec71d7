# SPDX-License-Identifier: GPL-3.0-or-later
"""The other commands: geometry, stiffness, modes, analyze, sweep, orbit, continue_branch,
each returning the dict of the program's --json output (the same keys and numbers)."""
from __future__ import annotations

import csv
import ctypes
import io
import json
import os
import shutil
import tempfile
from ctypes import byref, c_void_p
from typing import Any, Iterable, Mapping, Optional, Sequence, Union

import numpy as np

from . import _lib
from ._case import Case, CaseError, case_error
from ._lib import GeardynError
from ._simulate import COLUMNS, PathLike, Result, _check_case, _refusal, read_run

_INDEX = {name: i for i, name in enumerate(COLUMNS)}


def _json_call(name: str, case: Optional[Case]) -> dict:
    case = _check_case(case)
    ptr = c_void_p()
    err = _lib.new_error()
    rc = getattr(_lib.lib, name)(case._ptr, byref(ptr), byref(err))
    if rc != _lib.GD_OK:
        raise _refusal(err, case, rc)
    return json.loads(_lib.take_text(ptr))


def geometry(case: Optional[Case] = None) -> dict:
    """`geardyn geometry --json`: every derived geometric quantity of the pair and both gears
    (m, rad, and the ratios), by name."""
    return _json_call("gd_geometry_json", case)


def stiffness(case: Optional[Case] = None) -> dict:
    """`geardyn stiffness --json`: k_min, k_mean, k_max (N/m, transverse, along the line of
    action), the contact ratios and ISO 6336-1's c_gamma_alpha (N/(mm um)) beside them."""
    return _json_call("gd_stiffness_json", case)


def modes(case: Optional[Case] = None) -> dict:
    """`geardyn modes --json`: the natural modes at mean k_m (omega_rad_s, frequency_hz, the
    dominant DOFs with their shares), the damped eigenvalues and the mesh mode."""
    return _json_call("gd_modes_json", case)


# ---------------------------------------------------------------- analyze

def _analysis_text(a: Any) -> str:
    ptr = c_void_p()
    err = _lib.new_error()
    rc = _lib.lib.gd_analysis_json(byref(a), byref(ptr), byref(err))
    _lib.check(rc, err)
    return _lib.take_text(ptr)


def _analyze_opts(lyapunov: bool, lyapunov_max_s: Optional[float],
                  observable: Optional[str]) -> tuple[Any, Any]:
    o = _lib.AnalyzeOpts()
    _lib.lib.gd_analyze_opts_default(byref(o))
    o.lyapunov = lyapunov
    if lyapunov_max_s is not None:
        o.lyapunov_max_s = float(lyapunov_max_s)
    obs = observable.encode() if observable else None
    if obs:
        o.observable = obs
    o.write_json = False
    return o, obs


def _series_of(data: np.ndarray, names: Iterable[str]) -> tuple[Any, list]:
    """A gd_series over contiguous copies of the named columns (the others NULL)."""
    s = _lib.Series()
    s.n = data.shape[0]
    keep = []
    for name in names:
        i = _INDEX[name]
        col = np.ascontiguousarray(data[:, i])
        keep.append(col)
        s.col[i] = col.ctypes.data_as(ctypes.POINTER(ctypes.c_double))
    return s, keep


def analyze(run: Union[Result, PathLike], *, lyapunov: bool = True,
            lyapunov_max_s: Optional[float] = None, observable: Optional[str] = None) -> dict:
    """`geardyn analyze OUTDIR --json` of a simulate result or of an OUTDIR: regime (with the
    evidence), lyapunov.largest (1/s) with its uncertainty, zero_one_test.K, impacts,
    spectrum.peaks (Hz), the order spectrum and the fatigue load spectra (doc/analysis.md).
    lyapunov=False skips the exponent's re-run (the slow part, as --no-lyapunov);
    lyapunov_max_s caps its window (s, default 2); observable is the column the spectrum,
    the 0-1 test and the periodicity test use (default "dte"). The call releases the GIL."""
    o, obs = _analyze_opts(lyapunov, lyapunov_max_s, observable)
    a = _lib.Analysis_t()
    err = _lib.new_error()
    if isinstance(run, Result) and run.outdir is None:
        if observable is not None and observable not in _INDEX:
            raise GeardynError(f"analyze: observable {observable}: no such column; the "
                               f"columns are {', '.join(COLUMNS)}", "GD_EINVAL")
        need = {"t", "p", "thx1", "T1", "mesh_force", "dthx1", observable or "dte"}
        ts, keep_ts = _series_of(run.data, need)
        pc, keep_pc = _series_of(run.poincare.data, {"t", observable or "dte"})
        with _lib.Interruptible():
            rc = _lib.lib.gd_analyze_series(run.case._ptr, byref(ts), byref(pc),
                                            run.status.encode(), byref(o), byref(a),
                                            byref(err))
        _lib.check(rc, err)
        return json.loads(_analysis_text(a))
    outdir = run.outdir if isinstance(run, Result) else os.fspath(run)
    if not os.path.isdir(outdir):
        raise GeardynError(f"{outdir}: not an output directory (run geardyn simulate -o "
                           f"{outdir} first)", "GD_EIO")
    with _lib.Interruptible():
        rc = _lib.lib.gd_analyze(os.fsencode(outdir), byref(o), byref(a), byref(err))
    _lib.check(rc, err)
    return json.loads(_analysis_text(a))


# ---------------------------------------------------------------- sweeps

def _read_table(source: Union[str, io.StringIO]) -> tuple[list[str], dict[str, np.ndarray],
                                                          list[dict]]:
    """A CSV table (a file's path, or its text) with a header NAME[UNIT],...: its column names
    (units dropped), the columns (numbers as float64 arrays, words as str arrays) and the rows
    as dicts."""
    if isinstance(source, io.StringIO):
        rows = list(csv.reader(source))
    else:
        with open(source, newline="", encoding="utf-8") as f:
            rows = list(csv.reader(f))
    header = [h.split("[", 1)[0] for h in rows[0]] if rows else []
    body = rows[1:]
    cols: dict[str, np.ndarray] = {}
    for j, name in enumerate(header):
        raw = [r[j] for r in body]
        given = [x for x in raw if x not in ("", "-")]
        try:
            if not given:
                raise ValueError
            [float(x) for x in given]
            cols[name] = np.array([float(x) if x not in ("", "-") else np.nan for x in raw],
                                  dtype=np.float64)
        except ValueError:
            cols[name] = np.array(raw, dtype=str)
    dicts = [{name: (cols[name][i].item() if cols[name].dtype.kind == "f" else str(cols[name][i]))
              for name in header} for i in range(len(body))]
    return header, cols, dicts


class SweepResult:
    """A finished sweep: r.table (sweep.csv's columns by name, units dropped: r["dynamic_factor"],
    r["drive.initial_speed_hz"]), r.rows (the same as one dict per row), r.poincare (the
    sweep's poincare.csv: row, the swept keys, t and the observables y1, z1, p, h, dte,
    dthx2), r.keys (the swept keys), r.summary (rows, done, resumed, diverged, wall_s; empty
    when read from an OUTDIR) and r.outdir (None when the sweep ran in a temporary one)."""

    def __init__(self, outdir: str, summary: Optional[dict] = None) -> None:
        self.columns, self.table, self.rows = _read_table(os.path.join(outdir, "sweep.csv"))
        _, self.poincare, _ = _read_table(os.path.join(outdir, "poincare.csv"))
        fixed = {"row", "point", "branch", "status", "continued", "t_end"}
        i = self.columns.index("status") if "status" in self.columns else len(self.columns)
        self.keys = [c for c in self.columns[:i] if c not in fixed]
        self.summary = summary or {}
        self.outdir: Optional[str] = outdir

    def __getitem__(self, name: str) -> np.ndarray:
        return self.table[name]

    def __len__(self) -> int:
        return len(self.rows)

    def __repr__(self) -> str:
        return f"<geardyn.SweepResult {len(self)} rows over {', '.join(self.keys)}>"


def read_sweep(outdir: PathLike) -> SweepResult:
    """A sweep OUTDIR's tables (sweep.csv, poincare.csv)."""
    path = os.fspath(outdir)
    if not os.path.exists(os.path.join(path, "sweep.csv")):
        raise GeardynError(f"{path}: the sweep has no sweep.csv (not finished: resume it with "
                           f"'geardyn sweep --resume {path}')", "GD_EIO")
    return SweepResult(path)


_CONTINUATION = {"none": 0, "up": 1, "down": 2, "both": 3}
ParamSpec = Union[Mapping[str, Sequence[float]], Sequence[Sequence[Any]]]


def sweep(case: Optional[Case], params: ParamSpec, outdir: Optional[PathLike] = None, *,
          continuation: str = "none", lyapunov: bool = True, threads: int = 0,
          force: bool = False) -> SweepResult:
    """`geardyn sweep CASE --param KEY --values A:B:N ... -o OUTDIR`: the grid of up to four
    numeric keys, params {KEY: (A, B, N)} (or [(KEY, A, B, N), ...]; the first fastest), N
    values from A to B inclusive in the key's unit, every point run from the case and
    summarised over its steady window (doc/sweeps.md). continuation: "none", "up", "down" or
    "both"; lyapunov=False is --no-lyapunov; threads: OpenMP threads (0: all cores). Without
    outdir it runs in a temporary OUTDIR that is removed once read. Returns the tables
    (SweepResult). The call releases the GIL; Ctrl-C stops it after the running points."""
    case = _check_case(case)
    items = list(params.items()) if isinstance(params, Mapping) else \
        [(p[0], tuple(p[1:])) for p in params]
    if not 1 <= len(items) <= _lib.CONST["GD_SWEEP_MAX_PARAMS"]:
        raise CaseError(f"sweep: give 1 to {_lib.CONST['GD_SWEEP_MAX_PARAMS']} parameters, got "
                        f"{len(items)}")
    if continuation not in _CONTINUATION:
        raise CaseError(f"sweep: --continuation: '{continuation}' is not up, down or both")
    d = _lib.SweepDef()
    _lib.lib.gd_sweep_def_default(byref(d))
    ctypes.memmove(byref(d.base), case._ptr, ctypes.sizeof(_lib.Case_t))
    err = _lib.new_error()
    for j, (key, spec) in enumerate(items):
        a, b, n = spec
        text = f"{float(a)!r}:{float(b)!r}:{int(n)}"
        rc = _lib.lib.gd_sweep_param_parse(key.encode(), text.encode(), byref(d.param[j]),
                                           byref(err))
        if rc != _lib.GD_OK:
            raise case_error(err, rc, case.path or "")
    d.nparams = len(items)
    d.continuation = _CONTINUATION[continuation]
    d.lyapunov = lyapunov
    rc = _lib.lib.gd_sweep_validate(byref(d), byref(err))
    if rc != _lib.GD_OK:
        raise case_error(err, rc, case.path or "")
    tmp = None
    if outdir is None:
        tmp = tempfile.mkdtemp(prefix="geardyn-sweep-")
        path = os.path.join(tmp, "sweep")
    else:
        path = os.fspath(outdir)
    try:
        o = _lib.SweepOpts()
        _lib.lib.gd_sweep_opts_default(byref(o))
        o.outdir = os.fsencode(path)
        o.force = force
        o.nthreads = int(threads)
        rc = _lib.lib.gd_sweep_check_outdir(byref(o), byref(err))
        _lib.check(rc, err)
        s = _lib.SweepSummary()
        with _lib.Interruptible() as guard:
            cb = guard.sweep_progress()
            o.stop = ctypes.pointer(guard.flag)
            o.progress = cb
            rc = _lib.lib.gd_sweep_run(byref(d), byref(o), byref(s), byref(err))
            if guard.hit:
                return None  # type: ignore[return-value]  # the guard raises KeyboardInterrupt
        _lib.check(rc, err)
        summary = {"rows": s.rows, "done": s.done, "resumed": s.resumed,
                   "diverged": s.diverged, "wall_s": s.wall_s}
        res = SweepResult(path, summary)
        if tmp:
            res.outdir = None
        return res
    finally:
        if tmp:
            shutil.rmtree(tmp, ignore_errors=True)


# ---------------------------------------------------------------- periodic steady states

def orbit(case: Optional[Case] = None, *, periods: int = 1) -> dict:
    """`geardyn orbit CASE --periods N --json`: the periodic steady state of a periodically
    forced case (load.law constant; doc/theory.md §10): period (s), mean_speed (rad/s),
    multipliers (the nontrivial Floquet multipliers {re, im, abs}, largest first),
    trivial_multipliers, max_abs_multiplier, stable, dynamic_factor, dte_rms (m), h_min,
    h_max, p_min, p_max (m), contact_loss_fraction, impacts_per_period, double_sided,
    residual, iterations, status. A case without such a period raises CaseError."""
    case = _check_case(case)
    ptr = c_void_p()
    err = _lib.new_error()
    o = _lib.OrbitCaseOpts()
    _lib.lib.gd_orbit_case_opts_default(byref(o))
    o.periods = int(periods)
    with _lib.Interruptible() as guard:
        o.stop = ctypes.pointer(guard.flag)
        rc = _lib.lib.gd_orbit_case_json(case._ptr, byref(o), byref(ptr), byref(err))
    text = _lib.take_text(ptr)
    if rc in (_lib.GD_EINVAL, _lib.GD_ERANGE, _lib.GD_EFORMAT, _lib.GD_EGEOMETRY):
        raise _refusal(err, case, rc)
    if not text:
        raise GeardynError(_lib.message(err, rc), _lib.status_name(rc))
    # a shooting that failed is an answer too: its status says so, as the program's
    return json.loads(text)


def continue_branch(case: Optional[Case], key: str, a: float, b: float, *,
                    step: Optional[float] = None, max_points: Optional[int] = None,
                    periods: int = 1, outdir: Optional[PathLike] = None,
                    force: bool = False) -> dict:
    """`geardyn continue CASE --param KEY --from A --to B [--step S] [--max-points N]
    [--periods N] -o OUTDIR`: the branch of periodic orbits through the numeric case key KEY
    from a to b (the key's unit; usually drive.initial_speed_hz, Hz) by pseudo-arclength
    continuation. Returns branch.json as a dict (points, folds, period_doublings,
    neimark_sacker, grazings, wall_time, status) with "table": branch.csv's columns as arrays
    (param, arclength, mean_speed, stable, max_abs_multiplier, dynamic_factor, dte_rms, h_min,
    h_max, contact_loss_fraction, label). Without outdir the files go to a temporary OUTDIR
    that is removed once read."""
    case = _check_case(case)
    return _continue_memory(case, key, a, b, step, max_points, periods, outdir, force)


def _write_texts(outdir: str, texts: Mapping[str, str], force: bool) -> None:
    """The files of an OUTDIR, each written whole (a temporary file renamed over it): refused
    (GD_EEXIST) where one exists, unless force."""
    os.makedirs(outdir, exist_ok=True)
    if not force:
        for name in texts:
            if os.path.exists(os.path.join(outdir, name)):
                raise GeardynError(f"{outdir}: holds results ({name}); give force=True to "
                                   f"replace them", "GD_EEXIST")
    for name, text in texts.items():
        tmp = os.path.join(outdir, f".{name}.tmp")
        with open(tmp, "w", encoding="utf-8") as f:
            f.write(text)
        os.replace(tmp, os.path.join(outdir, name))


def _continue_memory(case: Case, key: str, a: float, b: float, step: Optional[float],
                     max_points: Optional[int], periods: int, outdir: Optional[PathLike],
                     force: bool) -> dict:
    lib = _lib.lib
    o = _lib.ContinueCaseOpts()
    lib.gd_continue_case_opts_default(byref(o))
    if step is not None:
        o.step = float(step)
    if max_points is not None:
        o.max_points = int(max_points)
    o.periods = int(periods)
    err = _lib.new_error()
    jptr, cptr = c_void_p(), c_void_p()
    with _lib.Interruptible() as guard:
        # each point gives Python's signal handler its moment: the flag then ends the branch
        @_lib.ContinuePointFn
        def point(ctx: Any, p: Any, e: Any) -> int:
            return _lib.GD_EINTERRUPT if guard.flag.value else 0

        o.stop = ctypes.pointer(guard.flag)
        o.point = point
        rc = lib.gd_continue_case(case._ptr, key.encode(), float(a), float(b), byref(o), None,
                                  byref(jptr), byref(cptr), byref(err))
        branch_json, branch_csv = _lib.take_text(jptr), _lib.take_text(cptr)
        if guard.hit:
            return {}  # the guard raises KeyboardInterrupt
    if not branch_json:
        if rc in (_lib.GD_EINVAL, _lib.GD_ERANGE, _lib.GD_EFORMAT, _lib.GD_EGEOMETRY):
            raise _refusal(err, case, rc)
        raise GeardynError(_lib.message(err, rc), _lib.status_name(rc))
    if outdir is not None:
        _write_texts(os.fspath(outdir), {"branch.json": branch_json, "branch.csv": branch_csv},
                     force)
    out = json.loads(branch_json)
    _, out["table"], _ = _read_table(io.StringIO(branch_csv))
    return out


def read(outdir: PathLike) -> Any:
    """Load an OUTDIR of `geardyn simulate` (a Result: the time series, the Poincaré
    samples, summary.json, the case) or of `geardyn sweep` (a SweepResult: the sweep table,
    its Poincaré samples, the sweep's definition)."""
    path = os.fspath(outdir)
    if not os.path.isdir(path):
        raise GeardynError(f"{path}: not an output directory", "GD_EIO")
    if os.path.exists(os.path.join(path, "sweep.yaml")):
        return read_sweep(path)
    return read_run(path)
