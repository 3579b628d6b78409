"""The generated pages' building blocks: the provenance stamp, the results table, the
claims table, and the blocks between markers in hand-written files.

Nothing here is typed in: every number and every verdict is computed from run directories
(`graphrl report`, at the end of `make figures` and `make extras`).
"""

from __future__ import annotations

import datetime as dt
import math
import re
import subprocess
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from graphrl.analysis.experiments import Experiment
from graphrl.analysis.results import NOT_REACHED
from graphrl.analysis.summary import BOOTSTRAP_RESAMPLES, GAP_THRESHOLDS, _pct

try:  # the atomic writers' home (temp file in the same directory, then rename)
    from graphrl.files import read_json, write_text
except ImportError:  # pragma: no cover - before graphrl.files existed
    from graphrl.analysis.results import read_json, write_text

BEGIN = "<!-- generated:{name} -->"
END = "<!-- /generated -->"


class PageError(Exception):
    """A page cannot be written: one line saying why."""


# --- provenance ----------------------------------------------------------------------

def _git(args: list[str], cwd: Path) -> str | None:
    try:
        out = subprocess.run(["git", *args], cwd=cwd, capture_output=True, text=True,
                             timeout=20)
    except (OSError, subprocess.SubprocessError):
        return None
    return out.stdout.strip() if out.returncode == 0 else None


def _report_blas() -> str:
    """The BLAS libraries numpy and scipy call here (threadpoolctl's view: library,
    version, kernels), or numpy's build record."""
    try:
        import scipy.linalg  # noqa: F401 - loads scipy's own BLAS, if it has one
        from threadpoolctl import threadpool_info

        found = []
        for lib in threadpool_info():
            if lib.get("user_api") != "blas":
                continue
            path = str(lib.get("filepath", ""))
            owner = next((o for o in ("numpy", "scipy") if f"{o}.libs" in path
                          or f"/{o}/" in path), "")
            arch = f", {lib['architecture']} kernels" if lib.get("architecture") else ""
            found.append(f"{owner + ': ' if owner else ''}{lib.get('internal_api', '?')} "
                         f"{lib.get('version', '?')}{arch}")
        if found:
            return "; ".join(sorted(found))
    except Exception:  # noqa: BLE001 - provenance is best effort
        pass
    try:
        blas = np.show_config(mode="dicts")["Build Dependencies"]["blas"]
        return f"numpy: {blas.get('name', '?')} {blas.get('version', '?')}"
    except Exception:  # noqa: BLE001
        return "unknown"


def _values(metas: list[dict], *keys: str) -> list[str]:
    """The distinct values of a run.json entry (a dotted path tried in turn), sorted."""
    found = set()
    for meta in metas:
        for key in keys:
            node = meta
            for part in key.split("."):
                node = node.get(part) if isinstance(node, dict) else None
            if node not in (None, "", []):
                found.add(", ".join(map(str, node)) if isinstance(node, list) else str(node))
                break
    return sorted(found)


@dataclass
class Stamp:
    commit: str
    run_dates: str
    cpu: str
    numpy: str
    blas: str
    extra: str
    n_runs: int

    def markdown(self) -> str:
        return "\n".join([
            "| provenance | |", "|---|---|",
            f"| code (git commit) | {self.commit} |",
            f"| runs | {self.n_runs}, finished {self.run_dates} |",
            f"| CPU | {self.cpu} |",
            f"| numpy | {self.numpy} |",
            f"| BLAS | {self.blas} |",
            f"| also | {self.extra} |"])


