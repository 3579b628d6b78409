"""Where the graph agent's exploration goes on the arm (issue 11): the nodes' tips of a
few runs side by side, and the share of them under an obstacle.

    python benchmarks/arm_exploration.py RUN_DIR... --out docs --name arm_exploration
"""

from __future__ import annotations

import argparse
from pathlib import Path

from omegaconf import OmegaConf

from graphrl.analysis.arm_plots import exploration_figure
from graphrl.analysis.plots import save_png_pdf
from graphrl.app.main import build_run_task
from graphrl.app.upgrade import upgrade_config
from graphrl.files import read_json


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("runs", nargs="+", type=Path)
    ap.add_argument("--labels", nargs="*", default=None)
    ap.add_argument("--out", type=Path, default=Path("docs"))
    ap.add_argument("--name", default="arm_exploration")
    args = ap.parse_args()
    meta = read_json(args.runs[0] / "run.json")
    task = build_run_task(upgrade_config(OmegaConf.create(meta["config"])), label=meta["task"])
    labels = args.labels or [f"seed {read_json(r / 'run.json')['seed']}" for r in args.runs]
    fig = exploration_figure(task, args.runs, labels)
    for path in save_png_pdf(fig, args.out, args.name):
        print(f"wrote {path}")


if __name__ == "__main__":
    main()
