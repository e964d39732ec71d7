# SPDX-License-Identifier: GPL-3.0-or-later
"""What a Python user expects of long calls: the GIL released (two threads run two
simulations at once), Ctrl-C raising KeyboardInterrupt with the library usable after it,
and the library's warnings as Python warnings."""
import os
import signal
import threading
import time
import warnings

import numpy as np
import pytest

import geardyn


def long_case():
    """The paper's 100 s run (about 1 s of stepping on a quiet core), few rows kept."""
    c = geardyn.Case()
    c["output.every"] = 1000
    return c


def interrupt_after(seconds):
    t = threading.Timer(seconds, os.kill, (os.getpid(), signal.SIGINT))
    t.start()
    return t


def test_gil_released_during_a_run():
    """While one thread is inside a long simulate, another runs Python code: the call does
    not hold the GIL (with it held, the main thread could not come back from its sleeps
    until the run returned)."""
    done = threading.Event()
    c = geardyn.Case(solver__duration=10.0, output__every=1000)

    def run():
        geardyn.simulate(c)
        done.set()

    t = threading.Thread(target=run)
    t0 = time.perf_counter()
    t.start()
    n = 0
    while not done.is_set():
        n += 1
        time.sleep(0.005)
    t.join()
    wall = time.perf_counter() - t0
    assert n >= 5, f"{n} turns of the loop in {wall:.2f} s"


def test_two_threads_run_at_once():
    """Two threads, two simulations: with the GIL held through the call they would take at
    least the time of two runs one after the other (2 t1). Released, they overlap: on 2 free
    cores about t1, so under the bound 0.8 (2 t1), which leaves room for the noise of a
    shared machine; t1 is the mean of a run before and one after the pair, so a change of
    load during the measurement is shared. A serialising call cannot meet the bound in any
    attempt; three attempts absorb a burst of load from elsewhere. The bound needs a free
    core: Linux's autogroup scheduler gives one session one share of a busy machine however
    many threads it runs, so when the load average shows no core free the speed is not
    judged (the runs' bits still are)."""
    c = geardyn.Case()
    c["solver.duration"] = 30.0     # about 0.4 s a run on a quiet core: thread start-up is small
    c["output.every"] = 100
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", geardyn.GeardynWarning)
        ref = geardyn.simulate(c)       # also the warm-up (the mesh table, page faults)
        results = [None, None]

        def run(i):
            results[i] = geardyn.simulate(c)

        walls = []
        for attempt in range(3):
            t0 = time.perf_counter()
            geardyn.simulate(c)
            a = time.perf_counter() - t0
            threads = [threading.Thread(target=run, args=(i,)) for i in range(2)]
            t0 = time.perf_counter()
            for t in threads:
                t.start()
            for t in threads:
                t.join()
            pair = time.perf_counter() - t0
            t0 = time.perf_counter()
            geardyn.simulate(c)
            b = time.perf_counter() - t0
            single = (a + b) / 2
            walls.append((round(single, 3), round(pair, 3)))
            for r in results:
                assert np.array_equal(r.data.view(np.uint64), ref.data.view(np.uint64))
            if pair < 0.8 * 2 * single:
                return
    load = os.getloadavg()[0]
    if load > (os.cpu_count() or 1) - 0.5:
        pytest.skip(f"no free core (load average {load:.1f}): two threads took {walls} "
                    f"(single, pair) s")
    pytest.fail(f"two threads took {walls} (single, pair) s: not under 0.8 of two runs")


@pytest.mark.parametrize("into_outdir", [False, True])
def test_ctrl_c(tmp_path, into_outdir):
    short = geardyn.Case(solver__duration=0.05)
    before = geardyn.simulate(short)
    out = str(tmp_path / "run") if into_outdir else None
    timer = interrupt_after(0.3)
    t0 = time.perf_counter()
    with pytest.raises(KeyboardInterrupt):
        geardyn.simulate(long_case(), out)
    timer.join()
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler
    if into_outdir:
        # the run stopped early with valid outputs, as the program's on SIGINT
        r = geardyn.read(out)
        assert r.status == "interrupted" and r.summary["t_stop"] < 100
    # the next call works and gives the same bits as before
    after = geardyn.simulate(short)
    assert np.array_equal(after.data.view(np.uint64), before.data.view(np.uint64))
    assert time.perf_counter() - t0 < 60


def test_ctrl_c_sweep():
    c = geardyn.Case()
    c["solver.duration"] = 4.0
    c["output.every"] = 1000
    timer = interrupt_after(0.3)
    with pytest.raises(KeyboardInterrupt):
        geardyn.sweep(c, {"drive.initial_speed_hz": (20, 30, 8)}, lyapunov=False, threads=1)
    timer.join()
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler


def test_warnings_as_the_program_prints_them(cli, tmp_path):
    c = geardyn.Case(solver__duration=0.02)
    with pytest.warns(geardyn.GeardynWarning) as w:
        c["output.every"] = 1000
        geardyn.simulate(c)
    p = cli("simulate", "--set", "solver.duration=0.02", "--set", "output.every=1000", "-o",
            str(tmp_path / "w"), "--quiet")
    printed = [l[len("geardyn: warning: "):] for l in p.stderr.splitlines()
               if l.startswith("geardyn: warning: ")]
    assert printed and printed[0] in [str(x.message) for x in w]
