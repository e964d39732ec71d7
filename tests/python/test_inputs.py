# SPDX-License-Identifier: GPL-3.0-or-later
"""geardyn.simulate with tables from arrays and torques from callables (gd_inputs): the same
bits as the same table from a file, or as the law the callable restates."""
import math

import numpy as np
import pytest

import geardyn


def same_bits(a, b):
    a = np.ascontiguousarray(a, dtype=np.float64)
    b = np.ascontiguousarray(b, dtype=np.float64)
    return a.shape == b.shape and np.array_equal(a.view(np.uint64), b.view(np.uint64))


@pytest.fixture()
def case(example):
    c = geardyn.Case(example("cobem2023"))
    c["solver.duration"] = 0.02
    return c


def write_table(path, header, x, y):
    """a two-column CSV table as the case files' readers take it, every digit kept"""
    path.write_text(header + "\n" + "".join("%.17g,%.17g\n" % r for r in zip(x, y)))
    return str(path)


def columns_equal(a, b):
    return all(same_bits(a[k], b[k]) for k in geardyn.COLUMNS)


def test_load_callback_is_the_constant_law(case):
    """a constant load callback is load.law constant: the law is held over each sub-step as a
    callback is (doc/theory.md §6.2), so every column is the same bits"""
    case["load.law"] = "constant"
    ref = geardyn.simulate(case)
    T2 = float(ref["T2"][0])
    calls = []

    def load(t, q, v):
        calls.append(t)
        assert q.shape == (12,) and v.shape == (12,)
        return T2

    got = geardyn.simulate(case, load=load)
    assert columns_equal(ref, got)
    # once at the start, then once per step (no event splits a step without backlash)
    assert len(calls) >= len(ref["t"]) - 1


def test_drive_table_from_arrays_is_the_file(case, tmp_path):
    t = np.linspace(0.0, 0.03, 31)
    T1 = 100.0 + 10.0 * np.sin(300.0 * t)
    filed = case.copy()
    filed["drive.law"] = "table"
    filed["drive.table"] = write_table(tmp_path / "drive.csv", "t[s],T1[N*m]", t, T1)
    assert columns_equal(geardyn.simulate(filed), geardyn.simulate(case, drive_table=(t, T1)))


def test_mesh_table_from_arrays_is_the_file(case, tmp_path):
    z1 = int(case["gear1.teeth"])
    theta = np.arange(16) * (2.0 * math.pi / z1) / 16
    k = 3.3e8 * (1.0 + 0.2 * np.cos(z1 * theta))
    filed = case.copy()
    filed["mesh.model"] = "table"
    filed["mesh.table"] = write_table(tmp_path / "mesh.csv", "theta1[rad],k[N/m]", theta, k)
    assert columns_equal(geardyn.simulate(filed), geardyn.simulate(case, mesh_table=(theta, k)))


def test_callback_exception_is_raised(case):
    with pytest.raises(ZeroDivisionError):
        geardyn.simulate(case, load=lambda t, q, v: 1 / 0)
    # the library is usable afterwards
    assert geardyn.simulate(case).summary["status"] == "complete"


def test_bad_inputs_refused(case, tmp_path):
    with pytest.raises(geardyn.GeardynError, match="mesh table"):
        geardyn.simulate(case, mesh_table=([0.0], [3e8]))
    with pytest.raises(TypeError, match="drive_table"):
        geardyn.simulate(case, drive_table=np.zeros(3))
    with pytest.raises(TypeError, match="load"):
        geardyn.simulate(case, load=5.0)
    with pytest.raises(ValueError, match="in memory only"):
        geardyn.simulate(case, tmp_path / "out", load=lambda t, q, v: 0.0)
