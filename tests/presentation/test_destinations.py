"""Destinations that are not plain files are refused before the run, and links are
followed (issue 23, item 2).

Every option that writes (``run -o``, ``--csv``, ``--plot``, ``--animate``,
``plot -o``, ``animate -o``, ``compare --output-dir``, ``modes --csv`` and ``--plot``,
``sweep -o`` (the store), ``--netcdf`` and ``--plot``) refuses a FIFO, a device node,
a socket, and a directory where a file goes, in one line with exit status 2, before
anything runs, and leaves it as it was (``resume``: tests/presentation/test_cli.py).
A device node is made in a temporary directory where the test may (never in
``/dev``), and the test is skipped elsewhere.
"""

import os
import re
import stat

import pytest
from typer.testing import CliRunner

from tests.results.test_files import KINDS, make_special
from varbeam.presentation.cli import app

runner = CliRunner()


def invoke(*args):
    return runner.invoke(app, [str(a) for a in args])


#: (command line with DEST for the destination, whether DEST is a directory there)
OPTIONS = {
    "run -o": (["run", "spaghetti-cms", "-o", "DEST"], False),
    "run --csv": (["run", "spaghetti-cms", "--csv", "DEST"], False),
    "run --plot": (["run", "spaghetti-cms", "--plot", "DEST"], True),
    "run --animate": (["run", "spaghetti-cms", "--animate", "DEST"], False),
    "plot -o": (["plot", "RUN.nc", "-o", "DEST"], True),
    "animate -o": (["animate", "RUN.nc", "-o", "DEST"], False),
    "compare --output-dir": (["compare", "spaghetti-cms", "--output-dir", "DEST"], True),
    "modes --csv": (["modes", "spaghetti-cms", "--csv", "DEST"], False),
    "modes --plot": (["modes", "spaghetti-cms", "--plot", "DEST"], True),
    "sweep -o": (["sweep", "reverse-spaghetti-map", "-o", "DEST", "--dry-run"], True),
    "sweep --netcdf": (["sweep", "reverse-spaghetti-map", "--netcdf", "DEST", "--dry-run"], False),
    "sweep --plot": (["sweep", "reverse-spaghetti-map", "--plot", "DEST", "--dry-run"], True),
}


def destination(option: str) -> str:
    """A name whose suffix each option accepts (the kind of file is what is refused)."""
    return {"run --animate": "dest.gif", "animate -o": "dest.gif"}.get(option, "dest.nc")


#: Every option with every kind it must refuse (a directory is what some want).
CASES = [
    (option, kind)
    for option, (_, is_directory) in OPTIONS.items()
    for kind in KINDS
    if not (kind == "directory" and is_directory)
]


@pytest.mark.parametrize("option, kind", CASES)
def test_special_destinations_are_refused_before_anything_runs(option, kind, tmp_path, monkeypatch):
    args, _ = OPTIONS[option]
    monkeypatch.chdir(tmp_path)
    (tmp_path / "RUN.nc").write_text("never read: the destination is refused first")
    dest = tmp_path / destination(option)
    keep = make_special(kind, dest)
    name, is_kind = KINDS[kind]
    res = invoke(*[dest.name if a == "DEST" else a for a in args])
    assert res.exit_code == 2, res.output
    err = res.stderr.strip()
    assert err.count("\n") == 0 and err.startswith("error:"), err
    assert f"'{dest.name}'" in err and name in err, err
    assert "Traceback" not in res.output and "steps" not in res.output  # nothing ran
    assert is_kind(os.lstat(dest).st_mode), "the destination was replaced"
    # nothing else was written beside it (no store, no figure, no probe file)
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(["RUN.nc", dest.name])
    del keep


@pytest.mark.parametrize(
    "name, message",
    [
        ("run.txt", "'run.txt' ends in '.txt'; a result file (NetCDF) ends in .nc, .nc4, .h5"),
        ("run", "'run' has no suffix; a result file (NetCDF) ends in .nc, .nc4, .h5"),
        ("run.csv", "--output writes NetCDF, not CSV: give a file ending in .nc, .nc4, .h5 "),
        ("run.mp4", "not MP4: give a file ending in .nc, .nc4, .h5 (for MP4 use --animate"),
        ("run.nc.partial", "ends in '.partial'; a result file (NetCDF) ends in .nc, .nc4, .h5"),
    ],
)
def test_an_output_suffix_that_is_not_a_result_format_is_refused(
    name, message, tmp_path, monkeypatch
):
    monkeypatch.chdir(tmp_path)
    res = invoke("run", "spaghetti-cms", "-o", name)
    assert res.exit_code == 2, res.output
    assert message in res.stderr and res.stderr.strip().count("\n") == 0
    assert not (tmp_path / name).exists()


