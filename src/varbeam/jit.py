"""The one way varbeam compiles its kernels (Numba), and the guard against stale caches.

Every kernel of the package is written once, as plain Python on NumPy arrays, and
decorated with :func:`kernel`. Compiled, it runs in the time loop; with the
environment variable ``NUMBA_DISABLE_JIT=1`` the very same source runs as plain
Python (the readable reference, used by one test of the suite).

Options of every kernel:

* numpy error model: a division by zero gives inf/nan instead of raising inside the
  loop (the integrator reports non-finite states itself);
* no reference counting: Numba's runtime increments and decrements every array
  inside the NamedTuple arguments at each call, which made up half the cost of a
  Newton iteration of a small model. The kernels allocate nothing and keep no array
  beyond a call, so they do not need it (``_nrt`` is an internal, long-standing
  Numba option, hence the check);
* no C-function wrapper (kernels are not passed as first-class functions), and
  for the building blocks that only other kernels call (``internal=True``) no Python
  wrapper either: unboxing the large NamedTuple arguments is generated code that
  made up 1.4 s and more of a cold compilation;
* cached on disk.

Numba's on-disk cache is keyed on the file of each cached function only, while a
kernel embeds the kernels it calls. :data:`SOURCE_FINGERPRINT` hashes every kernel
source file; :func:`ensure_fresh` recompiles all kernels when the cached code was
built from other sources.
"""

from __future__ import annotations

import hashlib
import os
from collections.abc import Callable
from pathlib import Path

import numba
from numba.core.cpu import CPUTargetOptions

__all__ = ["KERNEL_OPTIONS", "SOURCE_FINGERPRINT", "ensure_fresh", "interpreted", "kernel"]

KERNEL_OPTIONS: dict[str, object] = {
    "cache": True,
    "error_model": "numpy",
    "no_cfunc_wrapper": True,
}
if hasattr(CPUTargetOptions, "_nrt"):
    KERNEL_OPTIONS["_nrt"] = False

_PACKAGE = Path(__file__).resolve().parent
# (model/profile_formulas.py: the closed-form profiles' formulas, compiled into them)
_KERNEL_SOURCES = sorted(
    [
        *(_PACKAGE / "formulation").rglob("*.py"),
        *(_PACKAGE / "integrate").rglob("*.py"),
        _PACKAGE / "model" / "profile_formulas.py",
    ]
)

#: Hash of every source file that holds kernels (frozen into the compiled code).
SOURCE_FINGERPRINT: int = int.from_bytes(
    hashlib.sha256(b"".join(p.read_bytes() for p in _KERNEL_SOURCES)).digest()[:7], "little"
)

_registry: list = []


def interpreted() -> bool:
    """True when the kernels run as plain Python (``NUMBA_DISABLE_JIT=1``)."""
    return bool(int(os.environ.get("NUMBA_DISABLE_JIT", "0") or 0))


def kernel(function: Callable | None = None, *, inline: bool = False, internal: bool = False):
    """Compile ``function`` with the package's kernel options (see the module docstring).

    ``inline=True`` inlines the kernel into its callers at Numba's IR level: building
    blocks of one large kernel compile faster that way than as separate functions.
    ``internal=True``: only other kernels call it (it cannot be called from Python
    when compiled).
    """

    def wrap(fn: Callable):
        options = dict(KERNEL_OPTIONS)
        if inline:
            options["inline"] = "always"
        if internal:
            options["no_cpython_wrapper"] = True
        dispatcher = numba.njit(**options)(fn)
        _registry.append(dispatcher)
        return dispatcher

    return wrap if function is None else wrap(function)


@kernel
def _built_against() -> int:
    """The fingerprint of the sources the cached kernels were compiled from."""
    return SOURCE_FINGERPRINT


_checked = False


def ensure_fresh() -> None:
    """Drop the on-disk cache of every kernel if it was built from other sources.

    Called before the first kernel runs (by every assembled system); it imports the
    kernel modules so that all of them are registered.
    """
    global _checked
    if _checked or interpreted():
        return
    from .formulation import system  # noqa: F401  (registers the formulation kernels)
    from .integrate import generalized_alpha  # noqa: F401  (and the integrator's)

    if _built_against() != SOURCE_FINGERPRINT:
        for dispatcher in _registry:
            cache = getattr(dispatcher, "_cache", None)
            if cache is not None and hasattr(cache, "flush"):
                cache.flush()
            if dispatcher.signatures:
                dispatcher.recompile()
    _checked = True
