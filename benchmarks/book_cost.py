"""``python -m benchmarks.book_cost``: what the book's runs cost, and what a chapter adds.

The book's runs are declared in :mod:`skillpaper.book.book_runs`; ``make book`` computes them in
one parallel sweep (:func:`skillpaper.book.book_runs.fill`), which records the CPU seconds of each
run (every thread of its process, :func:`time.process_time`) in the cache directory. The sweep
also computes the book's tasks, the chapters' computations that are not protocol runs (the
four-rooms example's studies, the failure chapter's diagnostic runs), and records theirs. This
report reads that record, after computing (and so measuring) the runs and tasks the cache
lacks; a run cached without a record (computed by a page) is computed again in a temporary
directory, a task so cached is named as not measured (it writes only to the cache directory;
deleting its file has the next report measure it):

- the number of runs and tasks, per group (the shared run, the sweeps, the stress tests, ...);
- their CPU seconds, in all and per group, and the largest ones;
- the expected wall time of the sweep on N cores: the schedule :func:`fill` uses (the
  longest runs first, each on the next free core; a run longer than the others' share of the
  work gets every core's thread), simulated on the measured CPU seconds. It leaves out
  process start-up and numba's compilation, measured once per process;
- the last sweep that computed runs: its wall and CPU seconds, cores used, load average;
- the notebooks: the execution seconds jupyter-book's cache recorded for each chapter
  (:func:`skillpaper.book.book_execute.notebook_seconds`), the expected wall time of their
  pre-execution on N cores (longest first, each on the core that frees first; a notebook is
  never split; the Compute page alone, after the others) and the last pre-execution's wall
  and execution seconds with the load average. The notebooks are not executed here: the
  numbers are those of the last ``make book``.

A new chapter declares its runs and tasks in :mod:`skillpaper.book.book_runs`; this report then
shows what they add before the chapter lands. CPU seconds are inflated on a busy machine
(shared caches, hyper-threads); the load average is given beside them.

Options: ``--scale`` (default ``SKILLPAPER_SCALE``, else paper), ``--workers`` (processes of
the sweep that computes missing runs), ``--cores 1,2,4,8`` (the N of the expected wall
times), ``--json PATH`` (the whole report as JSON).
"""

from __future__ import annotations

import argparse
import heapq
import json
import sys
from collections import defaultdict
from pathlib import Path

from skillpaper.book.book_runs import (
    BookTask,
    declared,
    fill,
    fill_tasks,
    read_costs,
    read_last_fill,
)
from skillpaper.runs.cache import cache_dir
from skillpaper.runs.scale import SCALES, current_scale

__all__ = ["expected_wall", "notebooks_wall", "notebook_cost", "book_cost", "format_cost", "main"]


def expected_wall(cpu_s: list[float], cores: int) -> float:
    """Wall seconds of running jobs of ``cpu_s`` CPU seconds on ``cores`` cores as
    :func:`skillpaper.book.book_runs.fill` schedules them: a job longer than the total over
    ``cores`` is spread over every core; the others, longest first, each on the core that
    frees first."""
    if cores < 1:
        raise ValueError(f"cores={cores}: must be >= 1")
    total = float(sum(cpu_s))
    if total <= 0:
        return 0.0
    share = total / cores
    spread = sum(c for c in cpu_s if c > share)
    rest = sorted((c for c in cpu_s if c <= share), reverse=True)
    free = [spread / cores] * cores
    heapq.heapify(free)
    for c in rest:
        heapq.heappush(free, heapq.heappop(free) + c)
    return max(free)


def notebooks_wall(seconds: list[float], cores: int, alone: list[float] = ()) -> float:
    """Wall seconds of executing notebooks of ``seconds`` on ``cores`` workers as
    :func:`skillpaper.book.book_execute.execute` schedules them: longest first, each on the worker
    that frees first (a notebook runs in one kernel), then those of ``alone`` one by one."""
    if cores < 1:
        raise ValueError(f"cores={cores}: must be >= 1")
    free = [0.0] * cores
    for c in sorted(seconds, reverse=True):
        heapq.heappush(free, heapq.heappop(free) + c)
    return max(free) + float(sum(alone))


def notebook_cost(root: Path | str = ".", cores=(1, 2, 4, 8)) -> dict:
    """The notebooks' part of the report (see the module docstring); ``{}`` when the book's
    execution packages are not installed."""
    try:
        from skillpaper.book.book_execute import notebook_seconds, read_last_execution
    except ImportError:  # pragma: no cover - the [book] extra is not installed
        return {}
    nbs = notebook_seconds(root)
    known = {k: v for k, v in nbs.items() if v["seconds"] is not None}
    together = [v["seconds"] for v in known.values() if not v["alone"]]
    alone = [v["seconds"] for v in known.values() if v["alone"]]
    return {
        "notebooks": len(nbs),
        "measured": len(known),
        "exec_s": float(sum(together) + sum(alone)),
        "largest": sorted(((v["seconds"], k) for k, v in known.items()), reverse=True)[:5],
        "expected_wall_s": {int(n): notebooks_wall(together, int(n), alone) for n in cores},
        "last_execution": read_last_execution(root),
    }


