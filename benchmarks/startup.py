"""Case ``startup``: whole-process wall time of the command line, and what a run costs
outside its time loop.

``varbeam run spaghetti`` and ``varbeam run spaghetti --plot DIR``, with warm
caches (one untimed run first), median of several runs, ``time.perf_counter``
around ``subprocess.run`` (target < 3 s). Always reported: the import time of
``varbeam.presentation.cli`` (``python -X importtime``) and a phase breakdown of the
same work in one fresh process. When a command is above the target, the imports of that run
(``python -X importtime -m varbeam run ...``) are listed by cumulative time.

**Overhead** (issue 22): ``varbeam run`` on ``spaghetti`` and on the 80-element, 20 s
extension case (``spaghetti`` with ``mesh.elements = 80``, ``solver.t_end = 20``, from
a temporary TOML), in this tree and in the baseline commit (``VARBEAM_STARTUP_BASELINE``,
default ``d3ed9a5``, the tree before issue 22; empty: this tree only),
checked out into a temporary git worktree; runs alternate between the trees after one
untimed run each (which fills the baseline's Numba cache). Each process is
``varbeam.presentation.cli.main`` behind a wrapper that only times and counts (:data:`_WRAPPER`):
per run the process wall time, the time loop (``integration_wall_time_s``), the
overhead (their difference), the building of the result (``build_result``, its wall
time and its ratio to the time loop), the calls of ``system_frequencies`` and the
dense eigensolutions (``numpy.linalg.eigvalsh``/``eigh``, ``scipy.linalg.eigh``).
Targets: overhead at most 1.5 s on the 80-element case and 1.0 s on ``spaghetti``;
the result at most 20 % of the time loop on both.
"""

from __future__ import annotations

import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from benchmarks.common import REPO, Context, fmt_s, log, print_table

CASE = "startup"
TARGET_S = 3.0
#: The tree the overhead is compared with (empty: this tree only).
BASELINE = os.environ.get("VARBEAM_STARTUP_BASELINE", "d3ed9a5")
#: Overhead targets (s): process wall time minus the time loop.
OVERHEAD_TARGETS_S = {"spaghetti": 1.0, "spaghetti n=80, 20 s": 1.5}
#: Building the result, at most this fraction of the time loop.
RESULT_TARGET = 0.20

# `varbeam run ARGS` as `python -m varbeam` runs it, with build_result timed and the
# frequency computations counted; one JSON line on stderr at exit. It patches functions
# by name, so that it measures the baseline tree (which has no timing attribute for the
# result) and this one alike.
_WRAPPER = r"""
import atexit, json, sys, time
import numpy.linalg
import scipy.linalg
import varbeam
try:  # the layered tree
    import varbeam.assembly.modes as modes
    import varbeam.run.simulation as simulation
    from varbeam.presentation.cli import main
except ImportError:  # a baseline from before the layers
    import varbeam.formulation.modes as modes
    import varbeam.simulation as simulation
    from varbeam.cli import main

stats = {"build_result_s": 0.0, "build_result_calls": 0, "system_frequencies": 0,
         "eigensolutions": 0, "integration_s": None, "result_attr_s": None}

def counted(owner, name, key, callers=None):
    original = getattr(owner, name)
    def call(*args, **kwargs):
        if callers is None or sys._getframe(1).f_code.co_filename.endswith(callers):
            stats[key] += 1
        return original(*args, **kwargs)
    setattr(owner, name, call)
    return original, call

# the linearisations' own (Gauss-Legendre points call eigvalsh too)
own = (
    "varbeam/formulation/modes.py",
    "varbeam/modal_analysis.py",
    "varbeam/assembly/modes.py",
    "varbeam/studies/modal_analysis.py",
)
for owner, name in ((numpy.linalg, "eigvalsh"), (numpy.linalg, "eigh"), (scipy.linalg, "eigh")):
    counted(owner, name, "eigensolutions", own)
original, call = counted(modes, "system_frequencies", "system_frequencies")
for module in list(sys.modules.values()):  # the modules that imported it by name
    if getattr(module, "system_frequencies", None) is original:
        module.system_frequencies = call

build = simulation.build_result
def timed_build(*args, **kwargs):
    start = time.perf_counter()
    result = build(*args, **kwargs)
    stats["build_result_s"] += time.perf_counter() - start
    stats["build_result_calls"] += 1
    stats["integration_s"] = float(result.dataset.attrs["integration_wall_time_s"])
    stats["result_attr_s"] = result.dataset.attrs.get("result_wall_time_s")
    return result
simulation.build_result = timed_build

atexit.register(lambda: print("STARTUP " + json.dumps(stats), file=sys.stderr, flush=True))
sys.argv = ["varbeam", *sys.argv[1:]]
main()
"""

