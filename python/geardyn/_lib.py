# SPDX-License-Identifier: GPL-3.0-or-later
"""The C library through ctypes: loading, the struct mirrors, the prototypes, errors and
Ctrl-C.

ctypes.CDLL drops the GIL for the duration of every foreign call, so a long call (a run, a
sweep) lets other Python threads go on, and two threads can run two simulations at once.
The struct mirrors are checked on import against the sizes and offsets that the library's
compiler gave (_layout.py, written at build time), so a header change cannot be misread.
"""
from __future__ import annotations

import ctypes
import signal
import threading
from ctypes import (CFUNCTYPE, POINTER, Structure, byref, c_bool, c_char, c_char_p, c_double,
                    c_int, c_size_t, c_uint, c_void_p)
from typing import Any, Callable

from . import _config, _layout

SIZEOF = _layout.SIZEOF
OFFSETOF = _layout.OFFSETOF
CONST = _layout.CONSTANTS
GD_COLUMNS: int = CONST["GD_COLUMNS"]
GD_NDOF: int = CONST["GD_NDOF"]

try:
    lib = ctypes.CDLL(_config.LIBRARY)
except OSError as e:  # pragma: no cover - a broken install
    raise ImportError(f"geardyn: cannot load the library {_config.LIBRARY}: {e}") from e
_libc = ctypes.CDLL(None)

# gd_status codes (gd_status.h); the names come from gd_status_name
GD_OK = 0
GD_EINVAL, GD_ERANGE, GD_ENOMEM, GD_EIO, GD_EFORMAT = -1, -2, -3, -4, -5
GD_ENOCONV, GD_EDIVERGE, GD_ECALLBACK, GD_EUNSUP, GD_ESTATE = -6, -7, -8, -9, -10
GD_EGEOMETRY, GD_EINTERRUPT, GD_EEXIST, GD_EOUTDIR = -11, -12, -13, -14


# ---------------------------------------------------------------- struct mirrors

WarnFn = CFUNCTYPE(None, c_void_p, c_char_p)
ProgressFn = CFUNCTYPE(c_int, c_void_p, c_double, c_double)
SweepProgressFn = CFUNCTYPE(c_int, c_void_p, c_size_t, c_size_t)


