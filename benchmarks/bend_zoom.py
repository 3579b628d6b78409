"""The best path at a bend around a puddle, node by node (issue 15): runs side by side.

Draws each run's nodes and greedy path over the hidden cost map, zoomed on a box, with the
run's final gap in the title. Used for the bend of the classic world's vertical puddle,
where `shortcut_region=segment` yields no candidate (every point of the segment lies
within δ of the node it would move) and the triangle does.

Analysis only: the cost map is the hidden world's, as the oracle reads it.

    python benchmarks/bend_zoom.py OUT_DIR NAME "x0,x1,y0,y1" RUN_DIR...   (OUT_DIR/NAME.png, .pdf)
"""
import sys
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq

from graphrl.analysis.graph_plots import PATH
from graphrl.analysis.plots import save_png_pdf
from graphrl.app.main import build_run_task, load_run
from graphrl.files import read_json


def main(out: str, name: str, box: str, runs: list[str]) -> None:
    from matplotlib.figure import Figure

    x0, x1, y0, y1 = map(float, box.split(","))
    fig = Figure(figsize=(3.0 * len(runs), 3.2), layout="constrained")
    axes = fig.subplots(1, len(runs), squeeze=False)[0]
    gx, gy = np.meshgrid(np.linspace(x0, x1, 300), np.linspace(y0, y1, 300))
    for ax, run in zip(axes, map(Path, runs), strict=True):
        cfg, meta = load_run(run)
        task = build_run_task(cfg, label=meta["task"])
        info = read_json(run / "run.json")
        depth = task.cost_rate(np.column_stack([gx.ravel(), gy.ravel()])).reshape(gx.shape)
        ax.imshow(depth - 1.0, origin="lower", extent=(x0, x1, y0, y1), cmap="Blues", vmin=0)
        nodes = pq.read_table(run / "graph_nodes.parquet").to_pandas()
        path = pq.read_table(run / "best_path.parquet").to_pandas()
        ax.scatter(nodes.x0, nodes.x1, s=2, color="0.35", linewidths=0)
        ax.plot(path.x0, path.x1, color=PATH, linewidth=1.0, marker=".", markersize=3)
        ax.set_xlim(x0, x1)
        ax.set_ylim(y0, y1)
        gap = 100 * (info["oracle"]["optimal_return"] - info["final_return"]) / abs(
            info["oracle"]["optimal_return"])
        ax.set_title(f"{meta['agent']} seed {meta['seed']}, "
                     f"{cfg.agent.get('shortcut_region', 'segment')}"
                     f"{' + detours' if cfg.agent.get('shortcut_detours') else ''}\n"
                     f"gap {gap:.2f} %, {len(nodes)} nodes", fontsize=7)
        ax.tick_params(labelsize=6)
    for written in save_png_pdf(fig, Path(out), name):
        print(f"wrote {written}")


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4:])
