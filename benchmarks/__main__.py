"""``python -m benchmarks``: run the benchmark, print the table and the targets.

Options
    ``--quick``: seconds (the book's size); ``--smoke``: smaller still, 60 episodes.
    ``--save``: write the dated figures to ``benchmarks/data/`` (JSON + CSV).
    ``--plot PATH``: where the growth plot goes (default ``benchmarks/out/growth.png``).
    ``--json PATH``: also write the full result as JSON to PATH.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from benchmarks.run import DATA_DIR, format_report, plot_growth, run_benchmark, save_results

OUT_DIR = Path(__file__).resolve().parent / "out"


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m benchmarks", description=__doc__.split("\n")[0]
    )
    size = parser.add_mutually_exclusive_group()
    size.add_argument("--quick", action="store_true", help="a few seconds (the book's size)")
    size.add_argument("--smoke", action="store_true", help="smaller still, 60 episodes")
    parser.add_argument("--save", action="store_true", help=f"write the figures to {DATA_DIR}")
    parser.add_argument("--plot", type=Path, default=OUT_DIR / "growth.png")
    parser.add_argument("--json", type=Path, default=None)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args(argv)
    preset = "quick" if args.quick else "smoke" if args.smoke else "default"

    def say(msg):
        print(msg, file=sys.stderr, flush=True)

    result = run_benchmark(preset, seed=args.seed, progress=say)
    print(format_report(result))
    import matplotlib

    matplotlib.use("Agg")
    fig = plot_growth(result)
    args.plot.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(args.plot, dpi=120)
    print(f"growth plot: {args.plot}")
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(result, indent=1) + "\n")
    if args.save:
        for path in save_results(result):
            print(f"saved {path}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
