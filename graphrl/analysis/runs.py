"""Finding and loading the runs under a set of directories, for `summary` and `plot`.

Never pool what differs: runs are grouped by a fingerprint of their config without the
seed (and without what does not change a result), and a group is named by the keys in
which it differs from the other groups of the same task and agent preset. Unfinished,
interrupted, failed or broken runs are skipped with a warning line each.
"""

from __future__ import annotations

import json
import sys
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import Any

import pandas as pd

from graphrl.analysis.results import COMPLETED, fingerprint, read_metrics, run_status
from graphrl.files import RunFileError, read_json

# keys that do not change a run's result: left out of the group fingerprint (snapshots
# roll out on their own generator)
GROUP_IGNORES = ("seed", "progress", "oracle.cache_dir", "snapshots")
# the oracle's refinement check (graphrl.oracle.TOLERANCE), for runs whose run.json
# predates its `converged` flag
ORACLE_TOLERANCE = 0.002
MAX_NAMED_KEYS = 3
MAX_VALUE_CHARS = 40

Warn = Callable[[str], None]
Normalise = Callable[[dict], dict]


def _stderr(message: str) -> None:
    print(message, file=sys.stderr)


def is_run_dir(path: Path) -> bool:
    return (path / "metrics.parquet").exists() or (path / "run.json").exists()


def run_dirs(root: Path) -> list[Path]:
    """root itself if it is a run, else every run directory below it (snapshots aside)."""
    root = Path(root)
    if is_run_dir(root):
        return [root]
    found = {f.parent for name in ("metrics.parquet", "run.json") for f in root.rglob(name)}
    return sorted(d for d in found if "snapshots" not in d.relative_to(root).parts)


class Unfinished(Exception):
    """A run that did not complete: skipped unless asked for."""


def load_run_frame(run_dir: Path, include_unfinished: bool = False,
                   normalise: Normalise | None = None) -> pd.DataFrame:
    """One run's evaluations with its run_dir, wall time, config fingerprint and oracle
    flag; RunFileError if a file is broken, Unfinished if the run did not complete.
    `normalise` maps a stored config to the form it is compared in (the app's: a run made
    before a switch existed reads as the run with that switch at what it did then)."""
    run_dir = Path(run_dir)
    meta_path, metrics_path = run_dir / "run.json", run_dir / "metrics.parquet"
    meta: dict[str, Any] = read_json(meta_path) if meta_path.exists() else {}
    status = run_status(meta) if meta else "unfinished (no run.json)"
    if not metrics_path.exists():
        if meta and status == COMPLETED:
            raise RunFileError(f"{metrics_path}: missing")
        why = meta.get("error", "") if meta else ""
        raise Unfinished(f"{run_dir}: status {status}, no metrics"
                         + (f" ({why})" if why else ""))
    if status != COMPLETED and not include_unfinished:
        reached = (f" at training time {meta['training_time']:.1f} s"
                   if isinstance(meta.get("training_time"), (int, float)) else "")
        raise Unfinished(f"{run_dir}: status {status}{reached} "
                         "(--include-unfinished to include it)")
    df = read_metrics(metrics_path).to_pandas()
    if df.empty:
        raise RunFileError(f"{metrics_path}: no evaluations")
    df["run_dir"] = str(run_dir)
    wall = meta.get("wall_time")
    df["run_wall_time"] = float(wall) if isinstance(wall, (int, float)) else df["wall_time"].max()
    config = meta.get("config")
    if isinstance(config, dict) and normalise is not None:
        config = normalise(config)
    df["config_fingerprint"] = fingerprint(config, GROUP_IGNORES) if isinstance(config, dict) \
        else ""
    oracle = meta.get("oracle") if isinstance(meta.get("oracle"), dict) else {}
    if "converged" in oracle:
        converged = bool(oracle["converged"])
    else:
        converged = float(oracle.get("refinement_difference", 0.0)) <= ORACLE_TOLERANCE
    df["oracle_converged"] = converged
    # what the reference is (runs from before it was stored: "oracle")
    df["optimal_kind"] = str(oracle.get("reference", "oracle"))
    df["run_status"] = status
    df.attrs["config"] = config
    return df


