"""Ctrl-C and SIGTERM as a flag the time loop checks, never as an exception.

Python turns SIGINT into a ``KeyboardInterrupt`` raised at whatever bytecode runs
next: in a garbage-collection callback it is printed and lost, and between the
compiled call that advanced the state and the line that stores its samples it
loses those samples. While an :class:`InterruptFlag` is active (a context manager,
main thread only) SIGINT and SIGTERM only set the flag; the driver
(:func:`varbeam.integrate.driver.integrate`) checks it between chunks and ends the
run at the last accepted step, with every sample up to it.

A compiled call does not return to the interpreter, so a Python handler cannot run
inside it. Python's own C-level handler also writes the signal's number to the
*wakeup* file descriptor (:func:`signal.set_wakeup_fd`); the flag points it at a
non-blocking pipe, and the compiled loop reads that pipe (:func:`signal_arrived`,
at most every :data:`POLL_INTERVAL` s, before every Newton attempt: the first of a
step and every retry after a halving) and returns at once when a signal arrived,
the step in progress abandoned and the state left at the last accepted step. The
Python handler then runs as soon as the call returns. Any signal with a Python
handler wakes the loop this way (a ``SIGALRM`` of a test, say); only SIGINT and
SIGTERM set the flag, and the loop simply goes on after the others.

A second SIGINT or SIGTERM while the flag is set raises ``KeyboardInterrupt`` and
puts back the handlers found on entry, so a run stuck in its final write can still
be stopped at once (temporary files are removed on the way out; the partial file
and its checkpoint are what is left, as after a ``kill -9``), and should that
exception be swallowed (Python prints "Exception ignored" when it lands in a
garbage-collection callback) a third signal acts as it would have without the flag.

The compiled helpers read the monotonic clock (:func:`monotonic`,
``clock_gettime(CLOCK_MONOTONIC)``, the clock of :func:`time.monotonic`) and the
pipe (:func:`read_into`, ``read(2)``) through LLVM declarations of the C functions
by name, which Numba caches like any other kernel; with ``NUMBA_DISABLE_JIT=1`` the
same names are plain Python.
"""

from __future__ import annotations

import contextlib
import os
import signal
import threading
import time
from types import FrameType

import numpy as np

from varbeam.jit import interpreted, kernel

__all__ = [
    "POLL_INTERVAL",
    "InterruptFlag",
    "clock",
    "monotonic",
    "new_watch",
    "read_into",
    "signal_arrived",
]

#: Seconds between two reads of the wakeup pipe in the compiled loop: a read is a
#: system call (about 1 us), the clock costs a few tens of ns.
POLL_INTERVAL = 1e-3
#: The signals that set the flag.
SIGNALS = (signal.SIGINT, signal.SIGTERM)

# slots of a watch array (new_watch): the wakeup pipe's read end (-1: none), the
# monotonic time (s) after which a compiled call returns at its next accepted step,
# the time of the last read of the pipe, the time of the last look (s)
W_FD, W_DEADLINE, W_POLLED, W_NOW = range(4)
_CLOCK_MONOTONIC = int(getattr(time, "CLOCK_MONOTONIC", 1))


def clock() -> float:
    """The clock of :func:`monotonic` and of the watch's deadline, from Python (s)."""
    return time.clock_gettime(_CLOCK_MONOTONIC)


if interpreted():
    monotonic = clock

    def read_into(fd: int, buffer: np.ndarray) -> int:
        """Read at most ``buffer.size`` bytes of ``fd`` into ``buffer``; -1 if none."""
        try:
            data = os.read(fd, buffer.size)
        except OSError:
            return -1
        buffer[: len(data)] = np.frombuffer(data, dtype=np.uint8)
        return len(data)

else:
    from llvmlite import ir
    from numba import types
    from numba.core import cgutils
    from numba.extending import intrinsic

    @intrinsic
    def _clock(typingctx):
        def codegen(context, builder, signature, args):
            i64 = ir.IntType(64)
            timespec = cgutils.alloca_once(builder, ir.ArrayType(i64, 2))
            fn = cgutils.get_or_insert_function(
                builder.module,
                ir.FunctionType(ir.IntType(32), [ir.IntType(32), i64.as_pointer()]),
                "clock_gettime",
            )
            fields = builder.bitcast(timespec, i64.as_pointer())
            builder.call(fn, [ir.Constant(ir.IntType(32), _CLOCK_MONOTONIC), fields])
            seconds = builder.sitofp(builder.load(fields), ir.DoubleType())
            nanoseconds = builder.load(builder.gep(fields, [ir.Constant(ir.IntType(32), 1)]))
            fraction = builder.fmul(
                builder.sitofp(nanoseconds, ir.DoubleType()), ir.Constant(ir.DoubleType(), 1e-9)
            )
            return builder.fadd(seconds, fraction)

        return types.float64(), codegen

    @intrinsic
    def _read(typingctx, fd, buffer):
        def codegen(context, builder, signature, args):
            i8p = ir.IntType(8).as_pointer()
            array = cgutils.create_struct_proxy(signature.args[1])(context, builder, value=args[1])
            fn = cgutils.get_or_insert_function(
                builder.module,
                ir.FunctionType(ir.IntType(64), [ir.IntType(32), i8p, ir.IntType(64)]),
                "read",
            )
            descriptor = builder.trunc(args[0], ir.IntType(32))
            return builder.call(fn, [descriptor, builder.bitcast(array.data, i8p), array.nitems])

        return types.int64(types.int64, buffer), codegen

    @kernel(inline=True)
    def monotonic() -> float:
        """The monotonic clock (s), as :func:`time.monotonic`."""
        return _clock()

    @kernel(inline=True)
    def read_into(fd: int, buffer: np.ndarray) -> int:
        """Read at most ``buffer.size`` bytes of ``fd`` into ``buffer``; -1 if none."""
        return _read(fd, buffer)


