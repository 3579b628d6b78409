"""Each PS run's final return against the best its grid allows (README, Fig. 5 and Fig. 3).

    python benchmarks/ps_grid_optimum.py outputs/experiments/fig5/ps_arm_*_s0
    python benchmarks/ps_grid_optimum.py outputs/experiments/fig5/ps_arm_fine_s0@48

`RUN@N` takes the run's task with an N-cell grid instead of its own (the run's final
return is then shown only if its grid is N).

For every PS run directory given: its grid (`agent.cells_per_axis`), the grid optimum
(`graphrl.analysis.grid_optimum`: the shortest path through cell centres, costed and
replayed in the hidden world) and the run's final return, with both gaps to the oracle.
"""
import sys
import time
from pathlib import Path

from graphrl.analysis.grid_optimum import grid_optimum
from graphrl.analysis.results import gap_percent_of
from graphrl.app.main import build_run_task, load_run
from graphrl.files import read_json

print("| run | cells | grid optimum, planned | grid optimum, replayed (gap %) | "
      "run's final return (gap %) | seconds |")
print("|---|---|---|---|---|---|")
for arg in sys.argv[1:]:
    run, _, cells = arg.partition("@")
    run = Path(run)
    cfg, meta = load_run(run)
    own = int(cfg.agent.cells_per_axis)
    cells = int(cells or own)
    info = read_json(run / "run.json")
    task = build_run_task(cfg, label=meta["task"])
    optimum = float(info["oracle"]["optimal_return"])
    t0 = time.perf_counter()
    best = grid_optimum(task, cells)
    final = float(info["final_return"]) if cells == own else float("nan")
    print(f"| {run.name} | {best.cells_per_axis}^{task.prior.dim} | {best.planned_return:.4f} | "
          f"{best.replayed_return:.4f} ({gap_percent_of(best.replayed_return, optimum):.2f}) | "
          f"{final:.4f} ({gap_percent_of(final, optimum):.2f}) | "
          f"{time.perf_counter() - t0:.0f} |", flush=True)
