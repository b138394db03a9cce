"""Where a file is written: the one atomic writer, and what a destination path names.

Every file varbeam writes (result files and their partial files, CSV tables,
figures, animations, a study's NetCDF copy) goes through :func:`atomic_write`: the
file is written to a temporary file beside its destination and renamed into place,
so that no half-written file ever has the final name. A rename replaces whatever
the name pointed to, so the destination is first resolved and checked:

* a symbolic link is followed to its final target, which receives the file (the
  link stays a link);
* a directory, a FIFO (named pipe), a socket or a device node is refused: renaming
  over it would destroy it (a FIFO or ``/dev/full`` turned into an HDF5 file).

:func:`special_kind` answers what a path names without opening it (opening a FIFO
blocks), so that the command line refuses such a destination before a run.
"""

from __future__ import annotations

import errno
import os
import stat
import tempfile
from collections.abc import Callable
from pathlib import Path

__all__ = ["atomic_write", "refuse_special", "special_kind", "write_target"]

#: What each kind of file that is not a regular file is called in messages.
_KINDS = (
    (stat.S_ISDIR, "a directory"),
    (stat.S_ISFIFO, "a FIFO (named pipe)"),
    (stat.S_ISSOCK, "a socket"),
    (stat.S_ISCHR, "a character device"),
    (stat.S_ISBLK, "a block device"),
)


def write_target(path: str | Path) -> Path:
    """The file that writing ``path`` replaces: a symbolic link's final target.

    Parameters
    ----------
    path : str or Path
        A destination as the user gave it.

    Returns
    -------
    Path
        ``path`` itself unless it is a symbolic link; for a link, the path it
        resolves to (through every link on the way, relative links taken from the
        link's own directory), which need not exist yet.
    """
    path = Path(path)
    if not path.is_symlink():
        return path
    return Path(os.path.realpath(path))


def special_kind(path: str | Path) -> str | None:
    """What ``path`` names if writing a file there would destroy it, else None.

    The path is not opened (a FIFO would block), only looked up, following links.

    Parameters
    ----------
    path : str or Path
        A destination.

    Returns
    -------
    str or None
        ``"a directory"``, ``"a FIFO (named pipe)"``, ``"a socket"``,
        ``"a character device"``, ``"a block device"``, ``"a loop of symbolic
        links"`` or ``"not a regular file"``; None for a regular file, a name that
        does not exist yet (or a link to one), and a path that cannot be looked up
        (the directory checks report those).
    """
    try:
        mode = os.stat(path).st_mode
    except OSError as exc:
        return "a loop of symbolic links" if exc.errno == errno.ELOOP else None
    if stat.S_ISREG(mode):
        return None
    for test, kind in _KINDS:
        if test(mode):
            return kind
    return "not a regular file"


def refuse_special(path: str | Path) -> Path:
    """The file writing ``path`` replaces (:func:`write_target`), unless that would
    destroy something that is not a regular file.

    Parameters
    ----------
    path : str or Path
        A destination.

    Returns
    -------
    Path
        The target (``path`` itself unless it is a symbolic link).

    Raises
    ------
    OSError
        ``cannot write '<path>': it is a FIFO (named pipe), not a regular file`` and
        the like (:func:`special_kind`), naming the link too for a link's target.
    """
    path = Path(path)
    target = write_target(path)
    kind = special_kind(target)
    if kind is not None:
        via = f" (the target of the link '{path}')" if target != path else ""
        raise OSError(f"cannot write '{target}'{via}: it is {kind}, not a regular file")
    return target


def atomic_write(path: str | Path, write: Callable[[Path], object]) -> Path:
    """Write ``path`` through a temporary file beside its target, renamed into place.

    Parameters
    ----------
    path : str or Path
        The destination. A symbolic link is followed (:func:`write_target`): its
        target receives the file and the link stays. A file that is replaced keeps
        its permissions; a new one gets the usual ``0o666`` less the umask.
    write : callable
        Called with the temporary file's path; writes the whole file there.

    Returns
    -------
    Path
        ``path`` as given.

    Raises
    ------
    OSError
        ``cannot write '<path>': <why>``, naming the user's path, not the
        temporary file: also for a destination that is a directory, a FIFO, a
        socket or a device (:func:`special_kind`), which is left as it was.
    """
    path = Path(path)
    target = refuse_special(path)
    tmp: Path | None = None
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        try:
            mode = stat.S_IMODE(os.stat(target).st_mode)
        except FileNotFoundError:
            umask = os.umask(0)
            os.umask(umask)
            mode = 0o666 & ~umask
        fd, tmp_name = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=target.parent)
        os.close(fd)
        tmp = Path(tmp_name)
        write(tmp)
        os.chmod(tmp, mode)  # mkstemp creates 0600
        os.replace(tmp, target)
    except OSError as exc:
        reason = exc.strerror or str(exc)
        if tmp is not None:
            reason = reason.replace(str(tmp), str(path))
        cls = type(exc) if type(exc).__module__ == "builtins" else OSError
        raise cls(f"cannot write '{path}': {reason}") from None
    finally:
        if tmp is not None and tmp.exists():
            tmp.unlink()
    return path