@kernel(inline=True)
def signal_arrived(watch: np.ndarray, inbox: np.ndarray) -> bool:
    """Whether a signal arrived since the last look (compiled).

    Each look reads the clock into ``watch[W_NOW]`` (the time a deadline is checked
    against, without a second reading); at most every :data:`POLL_INTERVAL` s it
    also reads the wakeup pipe of ``watch`` into ``inbox``.
    """
    now = monotonic()
    watch[W_NOW] = now
    fd = watch[W_FD]
    if fd < 0.0 or now - watch[W_POLLED] < POLL_INTERVAL:
        return False
    watch[W_POLLED] = now
    return read_into(int(fd), inbox) > 0


def new_watch() -> tuple[np.ndarray, np.ndarray]:
    """A watch array (no pipe, no deadline) and its inbox for the compiled loop."""
    watch = np.array([-1.0, np.inf, -np.inf, -np.inf])
    return watch, np.zeros(64, dtype=np.uint8)


class InterruptFlag(contextlib.AbstractContextManager):
    """SIGINT and SIGTERM set this flag while it is active (see the module docstring).

    Outside the main thread (where no handler can be installed) it is inert: it is
    never set and has no pipe.

    Attributes
    ----------
    signum : int or None
        The first SIGINT or SIGTERM received while active.
    fd : int
        The read end of the wakeup pipe, -1 when there is none.
    """

    def __init__(self) -> None:
        self.signum: int | None = None
        self.fd = -1
        self._write_fd = -1
        self._old_handlers: dict[int, object] = {}
        self._old_wakeup: int | None = None
        self._active = False

    @property
    def active(self) -> bool:
        """True while its handlers are installed (inside the block, in the main thread)."""
        return self._active

    @property
    def is_set(self) -> bool:
        """True once SIGINT or SIGTERM arrived."""
        return self.signum is not None

    @property
    def name(self) -> str:
        """``SIGINT``, ``SIGTERM`` (the signal received), or ``""``."""
        return signal.Signals(self.signum).name if self.signum is not None else ""

    def __enter__(self) -> InterruptFlag:
        if threading.current_thread() is not threading.main_thread():
            return self
        for signum in SIGNALS:
            self._old_handlers[signum] = signal.signal(signum, self._handler)
        self._active = True
        try:
            read_fd, write_fd = os.pipe()
            os.set_blocking(read_fd, False)
            os.set_blocking(write_fd, False)
        except OSError:  # no pipe: the flag is still checked between chunks
            return self
        try:
            self._old_wakeup = signal.set_wakeup_fd(write_fd, warn_on_full_buffer=False)
        except (ValueError, OSError):
            os.close(read_fd)
            os.close(write_fd)
            return self
        self.fd, self._write_fd = read_fd, write_fd
        return self

    def __exit__(self, *exc_info) -> None:
        self._restore()

    def _restore(self) -> None:
        """Put back the handlers and the wakeup descriptor found on entry."""
        if not self._active:
            return
        self._active = False
        if self._old_wakeup is not None:
            signal.set_wakeup_fd(self._old_wakeup)
            self._old_wakeup = None
        for signum, handler in self._old_handlers.items():
            # None: a handler installed outside Python, which cannot be put back
            signal.signal(signum, signal.SIG_DFL if handler is None else handler)  # type: ignore[arg-type]
        for fd in (self.fd, self._write_fd):
            if fd >= 0:
                os.close(fd)
        self.fd = self._write_fd = -1

    def _handler(self, signum: int, frame: FrameType | None) -> None:
        if self.signum is None:
            self.signum = signum
            return
        # a second one: stop at once (``finally`` blocks still remove temporary
        # files); a third finds the handlers that were there before
        self._restore()
        raise KeyboardInterrupt