def stamp(run_dirs: Iterable[Path], repo: Path | None = None) -> Stamp:
    """What made the runs: the code's commit (recorded by the runs, else the checkout that
    holds them: `repo`, by default the first run's directory), when they finished (their
    run.json's time), and what decides their floats (run.json's `floats`,
    app/provenance.py)."""
    dirs = sorted({Path(d) for d in run_dirs})
    metas, times = [], []
    for d in dirs:
        try:
            metas.append(read_json(d / "run.json"))
            times.append((d / "run.json").stat().st_mtime)
        except Exception:  # noqa: BLE001 - a run without run.json has no provenance
            continue
    commits = _values(metas, "git_commit", "commit", "git.commit", "floats.commit")
    repo = Path(repo if repo is not None else dirs[0] if dirs else ".").resolve()
    head = _git(["rev-parse", "--short=12", "HEAD"], repo)
    if commits:
        commit = ", ".join(commits) + " (recorded by the runs)"
    elif head:
        dirty = _git(["status", "--porcelain", "--untracked-files=no", "--", ":/graphrl"], repo)
        commit = head + (" with uncommitted changes under graphrl/" if dirty else "") + \
            " (the checkout the runs are in, at report time; the runs record none)"
    else:
        commit = "unknown (not a git checkout; the runs record none)"
    if times:
        lo, hi = (dt.datetime.fromtimestamp(t, dt.timezone.utc) for t in (min(times),
                                                                           max(times)))
        run_dates = (f"{lo:%Y-%m-%d %H:%M}" + (f" to {hi:%Y-%m-%d %H:%M}" if hi != lo else "")
                     + " UTC")
    else:
        run_dates = "unknown"
    recorded_blas = _values(metas, "floats.blas", "blas")
    numpys = _values(metas, "floats.numpy", "numpy")
    blas = "; ".join(recorded_blas) + " (recorded by the runs)" if recorded_blas else (
        f"{_report_blas()} (where the report ran, numpy {np.__version__}; the runs record "
        "numpy's version, not its BLAS)")
    extra = "; ".join(f"{what} {', '.join(v)}" for what, v in (
        ("scipy", _values(metas, "floats.scipy")), ("numba", _values(metas, "floats.numba")),
        ("numpy SIMD", _values(metas, "floats.numpy_simd")),
        ("python", _values(metas, "python"))) if v) or "—"
    return Stamp(commit, run_dates, "; ".join(_values(metas, "floats.cpu")) or "unknown",
                 "; ".join(numpys) or "unknown", blas, extra, len(dirs))


# --- tables --------------------------------------------------------------------------

def fmt_gap(med: float, lo: float, hi: float) -> str:
    """`1.10 [1.00, 1.20]`; "goal not reached" where no seed's final policy reaches it."""
    if math.isnan(med):
        return NOT_REACHED
    return f"{med:.2f}" + ("" if math.isnan(lo) else f" [{lo:.2f}, {hi:.2f}]")


def k_of_n(k: int, n: int) -> str:
    return f"{k} of {n} reached"


def fmt_time(t: float) -> str:
    return "never" if math.isinf(t) else ("—" if math.isnan(t) else f"{t:.1f} s")


def _time_cell(med: float, k: int, n: int) -> str:
    return ("—" if k == 0 or math.isnan(med) else f"{med:.1f}") + f" ({k}/{n})"


TABLE_HEAD = ["method", "seeds", "reach the goal", "their final gap %, median [95 % CI]",
              "first goal (s)"] + [f"{g:g} % gap (s)" for g in GAP_THRESHOLDS] + [
              "nodes / cells"]


def results_table(exp: Experiment, task: str | None = None,
                  labels: list[str] | None = None, names: dict[str, str] | None = None,
                  short: bool = False) -> str:
    """One row per method: how many seeds' final policy reaches the goal (k of n), the
    median final gap over those with its CI ("goal not reached" for none), median
    first-goal time and times to each gap (over the seeds that got there, k/n), median
    final nodes (graph agents) or cells (PS) or samples or tiles. `short`: the README's
    columns (no 10/5/2 %)."""
    names = names or {}
    head = TABLE_HEAD if not short else TABLE_HEAD[:5] + TABLE_HEAD[-1:]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for label in labels or exp.labels(task):
        r = exp.row(label, task)
        if r is None:
            continue
        n = int(r.n_seeds)
        cells = [names.get(label, f"`{label}`"), str(n), k_of_n(int(r.n_reached_goal), n),
                 fmt_gap(r.gap_percent_median, r.gap_percent_median_ci_low,
                         r.gap_percent_median_ci_high),
                 _time_cell(r.time_to_goal_median, int(r.n_found_goal), n)]
        if not short:
            cells += [_time_cell(r[f"time_to_{_pct(g)}_median"], int(r[f"n_within_{_pct(g)}"]),
                                 n) for g in GAP_THRESHOLDS]
        cells.append(f"{r.n_nodes_median:.0f}")
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def optimum_line(exp: Experiment, task: str | None = None) -> str:
    s = exp.summary if task is None else exp.summary[exp.summary.task == task]
    parts = []
    for t, g in s.groupby("task"):
        opts = sorted({round(float(o), 6) for o in g.optimal_return})
        kinds = sorted({k for k in g.optimal_kind for k in str(k).split("; ") if k})
        ok = "" if bool(g.oracle_converged.all()) else ", NOT converged"
        parts.append(f"`{t}` " + " / ".join(f"{o:.4f}" for o in opts)
                     + (f" ({'; '.join(kinds)}{ok})" if kinds else ok))
    return "Optimal return: " + ", ".join(parts) + "."


