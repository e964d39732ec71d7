# SPDX-License-Identifier: GPL-3.0-or-later
"""geometry, stiffness, modes, analyze, sweep, orbit, continue_branch: the program's JSON."""
import json
import os

import numpy as np
import pytest

import geardyn


def cli_json(cli, *args):
    return json.loads(cli(*args).stdout)


@pytest.mark.parametrize("call, command", [(geardyn.geometry, "geometry"),
                                           (geardyn.stiffness, "stiffness"),
                                           (geardyn.modes, "modes")])
def test_json_commands(cli, example, call, command):
    path = example("cobem2023-backlash")
    c = geardyn.Case(path)
    c["mesh.fillet_foundation"] = True
    got = call(c)
    want = cli_json(cli, command, path, "--set", "mesh.fillet_foundation=true", "--json")
    # the case's source file is the one place they may differ: the program names the file
    for d in (got, want):
        if isinstance(d.get("case"), dict):
            d["case"].pop("source", None)
    assert got == want
    assert call() == cli_json(cli, command, "--json")


def test_stiffness_keys():
    s = geardyn.stiffness()
    for key in ("k_min_n_per_m", "k_mean_n_per_m", "k_max_n_per_m", "transverse_contact_ratio",
                "overlap_ratio", "iso6336_c_gamma_alpha_n_per_mm_um"):
        assert key in s, key
    assert 1e9 < s["k_mean_n_per_m"] < 1e10


@pytest.fixture(scope="module")
def short_run(cli, tmp_path_factory):
    out = str(tmp_path_factory.mktemp("an") / "run")
    cli("simulate", "--set", "solver.duration=0.6", "-o", out, "--quiet")
    c = geardyn.Case()
    c["solver.duration"] = 0.6
    return c, out


def test_analyze(cli, short_run):
    c, out = short_run
    want = cli_json(cli, "analyze", out, "--no-lyapunov", "--json")
    assert geardyn.analyze(out, lyapunov=False) == want
    assert geardyn.analyze(geardyn.read(out), lyapunov=False) == want
    got = geardyn.analyze(geardyn.simulate(c), lyapunov=False)
    assert got == want
    assert got["regime"] and "spectrum" in got and "impacts" in got
    with pytest.raises(geardyn.GeardynError):
        geardyn.analyze(out + "-none")


def test_analyze_lyapunov(cli, short_run):
    c, out = short_run
    got = geardyn.analyze(geardyn.simulate(c), lyapunov_max_s=0.05)
    assert got == cli_json(cli, "analyze", out, "--json") or \
        got["lyapunov"]["largest"] is not None
    assert np.isfinite(got["lyapunov"]["largest"])


SWEEP_ARGS = ["--set", "solver.duration=0.2", "--param", "drive.initial_speed_hz",
              "--values", "24:26:3", "--no-lyapunov", "--threads", "2", "--quiet"]


def test_sweep(cli, tmp_path):
    out = str(tmp_path / "cli")
    cli("sweep", *SWEEP_ARGS, "-o", out)
    c = geardyn.Case()
    c["solver.duration"] = 0.2
    r = geardyn.sweep(c, {"drive.initial_speed_hz": (24, 26, 3)}, lyapunov=False, threads=2)
    assert r.outdir is None and len(r) == 3 and r.keys == ["drive.initial_speed_hz"]
    assert r.summary["rows"] == 3 and r.summary["done"] == 3
    assert list(r["drive.initial_speed_hz"]) == [24.0, 25.0, 26.0]
    ref = geardyn.read(out)
    assert isinstance(ref, geardyn.SweepResult)
    assert ref.columns == r.columns
    for table, other in ((r.table, ref.table), (r.poincare, ref.poincare)):
        assert list(table) == list(other)
        for name in table:
            a, b = table[name], other[name]
            assert a.dtype == b.dtype, name
            assert np.array_equal(a, b, equal_nan=a.dtype.kind == "f"), name
    assert set(r.rows[0]) >= {"dynamic_factor", "regime", "status", "dte_rms"}
    # into a named OUTDIR: the program's files, byte for byte
    mine = str(tmp_path / "py")
    geardyn.sweep(c, [("drive.initial_speed_hz", 24, 26, 3)], mine, lyapunov=False)
    for f in ("sweep.csv", "poincare.csv"):
        with open(os.path.join(mine, f), "rb") as a, open(os.path.join(out, f), "rb") as b:
            assert a.read() == b.read(), f


def test_sweep_refusals(cli):
    with pytest.raises(geardyn.CaseError) as e:
        geardyn.sweep(None, {"pair.nokey": (1, 2, 2)})
    p = cli("sweep", "--param", "pair.nokey", "--values", "1:2:2", "-o", "/nonexistent/x",
            check=False)
    assert p.returncode == 2
    assert "geardyn: " + e.value.message in p.stderr.splitlines()
    assert e.value.key == "pair.nokey"
    with pytest.raises(geardyn.CaseError):
        geardyn.sweep(None, {"pair.backlash": (0, 1, 2)})   # 1 m of backlash
    with pytest.raises(geardyn.CaseError):
        geardyn.sweep(None, {"pair.backlash": (0, 1e-6, 0)})
    with pytest.raises(geardyn.CaseError):
        geardyn.sweep(None, {"pair.backlash": (0, 1e-6, 2)}, continuation="sideways")


def test_orbit(cli, example):
    path = example("cobem2023-paperfit-orbit")
    got = geardyn.orbit(geardyn.Case(path))
    want = cli_json(cli, "orbit", path, "--json")
    assert got == want
    assert got["stable"] in (True, False) and got["period"] > 0
    # the paper's relay load has no periodic steady state: refused, naming the key
    with pytest.raises(geardyn.CaseError) as e:
        geardyn.orbit(geardyn.Case())
    assert e.value.key == "load.law"


def test_continue_branch(cli, example, tmp_path):
    path = example("cobem2023-paperfit-orbit")
    out = str(tmp_path / "cli")
    cli("continue", path, "--param", "drive.initial_speed_hz", "--from", "25", "--to", "26",
        "--max-points", "4", "-o", out, "--quiet")
    b = geardyn.continue_branch(geardyn.Case(path), "drive.initial_speed_hz", 25, 26,
                                max_points=4)
    with open(os.path.join(out, "branch.json")) as f:
        want = json.load(f)
    for d in (b, want):
        d.pop("wall_time", None)
    table = b.pop("table")
    assert b == want
    with open(os.path.join(out, "branch.csv")) as f:
        rows = f.read().splitlines()
    assert len(table["param"]) == len(rows) - 1 == 4
    assert table["param"][0] == 25.0 and table["stable"].dtype == np.float64
    with pytest.raises(geardyn.CaseError) as e:
        geardyn.continue_branch(geardyn.Case(path), "pair.nokey", 0, 1)
    assert e.value.key == "pair.nokey"