_PHASES = """
import json, sys, time
clock = time.perf_counter
out = {}
t = clock(); import varbeam.presentation.cli
out["import varbeam.presentation.cli (typer, rich)"] = clock() - t
t = clock()
from varbeam.scenario import load_scenario
from varbeam.run.simulation import simulate
out["import varbeam.run.simulation (numpy, scipy, numba, xarray, pydantic)"] = clock() - t
t = clock(); sc = load_scenario("spaghetti"); out["load scenario"] = clock() - t
t = clock()
from numba.core.registry import cpu_target
cpu_target.typing_context.refresh()
cpu_target.target_context.refresh()
out["numba's own lazy imports at the first compiled call (registries)"] = clock() - t
t = clock()
from varbeam.integrate.generalized_alpha import warm_up
warm_up()
out["load varbeam's kernels from the Numba cache (warm_up)"] = clock() - t
t = clock(); result = simulate(sc); out["simulate (time loop + results)"] = clock() - t
out["  of which the time loop"] = float(result.dataset.attrs["integration_wall_time_s"])
if len(sys.argv) > 1:
    t = clock()
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.figure, matplotlib.backends.backend_agg
    from varbeam.presentation.cli.output import rigid_counterpart_of
    from varbeam.presentation.plotting import write_figures
    out["import matplotlib (figure, Agg) and varbeam.presentation.plotting"] = clock() - t
    # as run --plot: the rigid counterpart is run for its figure, then the figures drawn
    t = clock()
    write_figures(result, sys.argv[1], "spaghetti", rigid=rigid_counterpart_of(result))
    out["write figures"] = clock() - t
print(json.dumps(out))
"""


def varbeam_command() -> list[str]:
    """The installed ``varbeam`` console script (or ``python -m varbeam``)."""
    script = Path(sys.executable).with_name("varbeam")
    return [str(script)] if script.exists() else [sys.executable, "-m", "varbeam"]


def time_command(cmd: list[str], runs: int) -> tuple[float, list[float]]:
    """Median wall time (s) of ``runs`` executions after one untimed run."""
    walls = []
    for k in range(runs + 1):
        start = time.perf_counter()
        subprocess.run(cmd, cwd=REPO, capture_output=True, check=True)
        if k > 0:
            walls.append(time.perf_counter() - start)
    return statistics.median(walls), walls


def import_times(args: list[str]) -> list[tuple[int, str, float]]:
    """``python -X importtime ARGS``: (depth, module, cumulative s) of every import."""
    out = subprocess.run(
        [sys.executable, "-X", "importtime", *args],
        cwd=REPO,
        capture_output=True,
        text=True,
        check=True,
    )
    entries = []
    for line in out.stderr.splitlines():
        parts = line.split("|")
        if not line.startswith("import time:") or len(parts) != 3 or "cumulative" in line:
            continue
        name = parts[2]
        depth = (len(name) - len(name.lstrip()) - 1) // 2
        entries.append((depth, name.strip(), int(parts[1]) * 1e-6))
    return entries


def top_imports(entries: list[tuple[int, str, float]], count: int = 16) -> list[tuple[str, float]]:
    """The heaviest imports by cumulative time: what the command imports itself (depth 0,
    including its lazy imports) and every root package at its first import."""
    seen: dict[str, float] = {}
    for depth, name, cum in entries:
        if (depth == 0 or "." not in name) and name not in seen:
            seen[name] = cum
    return sorted(seen.items(), key=lambda kv: -kv[1])[:count]


