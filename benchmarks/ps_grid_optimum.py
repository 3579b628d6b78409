"""Each PS run's final return against the best its grid allows: how much of a prioritized-
sweeping run's gap is its grid, and how much is left to learn.

For every PS run directory given: its grid (`agent.cells_per_axis`), the grid optimum
(`graphrl.analysis.grid_optimum`: the shortest path through cell centres, costed and
replayed in the hidden world) and the run's final return, each with its gap to the oracle.
`RUN@N` takes the run's task with an N-cell grid instead of its own (the run's final return
is then shown only if its grid is N). Analysis only: the grid optimum reads the hidden
world, as the oracle does.

    python benchmarks/ps_grid_optimum.py outputs/experiments/fig5/ps_arm_*_s0
    python benchmarks/ps_grid_optimum.py outputs/experiments/fig5/ps_arm_fine_s0@48
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path


def parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(
        description=__doc__.split("\n\n")[0].replace("-\n", "-").replace("\n", " "),
        epilog=__doc__.split("\n\n", 1)[1], formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("runs", nargs="+", metavar="RUN_DIR[@N]",
                    help="finished PS runs (@N: the grid optimum on an N-cell grid)")
    ap.add_argument("--resolution", type=float, default=0.005,
                    help="step along a segment when costing it (state units; default 0.005)")
    return ap


def row(arg: str, resolution: float) -> str:
    """The table's row of one RUN_DIR[@N]."""
    from graphrl.analysis.grid_optimum import grid_optimum
    from graphrl.analysis.results import gap_percent_of
    from graphrl.app.main import build_run_task, load_run

    run, _, cells = arg.partition("@")
    cfg, meta = load_run(Path(run))
    if cfg.agent.kind != "ps":
        raise SystemExit(f"ps_grid_optimum.py: {run} is not a PS run (agent.kind is "
                         f"{cfg.agent.kind!r})")
    own = int(cfg.agent.cells_per_axis)
    cells = int(cells or own)
    task = build_run_task(cfg, label=meta["task"])
    optimum = float(meta["oracle"]["optimal_return"])
    t0 = time.perf_counter()
    best = grid_optimum(task, cells, resolution=resolution)
    final = float(meta["final_return"]) if cells == own else float("nan")
    return (f"| {Path(run).name} | {best.cells_per_axis}^{task.prior.dim} | "
            f"{best.planned_return:.4f} | {best.replayed_return:.4f} "
            f"({gap_percent_of(best.replayed_return, optimum):.2f}) | "
            f"{final:.4f} ({gap_percent_of(final, optimum):.2f}) | "
            f"{time.perf_counter() - t0:.0f} |")


def main(argv: list[str] | None = None) -> None:
    args = parser().parse_args(argv)

    from graphrl.params import ConfigError

    print("| run | cells | grid optimum, planned | grid optimum, replayed (gap %) | "
          "run's final return (gap %) | seconds |")
    print("|---|---|---|---|---|---|")
    for arg in args.runs:
        try:
            print(row(arg, args.resolution), flush=True)
        except ConfigError as err:  # not a finished run, or a broken file of one
            raise SystemExit(f"error: {err}") from None


if __name__ == "__main__":
    main(sys.argv[1:])
