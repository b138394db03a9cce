"""The one atomic writer follows symbolic links and never destroys what is not a file
(issue 23, item 2).

Writing by rename replaces whatever the name pointed to: ``-o link.nc`` replaced the
link, ``-o fifo.nc`` the FIFO, and as root ``-o /dev/full`` turned the device node
into an HDF5 file. The device nodes here are made in a temporary directory (never
``/dev``) where the test may (root, or CAP_MKNOD), and skipped elsewhere; the node
made is the null device's (1, 3), harmless even if it were written to.
"""

import os
import re
import socket
import stat
from pathlib import Path

import pytest

from varbeam.results.files import atomic_write, special_kind, write_target


def write_text(text: str):
    return lambda tmp: Path(tmp).write_text(text)


def make_special(kind: str, path: Path) -> object:
    """Make a FIFO, a device node, a socket or a directory at ``path``; what keeps it."""
    if kind == "fifo":
        os.mkfifo(path)
    elif kind == "device":
        try:
            os.mknod(path, 0o600 | stat.S_IFCHR, os.makedev(1, 3))
        except (PermissionError, OSError) as exc:
            pytest.skip(f"cannot make a device node here: {exc}")
    elif kind == "socket":
        sock = socket.socket(socket.AF_UNIX)
        here = os.getcwd()
        os.chdir(path.parent)  # a relative name: a socket's path is limited to 107 bytes
        try:
            sock.bind(path.name)
        finally:
            os.chdir(here)
        return sock
    elif kind == "directory":
        path.mkdir()
    else:
        raise ValueError(kind)
    return None


#: Each special kind: its name in messages and the test of its mode.
KINDS = {
    "fifo": ("a FIFO (named pipe)", stat.S_ISFIFO),
    "device": ("a character device", stat.S_ISCHR),
    "socket": ("a socket", stat.S_ISSOCK),
    "directory": ("a directory", stat.S_ISDIR),
}


@pytest.mark.parametrize("kind", list(KINDS))
def test_a_special_file_is_refused_and_left_as_it_was(kind, tmp_path):
    path = tmp_path / "dest.nc"
    keep = make_special(kind, path)
    name, is_kind = KINDS[kind]
    assert special_kind(path) == name
    refused = re.escape(f"cannot write '{path}': it is {name}, not a regular")
    with pytest.raises(OSError, match=refused):
        atomic_write(path, write_text("result"))
    assert is_kind(os.lstat(path).st_mode)  # still what it was
    assert [p.name for p in tmp_path.iterdir()] == ["dest.nc"]  # no temporary file left
    del keep


@pytest.mark.parametrize("kind", ["fifo", "device"])
def test_a_link_to_a_special_file_is_refused_through_the_link(kind, tmp_path):
    target = tmp_path / "special"
    make_special(kind, target)
    link = tmp_path / "link.nc"
    link.symlink_to("special")
    name, is_kind = KINDS[kind]
    with pytest.raises(OSError, match=re.escape(f"the target of the link '{link}'): it is {name}")):
        atomic_write(link, write_text("result"))
    assert link.is_symlink() and is_kind(os.stat(target).st_mode)


def test_a_link_is_followed_and_stays_a_link(tmp_path):
    """Relative links through a chain, into another directory: the final target
    receives the file, keeps its permissions, and the links stay links."""
    (tmp_path / "data").mkdir()
    target = tmp_path / "data" / "real.nc"
    target.write_text("old")
    target.chmod(0o640)
    (tmp_path / "middle.nc").symlink_to("data/real.nc")
    link = tmp_path / "link.nc"
    link.symlink_to("middle.nc")
    assert write_target(link) == target.resolve()
    assert atomic_write(link, write_text("new")) == link
    assert link.is_symlink() and (tmp_path / "middle.nc").is_symlink()
    assert target.read_text() == "new" and stat.S_IMODE(target.stat().st_mode) == 0o640
    assert sorted(p.name for p in (tmp_path / "data").iterdir()) == ["real.nc"]


def test_a_dangling_link_creates_its_target(tmp_path):
    link = tmp_path / "link.csv"
    link.symlink_to("out/table.csv")
    atomic_write(link, write_text("a,b\n"))
    assert link.is_symlink() and (tmp_path / "out" / "table.csv").read_text() == "a,b\n"


def test_a_loop_of_links_is_refused(tmp_path):
    a, b = tmp_path / "a.nc", tmp_path / "b.nc"
    a.symlink_to("b.nc")
    b.symlink_to("a.nc")
    assert special_kind(a) == "a loop of symbolic links"
    with pytest.raises(OSError, match="a loop of symbolic links"):
        atomic_write(a, write_text("x"))
    assert a.is_symlink() and b.is_symlink()


def test_a_regular_file_and_a_new_name_are_written():
    """The plain cases keep working (a new file gets 0o666 less the umask)."""
    import tempfile

    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "new.csv"
        assert special_kind(path) is None
        atomic_write(path, write_text("1"))
        umask = os.umask(0)
        os.umask(umask)
        assert path.read_text() == "1" and stat.S_IMODE(path.stat().st_mode) == 0o666 & ~umask
        atomic_write(path, write_text("2"))
        assert path.read_text() == "2"
