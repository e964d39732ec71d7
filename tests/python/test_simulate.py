# SPDX-License-Identifier: GPL-3.0-or-later
"""geardyn.simulate and geardyn.read: the program's bits, columns as views, OUTDIRs."""
import json
import os

import numpy as np
import pytest

import geardyn

DURATION = "0.3"   # s: short, but past the start-up and into the steady window


def same_bits(a, b):
    a = np.ascontiguousarray(a, dtype=np.float64)
    b = np.ascontiguousarray(b, dtype=np.float64)
    return a.shape == b.shape and np.array_equal(a.view(np.uint64), b.view(np.uint64))


def without_wall(text):
    """summary.json's lines less those whose values are wall time."""
    return [l for l in text.splitlines() if '"wall_s"' not in l]


@pytest.fixture(scope="module", params=["cobem2023", "cobem2023-backlash-paperfit"])
def pair(request, cli, example, tmp_path_factory):
    """(the case, the program's OUTDIR of it)."""
    path = example(request.param)
    out = str(tmp_path_factory.mktemp("cli") / request.param)
    cli("simulate", path, "--set", "solver.duration=" + DURATION, "-o", out, "--quiet")
    case = geardyn.Case(path)
    case["solver.duration"] = float(DURATION)
    return case, out


def test_columns_are_views_of_one_array():
    c = geardyn.Case(solver__duration=0.05)
    r = geardyn.simulate(c)
    assert r.status == "complete" and r.summary["status"] == "complete"
    assert r.data.shape == (len(r), len(geardyn.COLUMNS)) and r.data.dtype == np.float64
    assert r.data.flags["C_CONTIGUOUS"]
    y1 = r["y1"]
    assert np.shares_memory(y1, r.data) and y1.base is not None
    assert list(r.keys()) == list(geardyn.COLUMNS)
    assert geardyn.COLUMNS[:3] == ("t", "y1", "z1") and geardyn.UNITS["y1"] == "m"
    assert r["t"][0] == 0.0 and r["t"][-1] == pytest.approx(0.05)
    # rows: the initial state, then every output.every-th step
    assert len(r) == 1 + round(0.05 / 1e-5) // 5
    with pytest.raises(KeyError):
        r["nope"]
    assert r.case.to_dict() == c.to_dict() and r.outdir is None


def test_bits_equal_the_program(pair):
    case, out = pair
    r = geardyn.simulate(case)
    ts = geardyn.read(out)
    assert same_bits(r.data, ts.data)
    assert same_bits(r.poincare.data, ts.poincare.data) and len(r.poincare) > 0
    with open(os.path.join(out, "summary.json")) as f:
        text = f.read()
    assert without_wall(r.summary_text) == without_wall(text)
    a, b = dict(r.summary), json.loads(text)
    a["run"].pop("wall_s"), b["run"].pop("wall_s")
    assert a == b


def test_bits_equal_h5py(pair):
    # python3-h5py is in scripts/bootstrap.sh: a missing one fails here rather than skipping
    import h5py
    case, out = pair
    r = geardyn.simulate(case)
    with h5py.File(os.path.join(out, "timeseries.h5"), "r") as f:
        for name in geardyn.COLUMNS:
            assert same_bits(r[name], f[name][...]), name
            assert f[name].attrs["units"] in (geardyn.UNITS[name],
                                             geardyn.UNITS[name].encode())


def test_simulate_into_outdir(pair, tmp_path):
    case, out = pair
    mine = str(tmp_path / "run")
    r = geardyn.simulate(case, mine)
    assert r.outdir == mine
    for f in ("timeseries.h5", "poincare.csv", "case.yaml"):
        with open(os.path.join(mine, f), "rb") as a, open(os.path.join(out, f), "rb") as b:
            assert a.read() == b.read(), f
    with pytest.raises(geardyn.GeardynError) as e:
        geardyn.simulate(case, mine)   # holds results: as the program, it needs force
    assert e.value.code == "GD_EEXIST"
    assert geardyn.simulate(case, mine, force=True).status == "complete"


def test_read(pair):
    case, out = pair
    r = geardyn.read(out)
    assert isinstance(r, geardyn.Result) and r.outdir == out
    assert r.case.to_dict() == case.to_dict()
    assert r.summary["status"] == "complete"
    assert len(r.poincare) == r.summary["poincare"]["points"]
    assert same_bits(geardyn.read_series(out, "poincare").data, r.poincare.data)
    with pytest.raises(geardyn.GeardynError):
        geardyn.read(out + "-none")
    with pytest.raises(geardyn.GeardynError, match="not an output directory"):
        geardyn.read(os.path.dirname(out))


def test_diverged_is_a_result(cli, tmp_path):
    """A run that diverges is a result with its rows up to there, as the program's outputs."""
    c = geardyn.Case()
    c["mesh.stiffness_scale"] = 1e-9
    c["solver.duration"] = 0.05
    r = geardyn.simulate(c)
    assert r.status == "diverged"
    out = str(tmp_path / "d")
    p = cli("simulate", "--set", "mesh.stiffness_scale=1e-9", "--set", "solver.duration=0.05",
            "-o", out, "--quiet", check=False)
    assert p.returncode == 1
    ref = geardyn.read(out)
    assert same_bits(r.data, ref.data)
    assert r.summary["t_stop"] == ref.summary["t_stop"]


def test_done_check():
    """The issue's check: the default case's run completes."""
    c = geardyn.Case()
    c["output.every"] = 1000   # the 100 s run, with few rows kept
    assert geardyn.simulate(c).summary["status"] == "complete"
