"""Threads, the GIL and signals: Python runs while a fit is in progress; Ctrl-C stops a cross-validated fit
within a second leaving nothing behind; progress callbacks; the OpenMP wait policy set at import."""

import os
import signal
import subprocess
import sys
import textwrap
import threading
import time

import numpy as np
import pytest

import dynkern
from dynkern._dynkern import _testing


def largest_pause_while(work):
    """Runs work() on a thread; returns (its duration, the largest gap between the main thread's ticks)."""
    go = threading.Event()
    finished = threading.Event()
    span = []

    def run():
        go.wait()  # the main thread is ticking
        t0 = time.perf_counter()
        work()
        span.append(time.perf_counter() - t0)
        finished.set()

    thread = threading.Thread(target=run)
    thread.start()
    ticks = [time.perf_counter()]
    go.set()
    while not finished.is_set():
        time.sleep(0.001)
        ticks.append(time.perf_counter())
    thread.join()
    return span[0], float(np.max(np.diff(ticks)))


def test_python_runs_while_a_fit_is_in_progress():
    sim = dynkern.simulate(dynkern.Robot.random(3, seed=1), 600, seed=1)
    est = dynkern.KernelRidge(kernel="rbfs", cv=3, n_threads=1)

    def fits():  # fits for at least 0.4 s, long enough for the measurement to mean something on any machine
        t0 = time.perf_counter()
        while time.perf_counter() - t0 < 0.4:
            est.fit(sim.X, sim.tau)

    duration, pause = largest_pause_while(fits)
    assert pause < 0.5 * duration, (duration, pause)
    # The negative control: a call that keeps the GIL stops the main thread for its whole length.
    held, blocked = largest_pause_while(lambda: _testing.hold_gil(0.3))
    assert blocked > 0.8 * held


def test_progress_callback_sees_every_configuration(data3):
    train, _ = data3
    calls = []
    est = dynkern.KernelRidge(kernel="rbfs", cv=3, ignore_q="auto", sigma_grid=[1.0, 4.0])
    est.fit(train.X, train.tau, progress=lambda done, total: calls.append((done, total)))
    # one call per kernel configuration (sigma values x joint selections), counting its folds
    configurations, folds = 2 * 2, 3
    assert calls[:configurations] == [(folds * i, configurations * folds) for i in range(1, configurations + 1)]
    # then the refit's steps (FitOptions::progress), the parts' last: one part per distinct kernel
    refit = calls[configurations:]
    assert refit and all(0 <= done <= total for done, total in refit)
    parts = len(est.fit_info_["parts"])
    assert refit[-1] == (parts, parts)


def test_progress_without_cv_reports_the_fit_steps(data3):
    train, _ = data3
    calls = []
    est = dynkern.KernelRidge(kernel="rbfs", sigma=2.0, lam=1e-3)
    est.fit(train.X, train.tau, progress=lambda done, total: calls.append((done, total)))
    # the Gram matrix's panel(s), the factorization's region(s), the one part
    assert len(calls) >= 3 and all(0 <= done <= total for done, total in calls), calls
    assert calls[-1] == (1, 1)


def test_keyboard_interrupt_from_the_callback_stops_a_fit_without_cv(data3):
    train, test = data3
    est = dynkern.KernelRidge(kernel="rbfs", sigma=2.0, lam=1e-3).fit(train.X[:100], train.tau[:100])
    before = est.predict(test.X)
    calls = []

    def interrupt(done, total):
        calls.append((done, total))
        if len(calls) == 2:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        est.set_params(lam=1e-4).fit(train.X, train.tau, progress=interrupt)
    assert len(calls) == 2  # stopped at once
    est.set_params(lam=1e-3)
    np.testing.assert_array_equal(est.predict(test.X), before)  # the previous model, untouched
    assert est.n_features_in_ == 9


def test_sigint_stops_an_exact_fit_without_cv_at_the_next_step():
    # A real SIGINT from another thread while the fit runs in C++ (GIL released)
    # raises KeyboardInterrupt at the hook's next step: counted in steps, not
    # seconds (the time a step takes is the machine's; bench/fit_progress.py
    # measures the interval between steps).
    sim = dynkern.simulate(dynkern.Robot.random(3, seed=2), 3000, seed=2)
    est = dynkern.KernelRidge(kernel="rbfs", sigma=2.0, lam=1e-3)
    full = []
    est.fit(sim.X, sim.tau, progress=lambda done, total: full.append(done))
    assert len(full) > 4, full  # enough steps to stop in between
    calls = []
    first_step = threading.Event()
    sent_at = []

    def progress(done, total):
        calls.append(done)
        first_step.set()

    def send():
        first_step.wait(60)
        sent_at.append(len(calls))
        os.kill(os.getpid(), signal.SIGINT)

    sender = threading.Thread(target=send)
    sender.start()
    with pytest.raises(KeyboardInterrupt):
        est.fit(sim.X, sim.tau, progress=progress)
        time.sleep(5)  # the fit finished before the signal: fail below, not hang
    sender.join()
    assert sent_at, "no signal sent"
    assert len(calls) <= sent_at[0] + 2, (sent_at, len(calls))  # stopped at the next step
    assert len(calls) < len(full), (len(calls), len(full))  # before the fit's end


