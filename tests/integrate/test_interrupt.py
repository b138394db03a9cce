"""SIGINT and SIGTERM as a flag: the handlers, and the compiled loop that sees a signal
between two Newton attempts (inside step halving) and returns at the last accepted step."""

import os
import signal
import subprocess
import threading
import time

import numpy as np
import pytest

from varbeam.assembly.system import assemble
from varbeam.integrate import GeneralizedAlpha, GeneralizedAlphaOptions, InterruptFlag
from varbeam.model import Beam, BeamModel, ConstantRate


def small_system():
    beam = Beam.circular(0.03, 2000.0, 2e8)
    return assemble(BeamModel(beam=beam, length=ConstantRate(1.0, 0.1), elements=4))


def kill_later(signum: int, delay: float) -> subprocess.Popen:
    """Send ``signum`` to this process after ``delay`` s from another process: a compiled
    call holds the interpreter, so no thread of this one could."""
    return subprocess.Popen(["sh", "-c", f"sleep {delay}; kill -{signum} {os.getpid()}"])


def test_first_signal_sets_the_flag_second_raises_and_handlers_come_back():
    before = {s: signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM)}
    with InterruptFlag() as flag:
        assert flag.active and flag.fd >= 0 and not flag.is_set
        signal.raise_signal(signal.SIGTERM)  # no exception: only the flag
        assert flag.is_set and flag.name == "SIGTERM"
        assert os.read(flag.fd, 64) == bytes([signal.SIGTERM])  # the wakeup pipe has it
        with pytest.raises(KeyboardInterrupt):
            signal.raise_signal(signal.SIGINT)  # a second one stops at once
        assert not flag.active and flag.fd == -1
    assert {s: signal.getsignal(s) for s in before} == before
    assert signal.set_wakeup_fd(-1) == -1  # the wakeup descriptor was put back too


def test_the_flag_is_inert_outside_the_main_thread():
    seen = []

    def body():
        with InterruptFlag() as flag:
            seen.append((flag.active, flag.fd))

    thread = threading.Thread(target=body)
    thread.start()
    thread.join()
    assert seen == [(False, -1)]


def test_a_signal_stops_the_compiled_loop_inside_step_halving():
    """A step that can never converge (no Newton iteration allowed), halved 2e7 times
    (no smallest step; seconds of halvings): the compiled call must return within a
    second of SIGINT (else it ends with a StepFailure after all the halvings), with
    the flag set and the state and every counter as they were at the last accepted
    step, so that the run continues from there as if nothing had happened."""
    system = small_system()
    q0, v0 = system.initial_state()
    options = GeneralizedAlphaOptions(step=1e-3, max_newton=0, min_step=0.0, max_halvings=2 * 10**7)
    stepper = GeneralizedAlpha(system, 0.0, q0, v0, options)
    stepper.advance(0.0, 1.0, np.zeros(0))  # no step: loads (or compiles) the kernel
    state, stats = stepper.state_dict(), stepper.stats
    with InterruptFlag() as flag:
        killer = kill_later(signal.SIGINT, 0.3)
        tic = time.monotonic()
        samples = stepper.advance(1.0, 1.0, np.array([0.5, 1.0]), interrupt=flag)
        elapsed = time.monotonic() - tic
        killer.wait()
    assert flag.name == "SIGINT", "the loop returned without the signal"
    assert elapsed < 0.3 + 1.0
    assert samples == [] and stepper.status == "running"
    assert stepper.stats == stats  # the abandoned attempts are not counted
    after = stepper.state_dict()
    assert all(np.array_equal(after[k], state[k]) for k in state)


def test_a_wall_budget_returns_at_an_accepted_step_and_changes_no_step():
    """advance(wall_budget=0) returns after each accepted step; the steps are those of
    one call to the end."""
    system = small_system()
    q0, v0 = system.initial_state()
    times = np.linspace(0.01, 0.2, 20)
    one = GeneralizedAlpha(system, 0.0, q0, v0)
    whole = one.advance(0.2, 0.2, times)
    many = GeneralizedAlpha(system, 0.0, q0, v0)
    pieces, calls = [], 0
    while many.t < 0.2 - 1e-12:
        pieces += many.advance(0.2, 0.2, times[len(pieces) :], wall_budget=0.0)
        calls += 1
    assert calls == many.stats.steps == one.stats.steps
    assert len(pieces) == len(whole)
    assert all(np.array_equal(a[0], b[0]) for a, b in zip(pieces, whole, strict=True))
    assert np.array_equal(many.q, one.q)