TABLE_NOTE = (
    "Gap: the final greedy return's distance to the optimum, in % of it; only a policy that "
    "reaches the goal has one (a return cut off by the episode time is no distance to the "
    "optimum), so the median gap is over the seeds whose final greedy policy reaches the "
    f"goal (reach the goal: k of n), \"{NOT_REACHED}\" where none does. CI: percentile "
    f"bootstrap over those seeds (scipy.stats.bootstrap, {BOOTSTRAP_RESAMPLES} resamples, a "
    "fixed seed). Times: training time (s of agent "
    "movement) of the first evaluation at the goal or within the gap, median over the seeds "
    "that got there (k of n). Nodes / cells: median at the end (graph nodes, PS grid cells, "
    "uniform samples, TD tiles).")


# --- claims --------------------------------------------------------------------------

@dataclass
class Claim:
    """One of the paper's claims, the criterion that decides it, what the runs measure."""

    text: str
    criterion: str
    measured: str
    holds: bool | None  # None: not evaluated (what is missing is in `measured`)

    @property
    def verdict(self) -> str:
        return {True: "**holds**", False: "**does not hold**", None: "not evaluated"}[
            self.holds]


def not_evaluated(text: str, criterion: str, why: str) -> Claim:
    return Claim(text, criterion, why, None)


def claims_table(claims: list[Claim]) -> str:
    lines = ["| the paper says | criterion (decided from the runs) | measured | verdict |",
             "|---|---|---|---|"]
    for c in claims:
        lines.append(f"| {_cell(c.text)} | {_cell(c.criterion)} | {_cell(c.measured)} | "
                     f"{c.verdict} |")
    return "\n".join(lines)


def claims_list(claims: list[Claim]) -> str:
    """One line per claim (the README's form)."""
    return "\n".join(f"- {c.text}: {c.verdict} ({c.measured})" for c in claims)


def _cell(text: str) -> str:
    return text.replace("|", "\\|").replace("\n", " ")


# --- blocks between markers ----------------------------------------------------------

def replace_block(text: str, name: str, block: str, where: str) -> str:
    """text with what lies between `<!-- generated:NAME -->` and the next
    `<!-- /generated -->` replaced by block; PageError when the markers are missing."""
    begin = BEGIN.format(name=name)
    start = text.find(begin)
    if start < 0:
        raise PageError(f"{where}: no {begin} marker (the generated block goes between it "
                        f"and {END})")
    body = start + len(begin)
    stop = text.find(END, body)
    if stop < 0:
        raise PageError(f"{where}: {begin} has no closing {END}")
    return text[:body] + "\n" + block.strip("\n") + "\n" + text[stop:]


def write_block(path: Path, name: str, block: str) -> None:
    """Rewrite the block NAME of a hand-written file, atomically."""
    path = Path(path)
    if not path.is_file():
        raise PageError(f"{path}: missing (it holds the {BEGIN.format(name=name)} block)")
    write_text(replace_block(path.read_text(), name, block, str(path)), path)


def write_page(path: Path, text: str) -> None:
    write_text(re.sub(r"\n{3,}", "\n\n", text.strip("\n")) + "\n", Path(path))


def run_dirs_of(*experiments: Experiment | None) -> list[Path]:
    return sorted({Path(d) for e in experiments if e is not None
                   for d in pd.unique(e.runs.run_dir)})