def book_cost(scale=None, workers: int | None = None, cores=(1, 2, 4, 8), directory=None):
    """The cost report as a dict (see the module docstring); computes missing runs first."""
    scale = current_scale(scale) if not hasattr(scale, "trials") else scale
    directory = Path(directory if directory is not None else cache_dir())
    report = fill(scale, workers, directory)
    runs = declared(scale)
    tasks = fill_tasks(scale, directory)
    costs = read_costs(scale, directory)
    missing = [r for r in runs if r.filename not in costs]  # cached by a page, not by fill
    if missing:
        import tempfile

        with tempfile.TemporaryDirectory() as tmp:  # measured again, the cache untouched
            fill(scale, workers, tmp, runs=missing)
            costs = {**costs, **read_costs(scale, tmp)}
    rows, unmeasured = [], []
    for item in [*runs, *tasks]:
        c = costs.get(item.filename)
        if c is None:
            unmeasured.append(item.name)
            continue
        kind = "task" if isinstance(item, BookTask) else "run"
        rows.append({"name": item.name, "group": item.group, "kind": kind,
                     "cpu_s": float(c["cpu_s"]), "wall_s": float(c["wall_s"]),
                     "threads": int(c.get("threads", 1))})  # fmt: skip
    groups = defaultdict(lambda: {"runs": 0, "tasks": 0, "cpu_s": 0.0})
    for r in rows:
        groups[r["group"]][f"{r['kind']}s"] += 1
        groups[r["group"]]["cpu_s"] += r["cpu_s"]
    cpu = [r["cpu_s"] for r in rows]  # fill schedules runs and tasks together
    return {
        "scale": scale.describe(),
        "runs": len(runs),
        "tasks": len(tasks),
        "measured": len(rows),
        "unmeasured": unmeasured,
        "cpu_s": float(sum(cpu)),
        "groups": dict(groups),
        "largest": sorted(rows, key=lambda r: -r["cpu_s"])[:8],
        "expected_wall_s": {int(n): expected_wall(cpu, int(n)) for n in cores},
        "this_call": report.summary(),
        "last_fill": read_last_fill(scale, directory),
        "notebooks": notebook_cost(Path(__file__).resolve().parent.parent, cores),
    }


def format_cost(cost: dict) -> str:
    lines = [
        f"The book's runs, {cost['scale']}: {cost['runs']} runs and {cost['tasks']} tasks, "
        f"{cost['cpu_s']:.1f} CPU s ({cost['measured']} measured)",
        f"  {'group':<10}{'runs':>6}{'tasks':>7}{'CPU s':>10}{'share':>8}",
    ]
    for name, g in sorted(cost["groups"].items(), key=lambda kv: -kv[1]["cpu_s"]):
        share = g["cpu_s"] / cost["cpu_s"] if cost["cpu_s"] else 0.0
        lines.append(f"  {name:<10}{g['runs']:>6}{g['tasks']:>7}{g['cpu_s']:>10.1f}"
                     f"{100 * share:>7.0f}%")  # fmt: skip
    lines.append("  largest runs and tasks:")
    for r in cost["largest"]:
        lines.append(f"    {r['cpu_s']:8.1f} CPU s  {r['name']} ({r['group']}, {r['kind']})")
    if cost["unmeasured"]:
        lines.append(
            f"  not measured: {len(cost['unmeasured'])} runs or tasks "
            f"({cost['unmeasured'][:3]} ...)"
        )
    walls = ", ".join(f"{n} cores {w:.1f} s" for n, w in cost["expected_wall_s"].items())
    lines.append(f"Expected wall time of the sweep (measured CPU s, fill's schedule): {walls}")
    last = cost["last_fill"]
    if last:
        cores = last["cpu_s"] / last["wall_s"] if last.get("wall_s") else 0.0
        lines.append(
            f"Last sweep that computed runs ({last['date']}): {last['computed']} runs on "
            f"{last['workers']} workers, {last['wall_s']:.1f} s wall, {last['cpu_s']:.1f} CPU s "
            f"({cores:.2f} cores); load average {last['load_before']} before, "
            f"{last['load_after']} after"
        )
    lines.append(f"This call: {cost['this_call']}")
    nbs = cost.get("notebooks") or {}
    if nbs:
        lines.append(
            f"The book's notebooks (jupyter-book's cache, last make book): {nbs['notebooks']}, "
            f"{nbs['measured']} with an execution record, {nbs['exec_s']:.1f} s of execution"
        )
        for seconds, name in nbs["largest"]:
            lines.append(f"    {seconds:8.1f} s  {name}")
        walls = ", ".join(f"{n} cores {w:.1f} s" for n, w in nbs["expected_wall_s"].items())
        lines.append(f"Expected wall time of their pre-execution: {walls}")
        last = nbs["last_execution"]
        if last:
            lines.append(
                f"Last pre-execution ({last['date']}): {len(last['executed'])} notebooks on "
                f"{last['workers']} workers, {last['wall_s']:.1f} s wall, {last['exec_s']:.1f} s "
                f"of execution; load average {last['load_before']} before, "
                f"{last['load_after']} after"
            )
    return "\n".join(lines)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m benchmarks.book_cost",
                                     description=__doc__.split("\n")[0])  # fmt: skip
    parser.add_argument("--scale", choices=tuple(SCALES), default=None)
    parser.add_argument("--workers", type=int, default=None)
    parser.add_argument("--cores", default="1,2,4,8")
    parser.add_argument("--json", type=Path, default=None)
    args = parser.parse_args(argv)
    try:
        cores = tuple(int(c) for c in args.cores.split(","))
    except ValueError:
        parser.error(f"--cores {args.cores!r}: a comma-separated list of integers, e.g. 1,2,4")
    if any(c < 1 for c in cores):
        parser.error(f"--cores {args.cores!r}: every value must be >= 1")
    if args.workers is not None and args.workers < 1:
        parser.error(f"--workers {args.workers}: must be >= 1")
    cost = book_cost(args.scale, args.workers, cores)
    print(format_cost(cost))
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(cost, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