def _opaque(name: str) -> type:
    """A struct the package never reads field by field: bytes of its size, 8-aligned."""
    size = SIZEOF[name]
    return type(name, (Structure,), {"_fields_": [("_b", ctypes.c_uint64 * ((size + 7) // 8))]})


Case_t = _opaque("gd_case")
Analysis_t = _opaque("gd_analysis")
Summary_t = _opaque("gd_summary")


class Error(Structure):
    _fields_ = [("code", c_int), ("msg", c_char * 512), ("warn", WarnFn), ("warn_ctx", c_void_p)]


class State(Structure):
    _fields_ = [("t", c_double), ("q", c_double * GD_NDOF), ("v", c_double * GD_NDOF),
                ("_rest", c_char * (SIZEOF["gd_state"] - 8 * (1 + 2 * GD_NDOF)))]


class RunOpts(Structure):
    _fields_ = [("outdir", c_char_p), ("force", c_bool), ("checkpoint_every", c_double),
                ("resume", c_bool), ("stop", POINTER(c_int)), ("progress", ProgressFn),
                ("progress_ctx", c_void_p)]


class RunResult(Structure):
    _fields_ = [("status", c_int), ("t_end", c_double), ("wall_s", c_double),
                ("stats", c_char * (SIZEOF["gd_run_result"] - OFFSETOF[("gd_run_result", "stats")]))]


class Series(Structure):
    _fields_ = [("n", c_size_t), ("col", POINTER(c_double) * GD_COLUMNS)]


class AnalyzeOpts(Structure):
    _fields_ = [("lyapunov", c_bool), ("lyapunov_max_s", c_double), ("observable", c_char_p),
                ("write_json", c_bool), ("spectrum_samples_max", c_size_t)]


class SweepParam(Structure):
    _fields_ = [("key", c_char * CONST["GD_SWEEP_KEY_MAX"]), ("from_", c_double),
                ("to", c_double), ("n", c_size_t)]


class SweepDef(Structure):
    _fields_ = [("magic", c_uint), ("base", Case_t), ("nparams", c_size_t),
                ("param", SweepParam * CONST["GD_SWEEP_MAX_PARAMS"]), ("continuation", c_int),
                ("lyapunov", c_bool)]


class SweepOpts(Structure):
    _fields_ = [("magic", c_uint), ("outdir", c_char_p), ("force", c_bool), ("resume", c_bool),
                ("nthreads", c_int), ("stop", POINTER(c_int)), ("progress", SweepProgressFn),
                ("progress_ctx", c_void_p)]


class SweepSummary(Structure):
    _fields_ = [("rows", c_size_t), ("done", c_size_t), ("resumed", c_size_t),
                ("diverged", c_size_t), ("wall_s", c_double)]


class OrbitCaseOpts(Structure):
    _fields_ = [("periods", c_int), ("stop", POINTER(c_int)), ("sample", c_void_p),
                ("sample_ctx", c_void_p)]


ContinueStartFn = CFUNCTYPE(c_int, c_void_p, c_void_p)
ContinuePointFn = CFUNCTYPE(c_int, c_void_p, c_void_p, c_void_p)


class ContinueCaseOpts(Structure):
    _fields_ = [("step", c_double), ("max_points", c_int), ("periods", c_int),
                ("stop", POINTER(c_int)), ("start", ContinueStartFn), ("point", ContinuePointFn),
                ("ctx", c_void_p)]


TorqueFn = CFUNCTYPE(c_double, c_void_p, c_double, POINTER(State))


class Inputs(Structure):
    _fields_ = [("mesh_theta", POINTER(c_double)), ("mesh_k", POINTER(c_double)),
                ("mesh_n", c_size_t), ("drive_t", POINTER(c_double)),
                ("drive_T1", POINTER(c_double)), ("drive_n", c_size_t), ("drive", TorqueFn),
                ("drive_ctx", c_void_p), ("load", TorqueFn), ("load_ctx", c_void_p)]


_C_NAMES = {"from_": "from"}


def _check_layout(cls: type, cname: str) -> None:
    if ctypes.sizeof(cls) != SIZEOF[cname]:
        raise ImportError(f"geardyn: {cname} is {SIZEOF[cname]} bytes in the library, "
                          f"{ctypes.sizeof(cls)} in the package's mirror")
    for name, *_ in cls._fields_:
        key = (cname, _C_NAMES.get(name, name))
        if key in OFFSETOF and getattr(cls, name).offset != OFFSETOF[key]:
            raise ImportError(f"geardyn: {cname}.{key[1]} is at offset {OFFSETOF[key]} in the "
                              f"library, {getattr(cls, name).offset} in the package's mirror")


for _cls, _cname in [(Case_t, "gd_case"), (Analysis_t, "gd_analysis"), (Summary_t, "gd_summary"),
                     (Error, "gd_error"), (State, "gd_state"), (RunOpts, "gd_run_opts"),
                     (RunResult, "gd_run_result"), (Series, "gd_series"),
                     (AnalyzeOpts, "gd_analyze_opts"), (SweepParam, "gd_sweep_param"),
                     (SweepDef, "gd_sweep_def"), (SweepOpts, "gd_sweep_opts"),
                     (SweepSummary, "gd_sweep_summary"), (OrbitCaseOpts, "gd_orbit_case_opts"),
                     (ContinueCaseOpts, "gd_continue_case_opts"), (Inputs, "gd_inputs")]:
    _check_layout(_cls, _cname)


# ---------------------------------------------------------------- prototypes

def _proto(name: str, restype: Any, *argtypes: Any) -> Any:
    """Declare lib.NAME with its C prototype."""
    try:
        f = getattr(lib, name)
    except AttributeError:
        raise ImportError(f"geardyn: the library {_config.LIBRARY} has no {name}") from None
    f.restype = restype
    f.argtypes = list(argtypes)
    return f


P = POINTER
CaseP = P(Case_t)
ErrP = P(Error)
CharPP = P(c_void_p)   # char ** filled by the library (freed with gd_free)

_proto("gd_strerror", c_char_p, c_int)
_proto("gd_status_name", c_char_p, c_int)
_proto("gd_version_string", c_char_p)
_proto("gd_is_auto", c_bool, c_double)
_proto("gd_case_default", None, CaseP)
_proto("gd_case_load", c_int, CaseP, c_char_p, ErrP)
_proto("gd_case_set", c_int, CaseP, c_char_p, ErrP)
_proto("gd_case_validate", c_int, CaseP, ErrP)
_proto("gd_case_write_yaml", c_int, CaseP, c_void_p, ErrP)
_proto("gd_case_key_count", c_size_t)
_proto("gd_case_key_name", c_char_p, c_size_t)
_proto("gd_case_key_unit", c_char_p, c_char_p)
_proto("gd_case_key_index", c_int, c_char_p)
_proto("gd_case_get_number", c_int, CaseP, c_char_p, P(c_double), ErrP)
_proto("gd_column_name", c_char_p, c_int)
_proto("gd_column_unit", c_char_p, c_int)
_proto("gd_model_create", c_void_p, CaseP, ErrP)
_proto("gd_model_free", None, c_void_p)
_proto("gd_run", c_int, CaseP, P(RunOpts), P(RunResult), ErrP)
_proto("gd_run_check_outdir", c_int, P(RunOpts), ErrP)
_proto("gd_series_read", c_int, c_char_p, c_char_p, P(Series), ErrP)
_proto("gd_series_free", None, P(Series))
_proto("gd_outdir_case", c_int, c_char_p, CaseP, ErrP)
_proto("gd_analyze_opts_default", None, P(AnalyzeOpts))
_proto("gd_analyze", c_int, c_char_p, P(AnalyzeOpts), P(Analysis_t), ErrP)
_proto("gd_sweep_def_default", None, P(SweepDef))
_proto("gd_sweep_param_parse", c_int, c_char_p, c_char_p, P(SweepParam), ErrP)
_proto("gd_sweep_validate", c_int, P(SweepDef), ErrP)
_proto("gd_sweep_opts_default", None, P(SweepOpts))
_proto("gd_sweep_check_outdir", c_int, P(SweepOpts), ErrP)
_proto("gd_sweep_run", c_int, P(SweepDef), P(SweepOpts), P(SweepSummary), ErrP)
_proto("gd_sweep_load", c_int, c_char_p, P(SweepDef), ErrP)
_proto("gd_fs_remove_tree", c_int, c_char_p, ErrP)

# the embedding API (gd_embed.h) and the JSON texts (gd_json.h)
_proto("gd_free", None, c_void_p)
RunnerP = c_void_p
_proto("gd_runner_create", RunnerP, CaseP, POINTER(Inputs), ErrP)
_proto("gd_runner_free", None, RunnerP)
_proto("gd_runner_rows_total", c_size_t, RunnerP)
_proto("gd_runner_time", c_double, RunnerP)
_proto("gd_runner_done", c_int, RunnerP)
_proto("gd_runner_set_stop", None, RunnerP, P(c_int))
_proto("gd_runner_set_progress", None, RunnerP, ProgressFn, c_void_p)
_proto("gd_runner_advance_rows", c_int, RunnerP, c_double, c_void_p, c_size_t, P(c_size_t),
       ErrP)
_proto("gd_runner_strobes", P(c_double), RunnerP, P(c_size_t))
_proto("gd_runner_result", c_int, RunnerP, P(RunResult))
_proto("gd_runner_summary_json", c_int, RunnerP, CharPP, ErrP)
for _name in ("gd_geometry_json", "gd_stiffness_json", "gd_modes_json", "gd_case_json"):
    _proto(_name, c_int, CaseP, CharPP, ErrP)
_proto("gd_analysis_json", c_int, P(Analysis_t), CharPP, ErrP)
_proto("gd_analyze_series", c_int, CaseP, P(Series), P(Series), c_char_p, P(AnalyzeOpts),
       P(Analysis_t), ErrP)
_proto("gd_orbit_case_opts_default", None, P(OrbitCaseOpts))
_proto("gd_orbit_case_json", c_int, CaseP, P(OrbitCaseOpts), CharPP, ErrP)
_proto("gd_continue_case_opts_default", None, P(ContinueCaseOpts))
_proto("gd_continue_case", c_int, CaseP, c_char_p, c_double, c_double, P(ContinueCaseOpts),
       c_void_p, CharPP, CharPP, ErrP)

# libc: text written to a FILE * straight into memory (open_memstream), and free
_libc.open_memstream.restype = c_void_p
_libc.open_memstream.argtypes = [P(c_void_p), P(c_size_t)]
_libc.fclose.restype = c_int
_libc.fclose.argtypes = [c_void_p]
_libc.free.restype = None
_libc.free.argtypes = [c_void_p]


def status_name(code: int) -> str:
    return lib.gd_status_name(code).decode()


# ---------------------------------------------------------------- errors and warnings

class GeardynError(RuntimeError):
    """A failure of the library: .code is the gd_status name ("GD_EIO", ...), str() the
    library's message (the one the program prints after "geardyn: ")."""

    def __init__(self, message: str, code: str = "GD_EINVAL") -> None:
        super().__init__(message)
        self.message = message
        self.code = code


def new_error() -> Error:
    """A zeroed gd_error whose warnings go to Python's warnings module."""
    err = Error()
    err.warn = _warn_cb
    return err


@WarnFn
def _warn_cb(ctx: Any, message: bytes) -> None:
    import warnings
    warnings.warn(message.decode(errors="replace"), GeardynWarning, stacklevel=2)


class GeardynWarning(UserWarning):
    """A warning of the library (the program prints it as "geardyn: warning: ...")."""


def check(rc: int, err: Error) -> None:
    """GeardynError with the library's message unless rc is GD_OK."""
    if rc != GD_OK:
        raise GeardynError(message(err, rc), status_name(rc))


def message(err: Error, code: int) -> str:
    text = err.msg.decode(errors="replace")
    return text if text else lib.gd_strerror(code).decode()


def take_text(ptr: c_void_p) -> str:
    """The library's malloc'd text at ptr, freed."""
    if not ptr.value:
        return ""
    try:
        return ctypes.string_at(ptr.value).decode()
    finally:
        lib.gd_free(ptr.value)


def memstream_text(write: Callable[[int], int]) -> tuple[int, str]:
    """Call write(FILE *) on an in-memory stream; its status and the text written."""
    buf = c_void_p()
    size = c_size_t()
    f = _libc.open_memstream(byref(buf), byref(size))
    if not f:
        raise MemoryError("geardyn: open_memstream failed")
    try:
        rc = write(f)
    finally:
        _libc.fclose(f)
    try:
        text = ctypes.string_at(buf.value, size.value).decode() if buf.value else ""
    finally:
        _libc.free(buf.value)
    return rc, text


# ---------------------------------------------------------------- Ctrl-C

class Interruptible:
    """Ctrl-C during a long call: in the main thread, a temporary SIGINT handler that only
    raises a flag (the C call's stop flag, and what its progress callback returns), so the
    library stops cleanly within its next check (0.5 s of wall time or one step); on leaving,
    the previous handler is back and KeyboardInterrupt is raised. Python runs a signal's
    handler only between bytecodes of the main thread, which the progress callback gives it
    during the call. In other threads (which never receive SIGINT in Python) it only holds
    the flag."""

    def __init__(self) -> None:
        self.flag = c_int(0)
        self.hit = False
        self._prev: Any = None
        self._installed = False

    def _handler(self, signum: int, frame: Any) -> None:
        self.hit = True
        self.flag.value = 1

    def __enter__(self) -> "Interruptible":
        if threading.current_thread() is threading.main_thread():
            prev = signal.getsignal(signal.SIGINT)
            if prev is not signal.SIG_IGN and prev is not None:
                self._prev = prev
                signal.signal(signal.SIGINT, self._handler)
                # restart the library's system calls (writes, reads) that the signal interrupts
                signal.siginterrupt(signal.SIGINT, False)
                self._installed = True
        return self

    def __exit__(self, exc_type: Any, exc: Any, tb: Any) -> None:
        if self._installed:
            signal.signal(signal.SIGINT, self._prev)
            self._installed = False
        if self.hit and exc_type is None:
            prev = self._prev
            if callable(prev) and prev is not signal.default_int_handler:
                prev(signal.SIGINT, None)
            raise KeyboardInterrupt

    def progress(self) -> Any:
        """A gd_run_opts.progress callback: 1 (stop) once the flag is up."""
        @ProgressFn
        def cb(ctx: Any, fraction: float, t: float) -> int:
            return 1 if self.flag.value else 0
        return cb

    def sweep_progress(self) -> Any:
        @SweepProgressFn
        def cb(ctx: Any, done: int, total: int) -> int:
            return 1 if self.flag.value else 0
        return cb
