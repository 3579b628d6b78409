"""The arm oracle's grid-refinement study (README, arm section): fast marching in a sub-box
around the optimised path, on grids of spacing h, h/√2, h/2, ..., and a Richardson
extrapolation of the last three.

    python benchmarks/arm_oracle_study.py [OVERRIDES ...] [--spacings 0.02,0.01414,0.01]
                                          [--pad 0.2] [--out FILE.json]

OVERRIDES are `graphrl oracle` overrides (default `task=arm3`); the path is the cached
oracle's optimised path (`graphrl oracle` computes it first). One grid at a time; a
0.005 rad grid in the arm's default sub-box has about 11 M nodes and needs about 2 GB.
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

import numpy as np


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("overrides", nargs="*", default=["task=arm3"])
    ap.add_argument("--spacings", default="0.02,0.014142,0.01,0.007071,0.005")
    ap.add_argument("--pad", type=float, default=0.2)
    ap.add_argument("--out", type=Path, default=None)
    args = ap.parse_args()

    from hydra import compose, initialize_config_dir

    from graphrl.app.config import CONF_DIR
    from graphrl.app.main import build_run_task, optimal_return
    from graphrl.files import write_json
    from graphrl.oracle.study import richardson, subbox_study

    with initialize_config_dir(config_dir=CONF_DIR, version_base="1.3"):
        cfg = compose(config_name="oracle", overrides=list(args.overrides))
    task = build_run_task(cfg)
    oracle = optimal_return(cfg, task)
    if "optimised_path" not in oracle:
        sys.exit("error: the oracle of this task has no optimised path (no obstacles?)")
    path = np.asarray(oracle["optimised_path"])
    spacings = [float(s) for s in args.spacings.split(",")]
    rows = []
    for h in spacings:
        rows += subbox_study(task, path, [h], pad=args.pad)
        r = rows[-1]
        print(f"h={h:.6f} grid {'x'.join(map(str, r['shape']))}: return {r['return']:.5f} "
              f"(path to a box face {r['path_to_box_face']:.3f} rad, {r['seconds']:.0f} s)",
              flush=True)
    rich = richardson([r["spacing"] for r in rows], [r["return"] for r in rows])
    print(f"Richardson (last three): {rich}")
    print(f"optimised path replayed: {oracle['optimised_return']:.5f}; "
          f"reference {oracle['optimal_return']:.5f}")
    if args.out is not None:
        write_json({"rows": rows, "richardson": rich, "pad": args.pad,
                    "overrides": list(args.overrides),
                    "optimised_return": oracle["optimised_return"],
                    "optimal_return": oracle["optimal_return"]}, args.out)


if __name__ == "__main__":
    os.environ.setdefault("GRAPHRL_JOBS", "1")
    main()