def test_the_netcdf_copy_of_a_study_needs_a_result_suffix(tmp_path):
    res = invoke("sweep", "reverse-spaghetti-map", "--netcdf", tmp_path / "map.txt", "--dry-run")
    assert res.exit_code == 2
    assert "--netcdf: " in res.stderr and "ends in .nc, .nc4, .h5" in res.stderr
    res = invoke("sweep", "reverse-spaghetti-map", "-o", tmp_path / "map.nc", "--dry-run")
    assert res.exit_code == 2 and "for a NetCDF file use --netcdf" in res.stderr


SHORT = """name = "short"
[beam]
length = 1.0
density = 2000.0
youngs_modulus = 2.0e8
radius = 0.03
[initial]
theta = -1.3
[mesh]
elements = 5
[solver]
t_end = 0.05
[output]
interval = 0.01
"""


def test_links_are_followed_for_the_result_the_table_the_figures(tmp_path):
    """``-o link.nc --csv link.csv --plot figs-link``: the targets receive the files,
    the links stay links, and ``wrote`` names both."""
    sc = tmp_path / "short.toml"
    sc.write_text(SHORT)
    data = tmp_path / "data"
    data.mkdir()
    for name in ("link.nc", "link.csv"):
        (tmp_path / name).symlink_to(f"data/{name.replace('link', 'real')}")
    (data / "figs").mkdir()
    (tmp_path / "figs-link").symlink_to("data/figs")
    res = invoke(
        "run", sc, "-o", tmp_path / "link.nc", "--csv", tmp_path / "link.csv",
        "--plot", tmp_path / "figs-link",
    )  # fmt: skip
    assert res.exit_code == 0, res.output
    for name in ("link.nc", "link.csv", "figs-link"):
        assert (tmp_path / name).is_symlink(), name
    assert sorted(p.name for p in data.iterdir()) == ["figs", "real.csv", "real.nc"]
    assert (data / "real.nc").stat().st_size > 0 and (data / "real.csv").stat().st_size > 0
    assert sorted(p.name for p in (data / "figs").iterdir()) == [
        "short_rigid.png",
        "short_shapes.png",
        "short_tip_x_theta.png",
    ]
    assert re.search(r"wrote .*link\.nc \(the link's target .*data/real\.nc\)", res.stderr)
    # the partial file of the run went beside the link and is gone
    assert not list(tmp_path.glob("*.partial")) and not list(data.glob("*.partial"))


def test_a_study_store_through_a_link_keeps_the_link(tmp_path):
    """The store's directory is the link's target; ``--overwrite`` replaces the target,
    not the link; a FIFO is neither a store nor a file to delete."""
    from tests.studies.sweep.test_spec import ISSUE_STUDY
    from varbeam.studies.sweep import parse_study, plan_study
    from varbeam.studies.sweep.spec import StudyError
    from varbeam.studies.sweep.store import StudyStore

    plan = plan_study(parse_study(ISSUE_STUDY))
    (tmp_path / "stores").mkdir()
    link = tmp_path / "map.zarr"
    link.symlink_to("stores/map.zarr")
    store = StudyStore.open(plan, link, 9)
    assert store.store == (tmp_path / "stores" / "map.zarr").resolve()
    assert link.is_symlink() and (tmp_path / "stores" / "map.zarr" / ".zmetadata").exists()
    StudyStore.open(plan, link, 9, overwrite=True)
    assert link.is_symlink() and (tmp_path / "stores" / "map.zarr").is_dir()
    fifo = tmp_path / "fifo.zarr"
    os.mkfifo(fifo)
    with pytest.raises(StudyError, match=re.escape("is a FIFO (named pipe), not a study store")):
        StudyStore.open(plan, fifo, 9, overwrite=True)
    assert stat.S_ISFIFO(os.lstat(fifo).st_mode)


def test_the_python_interface_refuses_a_fifo_before_the_run(tmp_path):
    """``varbeam.simulate(..., output=fifo)``: refused before a step is taken."""
    from tests.helpers import scenario
    from varbeam.run.simulation import simulate

    fifo = tmp_path / "run.nc"
    os.mkfifo(fifo)
    times: list[float] = []
    with pytest.raises(OSError, match=re.escape("it is a FIFO (named pipe), not a regular")):
        simulate(scenario("spaghetti-cms", solver={"t_end": 0.05}), times.append, output=fifo)
    assert not times and stat.S_ISFIFO(os.lstat(fifo).st_mode)
