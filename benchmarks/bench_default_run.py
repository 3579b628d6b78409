"""Wall time of default `graphrl train task=puddle` runs (the ≤ 60 s target of issue 2).

Usage: python benchmarks/bench_default_run.py [n_seeds]. Runs seeds 0..n-1 one after the
other in-process (the oracle is cached after the first), prints per-run wall time of the
training loop and of the whole run, and the maximum. Not a test: timings depend on the
machine, so they are measured here and reported, never asserted.
"""

from __future__ import annotations

import sys
import tempfile
import time
from pathlib import Path

from hydra import compose, initialize_config_dir

from graphrl.app.main import CONF_DIR, run_train


def main(n: int) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        rows = []
        for seed in range(n):
            with initialize_config_dir(config_dir=CONF_DIR, version_base="1.3"):
                cfg = compose(config_name="train", overrides=[f"seed={seed}", "progress=false"])
            t0 = time.perf_counter()
            s = run_train(cfg, Path(tmp) / f"s{seed}")
            total = time.perf_counter() - t0
            rows.append((seed, s.wall_time, total, s.gap_percent, s.n_nodes))
            print(f"seed {seed}: training loop {s.wall_time:6.1f} s, whole run {total:6.1f} s, "
                  f"gap {s.gap_percent:5.2f} %, {s.n_nodes} nodes", flush=True)
        worst = max(r[1] for r in rows)
        print(f"max training-loop wall time over {n} runs: {worst:.1f} s (target <= 60 s)")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 3)