def test_an_exception_in_the_callback_stops_the_fit(data3):
    train, _ = data3

    def stop(done, total):
        if done == 6:  # the second kernel configuration's folds are done
            raise LookupError("stop at unit 6")

    est = dynkern.KernelRidge(kernel="rbfs", cv=3)
    with pytest.raises(LookupError, match="^stop at unit 6$"):
        est.fit(train.X, train.tau, progress=stop)
    assert not hasattr(est, "model_")
    est.fit(train.X, train.tau)  # and the library is fine afterwards
    assert est.model_.dof == 3


INTERRUPTED_FIT = textwrap.dedent("""
    import sys, time
    import dynkern
    sim = dynkern.simulate(dynkern.Robot.random(3, seed=1), 800, seed=1)
    est = dynkern.KernelRidge(kernel="rbfs", cv=3, ignore_q="auto", n_threads=1)
    def progress(done, total):
        print("unit", done, total, time.monotonic(), flush=True)
    try:
        est.fit(sim.X, sim.tau, progress=progress)
        est.save(sys.argv[1])
    except KeyboardInterrupt:
        print("interrupted", time.monotonic(), flush=True)  # CLOCK_MONOTONIC: the parent's clock too
        raise
""")


def test_ctrl_c_stops_a_fit_within_a_second(tmp_path):
    model = tmp_path / "never.dkm"
    child = subprocess.Popen([sys.executable, "-c", INTERRUPTED_FIT, str(model)], stdout=subprocess.PIPE,
                             stderr=subprocess.PIPE, text=True, env=os.environ.copy())
    first = [child.stdout.readline() for _ in range(3)]  # the fit is under way
    assert all(line.startswith("unit ") for line in first), "".join(first) + child.stderr.read()
    configurations = int(first[0].split()[2]) // 3  # progress counts folds: cv=3
    unit = (float(first[2].split()[3]) - float(first[0].split()[3])) / 2  # seconds per configuration here and now
    time.sleep(unit / 2)  # into the next configuration's C++ work, not the callback's Python code
    sent = time.monotonic()
    child.send_signal(signal.SIGINT)
    out, err = child.communicate(timeout=60)
    assert child.returncode != 0 and "KeyboardInterrupt" in err, err
    lines = out.splitlines()
    assert lines[-1].startswith("interrupted ")
    latency = float(lines[-1].split()[1]) - sent  # until the exception, not the interpreter's exit
    # At the next configuration: within a second, unless a loaded machine makes one configuration longer.
    assert latency < max(1.0, 2 * unit + 0.2), (latency, unit)
    assert sum(float(line.split()[3]) > sent for line in lines[:-1]) <= 1
    assert 3 + len(lines) - 1 < configurations  # it did stop early
    assert not model.exists() and not list(tmp_path.iterdir())  # nothing written, nothing half-written


def run_python(code, **env):
    environment = {k: v for k, v in os.environ.items() if k != "OMP_WAIT_POLICY"}
    environment.update(env)
    done = subprocess.run([sys.executable, "-W", "always", "-c", code], capture_output=True, text=True,
                          env=environment)
    assert done.returncode == 0, done.stderr
    return done.stdout.strip(), done.stderr


def test_importing_dynkern_sets_the_passive_wait_policy():
    out, err = run_python("import os, dynkern; print(os.environ['OMP_WAIT_POLICY'], *dynkern.wait_policy())")
    assert out == "PASSIVE PASSIVE dynkern" and "RuntimeWarning" not in err
    out, _ = run_python("import dynkern; print(*dynkern.wait_policy())", OMP_WAIT_POLICY="ACTIVE")
    assert out == "ACTIVE environment"


def test_a_late_import_warns():
    out, err = run_python("import sklearn, dynkern; print(*dynkern.wait_policy())")
    assert out == "default libgomp loaded before dynkern"
    assert "RuntimeWarning: dynkern: libgomp (OpenMP) was loaded before dynkern" in err


def test_concurrent_fits_equal_sequential_ones(data3):
    train, test = data3
    settings = [dict(kernel="rbfs", cv=3), dict(kernel="pol", cv=2, ignore_q=1)]
    alone = [dynkern.KernelRidge(**s).fit(train.X, train.tau).model_.to_bytes() for s in settings]
    together = [None, None]

    def fit(i):
        together[i] = dynkern.KernelRidge(**settings[i]).fit(train.X, train.tau).model_.to_bytes()

    threads = [threading.Thread(target=fit, args=(i,)) for i in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert together == alone
