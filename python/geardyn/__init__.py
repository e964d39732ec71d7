# SPDX-License-Identifier: GPL-3.0-or-later
"""geardyn from Python: the nonlinear dynamics of a helical gear pair (doc/python.md).

    import geardyn
    case = geardyn.Case("examples/cobem2023-backlash.yaml")
    case["solver.duration"] = 5.0            # s
    r = geardyn.simulate(case)
    r["y1"], r["t"]                          # numpy columns (m, s), views of one array
    r.summary["steady_state"]["mesh"]["dynamic_factor"]
    geardyn.analyze(r, lyapunov=False)["regime"]

The calls mirror the commands of the geardyn program and return its JSON keys; SI units
throughout. Long calls release the GIL and stop on Ctrl-C with KeyboardInterrupt. The same
case gives the same bits as the program.
"""
from __future__ import annotations

try:
    import numpy as _numpy  # noqa: F401
except ImportError as _e:  # pragma: no cover - depends on the interpreter
    import sys as _sys
    raise ImportError(
        f"geardyn needs numpy, which {_sys.executable} lacks: Debian's python3-numpy "
        f"(scripts/bootstrap.sh installs it) serves /usr/bin/python3") from _e

from ._lib import GeardynError, GeardynWarning
from ._case import Case, CaseError
from ._simulate import COLUMNS, UNITS, Result, Series, read_case, read_series, simulate
from ._commands import (SweepResult, analyze, continue_branch, geometry, modes, orbit,
                        read, read_sweep, stiffness, sweep)
from . import _config, _lib

__version__: str = _lib.lib.gd_version_string().decode()

__all__ = ["Case", "CaseError", "GeardynError", "GeardynWarning", "Result", "Series",
           "SweepResult", "COLUMNS", "UNITS", "geometry", "stiffness", "modes", "simulate",
           "analyze", "sweep", "orbit", "continue_branch", "read", "read_series", "read_case",
           "read_sweep"]