def run(ctx: Context) -> None:
    """Time the two commands, report the phase breakdown, profile imports if slow."""
    runs = 3 if ctx.quick else 5
    base = varbeam_command()
    rows = []
    slow: list[list[str]] = []
    with tempfile.TemporaryDirectory(prefix="varbeam-bench-plot-") as tmp:
        for label, extra in (("run spaghetti", []), ("run spaghetti --plot DIR", ["--plot", tmp])):
            cmd = [*base, "run", "spaghetti", *extra]
            log(f"startup: {' '.join(cmd)} ({runs} runs after one untimed run)")
            median, walls = time_command(cmd, runs)
            ctx.add(
                CASE,
                "spaghetti",
                "full",
                5,
                median,
                5000,
                None,
                command=label,
                wall_runs_s=walls,
                runs=runs,
            )
            ctx.target(f"startup: varbeam {label}", median, TARGET_S, "s", "<")
            rows.append((f"varbeam {label}", fmt_s(median), ", ".join(f"{w:.2f}" for w in walls)))
            if median >= TARGET_S:
                slow.append(["-m", "varbeam", "run", "spaghetti", *extra])
        cli_imports = import_times(["-c", "import varbeam.presentation.cli"])
        cli_total = sum(c for d, _n, c in cli_imports if d == 0)
        rows.append(
            ("python -X importtime -c 'import varbeam.presentation.cli'", fmt_s(cli_total), "-")
        )
        ctx.add(
            CASE, None, None, None, cli_total, None, None, command="import varbeam.presentation.cli"
        )
        print_table(
            f"startup: whole process, warm caches, median of {runs} ({' '.join(base)})",
            ("command", "median", "runs [s]"),
            rows,
        )
        out = subprocess.run(
            [sys.executable, "-c", _PHASES, tmp],
            cwd=REPO,
            capture_output=True,
            text=True,
            check=True,
        )
        phases = json.loads(out.stdout.strip().splitlines()[-1])
        ctx.add(CASE, "spaghetti", "full", 5, None, None, None, part="phases", phases=phases)
        print_table(
            "startup: phases of the same work in one fresh process (run --plot)",
            ("phase", "wall"),
            [(k, fmt_s(v)) for k, v in phases.items()],
        )
        for args in slow:
            log(f"startup: import profile of {' '.join(args)}")
            entries = import_times(args)
            total = sum(c for d, _n, c in entries if d == 0)
            top = top_imports(entries)
            ctx.add(
                CASE,
                "spaghetti",
                "full",
                5,
                None,
                None,
                None,
                part="import-profile",
                command=" ".join(args),
                import_total_s=total,
                top_imports=top,
            )
            print_table(
                f"startup: imports of `python {' '.join(args)}` (total {fmt_s(total)}): "
                "first import of each root package, cumulative",
                ("module", "cumulative"),
                [(name, fmt_s(cum)) for name, cum in top],
            )
    _overhead(ctx)


def _extension_case(directory: Path) -> Path:
    """The 80-element, 20 s extension case as a TOML file in ``directory``."""
    from varbeam.scenario import load_scenario, modified

    scenario = modified(
        load_scenario("spaghetti"),
        {"name": "spaghetti-80", "mesh.elements": 80, "solver.t_end": 20.0},
    )
    path = directory / "spaghetti-80.toml"
    path.write_text(scenario.to_toml(), encoding="utf-8")
    return path


