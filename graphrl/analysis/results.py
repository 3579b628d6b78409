"""Result tables: explicit pyarrow schemas; a run's status and fingerprint.

The files themselves are written and read by `graphrl.files`."""

from __future__ import annotations

import hashlib
import json
from collections.abc import Iterable
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa

from graphrl import arrow
from graphrl.files import RunFileError, read_parquet

METRICS_SCHEMA = pa.schema([
    ("task", pa.string()),
    ("agent", pa.string()),
    ("seed", pa.int64()),
    ("episode", pa.int64()),
    ("training_time", pa.float64()),
    ("eval_return", pa.float64()),
    ("eval_reached_goal", pa.bool_()),
    ("optimal_return", pa.float64()),
    ("n_nodes", pa.int64()),
    ("n_edges", pa.int64()),
    ("wall_time", pa.float64()),
    ("eval_rollouts", pa.int64()),         # rollouts averaged into eval_return
    ("eval_goal_fraction", pa.float64()),  # share of those rollouts that reached the goal
])

# every run's metrics, collected by `graphrl plot`: one row per evaluation, plus its run
# (and its group: one config but the seed, named by the keys in which groups differ)
COLLECTED_SCHEMA = METRICS_SCHEMA.append(pa.field("run_dir", pa.string())).append(
    pa.field("group", pa.string()))

# `graphrl plot` summary: one row per task and agent preset. Returns and gaps are over the
# seeds whose final greedy policy reaches the goal (n_reached_goal of n_seeds), times over
# the seeds that got within the gap (n_within_* of n_seeds); NaN where none did
SUMMARY_SCHEMA = pa.schema([
    ("task", pa.string()),
    ("agent", pa.string()),
    ("n_seeds", pa.int64()),
    ("optimal_return", pa.float64()),
    ("final_return_mean", pa.float64()),        # over the seeds reaching the goal (NaN: none)
    ("final_return_ci_low", pa.float64()),
    ("final_return_ci_high", pa.float64()),
    ("final_return_ci_half_width", pa.float64()),
    ("gap_percent", pa.float64()),
    ("gap_percent_median", pa.float64()),      # median of the final gaps of those seeds
    ("gap_percent_median_ci_low", pa.float64()),
    ("gap_percent_median_ci_high", pa.float64()),
    ("n_reached_goal", pa.int64()),             # seeds whose final policy reaches the goal
    ("time_to_goal_median", pa.float64()),      # first evaluation that reached the goal
    ("n_found_goal", pa.int64()),
    ("time_to_10pct_median", pa.float64()),
    ("n_within_10pct", pa.int64()),
    ("time_to_5pct_median", pa.float64()),
    ("n_within_5pct", pa.int64()),
    ("time_to_2pct_median", pa.float64()),
    ("n_within_2pct", pa.int64()),
    ("n_nodes_median", pa.float64()),
    ("wall_time_median", pa.float64()),
    ("oracle_converged", pa.bool_()),           # the optimum passed the refinement check
    ("optimal_kind", pa.string()),              # what the reference is (run.json's oracle)
])


def gap_percent_of(ret, optimal):
    """How much worse than the optimum, in % of its magnitude (returns are negative)."""
    return 100.0 * (optimal - ret) / np.abs(optimal)


# what a run shows in place of a gap when its greedy policy does not reach the goal
NOT_REACHED = "goal not reached"


def reached_gap(ret, optimal, reached):
    """The gap where the goal was reached, NaN where it was not: a return cut off by the
    episode time is no distance to the optimum (it can even lie above it)."""
    gap = np.asarray(gap_percent_of(np.asarray(ret, float), np.asarray(optimal, float)))
    return np.where(np.asarray(reached, dtype=bool), gap, np.nan)


def gap_text(gap: float | None, digits: int = 2) -> str:
    """`1.23 %`, or `goal not reached` for a missing gap (None or NaN)."""
    if gap is None or np.isnan(gap):
        return NOT_REACHED
    return f"{gap:.{digits}f} %"


def metrics_table(rows: Iterable[dict]) -> pa.Table:
    return arrow.table_from_rows(rows, METRICS_SCHEMA)


# run.json's `status`: written last, atomically; runs from before it existed count as completed
COMPLETED, INTERRUPTED, FAILED = "completed", "interrupted", "failed"


def run_status(meta: dict[str, Any]) -> str:
    return str(meta.get("status", COMPLETED))


def fingerprint(config: Any, drop: Iterable[str] = ()) -> str:
    """A short hash of a plain config (dotted keys in `drop` left out): same config, same
    fingerprint, whatever the key order."""
    config = json.loads(json.dumps(config))  # tuples -> lists, as run.json holds them
    for key in drop:
        *parents, last = key.split(".")
        node = config
        for part in parents:
            node = node.get(part) if isinstance(node, dict) else None
        if isinstance(node, dict):
            node.pop(last, None)
    blob = json.dumps(config, sort_keys=True)
    return hashlib.sha256(blob.encode()).hexdigest()[:16]


def read_metrics(path: Path) -> pa.Table:
    table = read_parquet(path)
    missing = {"task", "agent", "seed", "training_time", "eval_return"} - set(table.column_names)
    if missing:
        raise RunFileError(f"{path}: not a metrics table (no {', '.join(sorted(missing))})")
    # runs written before the evaluation-rollout columns existed had one rollout each
    if "eval_rollouts" not in table.column_names:
        table = table.append_column("eval_rollouts", pa.array([1] * len(table), pa.int64()))
    if "eval_goal_fraction" not in table.column_names:
        reached = table["eval_reached_goal"].to_numpy(zero_copy_only=False).astype(float)
        table = table.append_column("eval_goal_fraction", pa.array(reached, pa.float64()))
    return table.select(METRICS_SCHEMA.names).cast(METRICS_SCHEMA)