def collect(paths: Iterable[Path], include_unfinished: bool = False,
            warn: Warn = _stderr, normalise: Normalise | None = None) -> pd.DataFrame:
    """Every run under paths, grouped (column `group`) by their configs as `normalise`
    maps them. A path that is itself a run and is broken raises RunFileError; broken runs
    below a directory are skipped with a warning."""
    frames, configs = [], {}
    for root in paths:
        root = Path(root)
        single = is_run_dir(root)
        for d in run_dirs(root):
            try:
                df = load_run_frame(d, include_unfinished, normalise)
            except RunFileError as err:
                if single:
                    raise
                warn(f"warning: skipping broken run {err}")
                continue
            except Unfinished as why:
                warn(f"warning: skipping unfinished run {why}")
                continue
            configs[str(d)] = df.attrs.pop("config", None)
            frames.append(df)
    if not frames:
        return pd.DataFrame()
    runs = pd.concat(frames, ignore_index=True)
    runs["group"] = group_names(runs, configs)
    return dedupe_seeds(runs, warn)


def _flat(config: Any, prefix: str = "") -> dict[str, Any]:
    if isinstance(config, dict):
        out: dict[str, Any] = {}
        for k, v in config.items():
            out |= _flat(v, f"{prefix}{k}.")
        return out
    return {prefix[:-1]: config}


def _show(value: Any) -> str:
    text = json.dumps(value, separators=(",", ":"))
    if len(text) <= MAX_VALUE_CHARS:
        return text
    if isinstance(value, (list, dict)):
        return f"[{len(value)} items]" if isinstance(value, list) else "{...}"
    return text[:MAX_VALUE_CHARS - 1] + "…"


def group_names(runs: pd.DataFrame, configs: dict[str, Any]) -> pd.Series:
    """The agent preset's label, and where one label holds several configs, the keys in
    which they differ (`graph [task.penalty=100]`)."""
    first = runs.drop_duplicates("run_dir")
    names: dict[tuple[str, str, str], str] = {}
    for (_, agent), g in first.groupby(["task", "agent"], sort=False):
        fps = list(dict.fromkeys(g.config_fingerprint))
        if len(fps) == 1:
            names |= {(t, agent, fp): str(agent) for t, fp in zip(g.task, g.config_fingerprint,
                                                                  strict=True)}
            continue
        flat = {}
        for fp in fps:
            run_dir = g.run_dir[g.config_fingerprint == fp].iloc[0]
            config = configs.get(run_dir) or {}
            drop = set(GROUP_IGNORES)
            flat[fp] = {k: v for k, v in _flat(config).items()
                        if k not in drop and not any(k.startswith(f"{d}.") for d in drop)}
        every = sorted(set().union(*flat.values()))
        keys = [k for k in every if len({json.dumps(f.get(k, "<unset>"), sort_keys=True)
                                         for f in flat.values()}) > 1]
        for t, fp in zip(g.task, g.config_fingerprint, strict=True):
            shown = [f"{k}={_show(flat[fp].get(k))}" for k in keys[:MAX_NAMED_KEYS]]
            if len(keys) > MAX_NAMED_KEYS:
                shown.append(f"+{len(keys) - MAX_NAMED_KEYS} more")
            label = ", ".join(shown) if shown else f"config {fp[:8]}"
            names[(t, agent, fp)] = f"{agent} [{label}]"
    return pd.Series([names[(t, a, fp)] for t, a, fp in
                      zip(runs.task, runs.agent, runs.config_fingerprint, strict=True)],
                     index=runs.index)


def dedupe_seeds(runs: pd.DataFrame, warn: Warn = _stderr) -> pd.DataFrame:
    """A seed counts once per group: a second run of the same config and seed is dropped
    with a warning (the first run directory, in sorted order, is kept)."""
    keep = []
    for (_, _, _), g in runs.drop_duplicates("run_dir").groupby(
            ["task", "group", "seed"], sort=False):
        dirs = sorted(g.run_dir)
        keep.append(dirs[0])
        for other in dirs[1:]:
            warn(f"warning: {other} repeats seed {int(g.seed.iloc[0])} of {dirs[0]} "
                 f"(same config, group {g.group.iloc[0]}): counted once")
    return runs[runs.run_dir.isin(keep)].reset_index(drop=True)