def _timed_run(src: Path, target: str) -> dict:
    """One ``varbeam run TARGET`` of the tree ``src`` through :data:`_WRAPPER`: its wall
    and CPU time (s) and the wrapper's measurements."""
    env = {**os.environ, "PYTHONPATH": str(src)}
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    done = subprocess.run(
        [sys.executable, "-c", _WRAPPER, "run", target],
        env=env,
        cwd=tempfile.gettempdir(),
        capture_output=True,
        text=True,
    )
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    # 0: complete; 1: incomplete (the 80-element linear-strain run leaves the model's
    # range at 19.15 s and keeps its results)
    if done.returncode not in (0, 1):
        raise RuntimeError(f"varbeam run {target} failed ({done.returncode}):\n{done.stderr}")
    line = next(x for x in done.stderr.splitlines() if x.startswith("STARTUP "))
    out = json.loads(line.removeprefix("STARTUP "))
    out["wall_s"] = wall
    out["cpu_s"] = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    out["overhead_s"] = wall - out["integration_s"]
    return out


def _worktree(ref: str, directory: Path) -> Path:
    subprocess.run(
        ["git", "-C", str(REPO), "worktree", "add", "--detach", str(directory), ref],
        check=True,
        capture_output=True,
    )
    return directory


def _overhead(ctx: Context) -> None:
    """Process overhead and result building, before and after, in one run (see the
    module docstring)."""
    runs = 3 if ctx.quick else 5
    with tempfile.TemporaryDirectory(prefix="varbeam-startup-") as tmp:
        tmp_path = Path(tmp)
        targets = {"spaghetti": "spaghetti", "spaghetti n=80, 20 s": str(_extension_case(tmp_path))}
        trees = {"after": REPO / "src"}
        made = None
        try:
            if BASELINE:
                made = _worktree(BASELINE, tmp_path / "baseline")
                trees = {"before": made / "src", **trees}
            found: dict[tuple[str, str], list[dict]] = {}
            for case, target in targets.items():
                for side, src in trees.items():
                    log(f"startup: {side}, {case}: untimed run (fills the Numba cache)")
                    _timed_run(src, target)
                for k in range(runs):
                    order = list(trees) if k % 2 == 0 else list(reversed(trees))
                    for side in order:
                        log(f"startup: {side}, {case}: run {k + 1} of {runs}")
                        found.setdefault((case, side), []).append(_timed_run(trees[side], target))
        finally:
            if made is not None:
                subprocess.run(
                    ["git", "-C", str(REPO), "worktree", "remove", "--force", str(made)],
                    capture_output=True,
                )
    rows = []
    for (case, side), measured in found.items():
        med = {
            key: statistics.median(float(m[key]) for m in measured)
            for key in ("wall_s", "cpu_s", "integration_s", "overhead_s", "build_result_s")
        }
        ratio = statistics.median(m["build_result_s"] / m["integration_s"] for m in measured)
        calls = sorted({m["system_frequencies"] for m in measured})
        eig = sorted({m["eigensolutions"] for m in measured})
        rows.append(
            (
                case,
                side,
                fmt_s(med["wall_s"]),
                fmt_s(med["cpu_s"]),
                fmt_s(med["integration_s"]),
                fmt_s(med["overhead_s"]),
                fmt_s(med["build_result_s"]),
                f"{100.0 * ratio:.0f} %",
                "/".join(map(str, calls)),
                "/".join(map(str, eig)),
            )
        )
        ctx.add(
            CASE,
            case,
            "full",
            80 if "80" in case else 5,
            med["wall_s"],
            None,
            part="overhead",
            tree=side,
            ref=BASELINE if side == "before" else "HEAD",
            runs=measured,
            **{f"median_{k}": v for k, v in med.items()},
            result_ratio=ratio,
        )
        if side == "after":
            ctx.target(
                f"startup: overhead of varbeam run, {case}",
                med["overhead_s"],
                OVERHEAD_TARGETS_S[case],
                "s",
            )
            ctx.target(
                f"startup: result building / time loop, {case}", ratio, RESULT_TARGET, "ratio"
            )
    print_table(
        f"startup: what varbeam run costs outside the time loop (median of {runs}, alternating "
        f"trees; before = {BASELINE or '-'})",
        (
            "case",
            "tree",
            "process wall",
            "process CPU",
            "time loop",
            "overhead",
            "result",
            "result / loop",
            "system_frequencies",
            "eigensolutions",
        ),
        rows,
    )
