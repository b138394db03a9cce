"""Case ``versus``: this tree against an earlier commit, measured in one run.

The earlier commit (``VARBEAM_BASELINE``, default: varbeam 0.1, the last commit
before the component restructuring) is checked out into a temporary git worktree,
and so is ``VARBEAM_CANDIDATE`` when given (default: this working tree).
Both trees are then timed by the same script in fresh subprocesses, alternating
old and new (so load on the machine hits both alike), with the trees selected by
``PYTHONPATH``:

* the time loop per step (median of 5 runs after a warm-up run): full model at
  n = 5 and n = 640, Craig-Bampton with 1 and 2 bending modes (spaghetti);
* ``varbeam run spaghetti`` as a whole process (warm Numba cache, median of 3);
* the cold compilation (``warm_up()`` with an empty ``NUMBA_CACHE_DIR``), once each;
* the model build (shape integrals and assembly) at n = 640 and n = 10,000 (new only:
  0.1 refused n > 1000), with its peak memory;
* what a restructuring must not change: each case's tip X at its end and its Newton
  iterations, old against new (also the stiffened pendulum and the extraction case).

``VARBEAM_BASELINE=d3ed9a5 python -m benchmarks --only versus`` measured the part
contract and the layers of issue 22 against the commit before them.

Targets (issue 9): no timing more than 10 % slower, cold compilation at most 30 %
longer, n = 10,000 built in under 1 s and 200 MB.
"""

from __future__ import annotations

import json
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

from benchmarks.common import REPO, Context, fmt_s, log, print_table

CASE = "versus"
BASELINE = os.environ.get("VARBEAM_BASELINE", "4e681de")
CANDIDATE = os.environ.get("VARBEAM_CANDIDATE")

TIMING = r"""
import json, statistics, sys
import tomli_w
from varbeam.scenario import load_scenario, parse_scenario
try:  # the layout of folders per layer (issue 22), or the one before it
    from varbeam.run.simulation import simulate
except ImportError:
    from varbeam.simulation import simulate

def variant(name, **sections):
    data = load_scenario(name).model_dump(mode="json", exclude_none=True)
    for key, values in sections.items():
        data.setdefault(key, {}).update(values)
    return parse_scenario(tomli_w.dumps(data), name)

cases = {
    "full n=5": variant("spaghetti"),
    "full n=640": variant("spaghetti", mesh={"elements": 640}, solver={"t_end": 0.3},
                          output={"snapshots": [0.0]}),
    "cms-1": variant("spaghetti-cms"),
    "cms-2": variant("spaghetti-cms", reduction={"bending_modes": 2}),
    "stiffened": variant("spaghetti", beam={"strain": "quadratic"}),
    "reverse full n=5": variant("reverse-spaghetti"),
    "reverse cms-1": variant("reverse-spaghetti-cms"),
}
out, answers = {}, {}
for name, sc in cases.items():
    simulate(sc)  # warm-up (kernels from the cache, first-call costs)
    runs = []
    for _ in range(5):
        ds = simulate(sc).dataset
        runs.append(ds.attrs["integration_wall_time_s"] / ds.attrs["steps"])
    out[name] = statistics.median(runs)
    # what a restructuring must not change: the tip X at the end and the Newton count
    answers[name] = {
        "tip_x_end_m": float(ds["tip_x"].values[-1]),
        "newton_iterations": int(ds.attrs["newton_iterations"]),
    }
print(json.dumps({"per_step": out, "answers": answers}))
"""

COMPILE = r"""
import json, time
t = time.perf_counter()
try:
    from varbeam.integrate.generalized_alpha import warm_up
except ImportError:
    from varbeam.integrate.compiled_alpha import warm_up
warm_up()
print(json.dumps({"compile_s": time.perf_counter() - t}))
"""

BUILD = r"""
import json, sys, time, tracemalloc
try:
    from varbeam.assembly.system import assemble
except ImportError:
    from varbeam.formulation.system import assemble
from varbeam.model import Beam, BeamModel, ConstantRate
n = int(sys.argv[1])
beam = Beam.circular(0.03, 2000.0, 2e8)
assemble(BeamModel(beam, ConstantRate(1.0, 0.1), elements=1))  # imports, kernel loading
tracemalloc.start()  # NumPy reports its allocations: the build's own memory
t = time.perf_counter()
system = assemble(BeamModel(beam, ConstantRate(1.0, 0.1), elements=n))
build = time.perf_counter() - t
peak = tracemalloc.get_traced_memory()[1] / 1e6
print(json.dumps({"build_s": build, "peak_mb": peak}))
"""


def _python(src: Path, code: str, *args: str, env: dict | None = None) -> dict:
    environment = {**os.environ, "PYTHONPATH": str(src), **(env or {})}
    done = subprocess.run(
        [sys.executable, "-c", code, *args],
        env=environment,
        capture_output=True,
        text=True,
        check=True,
        cwd=tempfile.gettempdir(),
    )
    return json.loads(done.stdout.strip().splitlines()[-1])


def _process_time(src: Path) -> float:
    import time

    environment = {**os.environ, "PYTHONPATH": str(src)}
    start = time.perf_counter()
    subprocess.run(
        [sys.executable, "-m", "varbeam", "run", "spaghetti"],
        env=environment,
        capture_output=True,
        check=True,
        cwd=tempfile.gettempdir(),
    )
    return time.perf_counter() - start


