# SPDX-License-Identifier: GPL-3.0-or-later
"""The package itself: what it exports, its generated modules, its struct mirrors."""
import ctypes
import inspect
import os

import pytest

import geardyn
from geardyn import _config, _layout, _lib


def test_exports_are_documented_and_typed():
    for name in geardyn.__all__:
        obj = getattr(geardyn, name)
        if inspect.isfunction(obj):
            assert obj.__doc__ and len(obj.__doc__) > 40, name
            hints = obj.__annotations__
            assert "return" in hints, name
        elif inspect.isclass(obj):
            assert obj.__doc__, name
    assert geardyn.__version__ == _config.VERSION


def test_generated_modules():
    assert os.path.isabs(_config.LIBRARY) and os.path.exists(_config.LIBRARY)
    assert _layout.CONSTANTS["GD_COLUMNS"] == len(geardyn.COLUMNS) == 32
    assert _layout.SIZEOF["gd_case"] == ctypes.sizeof(_lib.Case_t)


def test_a_changed_struct_is_refused():
    """A mirror whose size or field offsets differ from the library's is an ImportError."""
    class Short(ctypes.Structure):
        _fields_ = [("code", ctypes.c_int), ("msg", ctypes.c_char * 500)]

    with pytest.raises(ImportError, match="gd_error"):
        _lib._check_layout(Short, "gd_error")

    class Moved(ctypes.Structure):
        _fields_ = [("magic", ctypes.c_uint), ("outdir", ctypes.c_char_p),
                    ("resume", ctypes.c_bool), ("force", ctypes.c_bool),
                    ("nthreads", ctypes.c_int), ("stop", ctypes.c_void_p),
                    ("progress", ctypes.c_void_p), ("progress_ctx", ctypes.c_void_p)]

    assert ctypes.sizeof(Moved) == _layout.SIZEOF["gd_sweep_opts"]
    with pytest.raises(ImportError, match="offset"):
        _lib._check_layout(Moved, "gd_sweep_opts")