def run(ctx: Context) -> None:
    with tempfile.TemporaryDirectory(prefix="varbeam-versus-") as tmp:
        trees = {"old": Path(tmp) / "baseline", "new": Path(tmp) / "candidate"}
        refs = {"old": BASELINE, "new": CANDIDATE}
        made = []
        try:
            for side, ref in refs.items():
                if ref is None:
                    trees[side] = REPO
                    continue
                subprocess.run(
                    ["git", "-C", str(REPO), "worktree", "add", "--detach", str(trees[side]), ref],
                    check=True,
                    capture_output=True,
                )
                made.append(trees[side])
            _compare(ctx, {side: tree / "src" for side, tree in trees.items()})
        finally:
            for tree in made:
                subprocess.run(
                    ["git", "-C", str(REPO), "worktree", "remove", "--force", str(tree)],
                    capture_output=True,
                )


def _compare(ctx: Context, trees: dict[str, Path]) -> None:
    for tree in trees.values():  # fill both caches before anything is timed
        _python(tree, COMPILE)
    rounds = 1 if ctx.quick else 3
    per_step: dict[str, list[dict]] = {"old": [], "new": []}
    answers: dict[str, dict] = {}
    process: dict[str, list[float]] = {"old": [], "new": []}
    for k in range(rounds):
        for side in ("old", "new") if k % 2 == 0 else ("new", "old"):
            log(f"versus: round {k + 1}, {side}")
            measured = _python(trees[side], TIMING)
            per_step[side].append(measured["per_step"])
            answers[side] = measured["answers"]
            process[side].append(_process_time(trees[side]))
    cold: dict[str, float] = {}
    for side, tree in trees.items():
        with tempfile.TemporaryDirectory() as cache:
            log(f"versus: cold compilation, {side}")
            cold[side] = _python(tree, COMPILE, env={"NUMBA_CACHE_DIR": cache})["compile_s"]

    rows = []
    for name in per_step["new"][0]:
        old = statistics.median(r[name] for r in per_step["old"])
        new = statistics.median(r[name] for r in per_step["new"])
        rows.append(
            (
                f"time loop per step, {name}",
                f"{old * 1e6:.2f} us",
                f"{new * 1e6:.2f} us",
                f"{new / old:.3f}",
            )
        )
        ctx.add(CASE, "spaghetti", name, None, new, None, per_step_old_s=old, ratio=new / old)
        ctx.target(f"{CASE}: {name} per step, new / old", new / old, 1.10, "ratio")
    old, new = statistics.median(process["old"]), statistics.median(process["new"])
    rows.append(("varbeam run spaghetti (process)", fmt_s(old), fmt_s(new), f"{new / old:.3f}"))
    ctx.add(CASE, "spaghetti", "process", None, new, None, old_s=old, ratio=new / old)
    ctx.target(f"{CASE}: whole process, new / old", new / old, 1.10, "ratio")
    rows.append(
        (
            "cold compilation",
            fmt_s(cold["old"]),
            fmt_s(cold["new"]),
            f"{cold['new'] / cold['old']:.3f}",
        )
    )
    ctx.add(CASE, None, "compile", None, cold["new"], None, old_s=cold["old"])
    ctx.target(f"{CASE}: cold compilation, new / old", cold["new"] / cold["old"], 1.30, "ratio")
    for n in (640, 10000):
        built = _python(trees["new"], BUILD, str(n))
        old_build = _python(trees["old"], BUILD, str(n)) if n <= 1000 else None
        rows.append(
            (
                f"build n = {n} (peak memory of the build)",
                "-"
                if old_build is None
                else f"{fmt_s(old_build['build_s'])} ({old_build['peak_mb']:.0f} MB)",
                f"{fmt_s(built['build_s'])} ({built['peak_mb']:.0f} MB)",
                "-" if old_build is None else f"{built['build_s'] / old_build['build_s']:.3f}",
            )
        )
        ctx.add(CASE, None, "build", n, built["build_s"], None, peak_mb=built["peak_mb"])
        if n == 10000:
            ctx.target(f"{CASE}: build n = 10000", built["build_s"], 1.0, "s", "<")
            ctx.target(f"{CASE}: build memory n = 10000", built["peak_mb"], 200.0, "MB", "<")
    print_table(
        f"{CASE}: {CANDIDATE or 'this tree'} against {BASELINE} "
        f"(medians of {rounds} alternating rounds)",
        ("measurement", "old", "new", "new / old"),
        rows,
    )
    # what a restructuring must leave alone: the answers and the Newton iterations
    same = []
    for name, new in answers["new"].items():
        old = answers["old"][name]
        change = abs(new["tip_x_end_m"] - old["tip_x_end_m"])
        same.append(
            (
                name,
                f"{old['tip_x_end_m']:.9f} m",
                f"{new['tip_x_end_m']:.9f} m",
                f"{change:.1e} m",
                f"{old['newton_iterations']} / {new['newton_iterations']}",
            )
        )
        ctx.add(
            CASE,
            "spaghetti",
            f"answer {name}",
            None,
            None,
            None,
            tip_x_new_m=new["tip_x_end_m"],
            tip_x_old_m=old["tip_x_end_m"],
            newton_new=new["newton_iterations"],
            newton_old=old["newton_iterations"],
        )
        ctx.target(
            f"{CASE}: {name} Newton iterations, new / old",
            new["newton_iterations"] / old["newton_iterations"],
            1.05,
            "ratio",
        )
    print_table(
        f"{CASE}: tip X at the end and Newton iterations, old against new",
        ("case", "tip X old", "tip X new", "|difference|", "Newton old / new"),
        same,
    )
