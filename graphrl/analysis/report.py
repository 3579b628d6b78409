"""`graphrl report`: the generated pages.

- `results`: docs/results.md (the paper's Figures 2, 3(a), 3(b), 4 and 5: figure, table,
  claims with verdicts) and the README's block between `<!-- generated:results -->` and
  `<!-- /generated -->`. Every experiment it needs must be there (`make figures`).
- `extras`: docs/extras.md (the ablation, the classic world, 1800 s, ...: each section only
  where its runs are) and the table of docs/additions.md between
  `<!-- generated:additions -->` and `<!-- /generated -->`.

Pages, blocks and figures (PNG) are written atomically (a temp file, then a rename). The
figures of a page are drawn from the same runs as its tables, into the page's directory.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from graphrl.analysis import claims as cl
from graphrl.analysis.additions import additions_block
from graphrl.analysis.experiments import (
    Experiment,
    MissingRuns,
    combine,
    final_gap,
    load,
    paired,
    paired_effect,
)
from graphrl.analysis.pages import (
    TABLE_NOTE,
    Claim,
    PageError,
    claims_list,
    claims_table,
    fmt_gap,
    k_of_n,
    optimum_line,
    results_table,
    run_dirs_of,
    stamp,
    write_block,
    write_page,
)

try:
    from graphrl.files import read_json
except ImportError:  # pragma: no cover - before graphrl.files existed
    from graphrl.analysis.results import read_json

SEEDS = range(10)  # each figure of the paper: "average over 10 trials"
TaskOf = Callable[[Path], object]  # a run directory -> its task (the hidden world too)
Warn = Callable[[str], None]

FIG3B_NAMES = {"none": "`graph`, deterministic", "noise": "`graph`, 10 % velocity noise",
               "unknown_goal": "`graph`, unknown goal (V̂ ≡ 0)"}


@dataclass
class Context:
    runs: Path                       # the experiments' directory (outputs/experiments)
    out: Path                        # the pages' directory (docs)
    normalise: Callable | None = None
    task_of: TaskOf | None = None    # None: the claims that need the task are not evaluated
    warn: Warn | None = None
    draw: bool = True                # draw the figures (tests may skip them)
    repo: Path | None = None         # the git checkout (None: the one holding the runs)
    cache: Path | None = None        # where the optimal routes of Fig. 2 are kept
    presets: Callable[[], dict] | None = None  # the agent presets' composed additions
    progress: Warn | None = None     # told what is being done (a page takes a minute or more)
    loaded: dict = field(default_factory=dict)

    def experiment(self, name: str, seeds=SEEDS, required: bool = False) -> Experiment | None:
        key = (name, tuple(seeds) if seeds is not None else None)
        if key not in self.loaded:
            self.say(f"reading the runs of {name}")
            try:
                self.loaded[key] = load(self.runs / name, name, seeds=seeds,
                                        normalise=self.normalise, warn=self.warn)
            except MissingRuns as why:
                if required:
                    raise PageError(f"{why}: run `graphrl train -m experiment={name}` "
                                    "(or `make figures`) first") from None
                self.loaded[key] = None
        return self.loaded[key]

    def note(self, message: str) -> None:
        if self.warn is not None:
            self.warn(message)

    def say(self, message: str) -> None:
        if self.progress is not None:
            self.progress(message)


# --- figures -------------------------------------------------------------------------

def _png(fig, path: Path) -> None:
    from graphrl.analysis.plots import save_figure

    save_figure(fig, path)


def curves(ctx: Context, exp: Experiment, stem: str, title: str,
           statistic: str = "mean") -> list[str]:
    """STEM.png (return) and STEM_gap.png (log gap) of the experiment's curves."""
    if not ctx.draw:
        return []
    from matplotlib import rc_context

    from graphrl.analysis.plots import STYLE, agent_curves, curves_figure, gap_figure
    from graphrl.planners_known_map import KNOWN_MAP

    runs = exp.runs[~exp.runs.agent.astype(str).str.contains(KNOWN_MAP, regex=False)]
    c = agent_curves(runs, statistic)
    names = []
    with rc_context(STYLE):
        for name, make in ((f"{stem}.png", curves_figure), (f"{stem}_gap.png", gap_figure)):
            _png(make(c, title), ctx.out / name)
            names.append(name)
    return names


def graph_picture(ctx: Context, task, run_dir: Path, stem: str, title: str) -> list[str]:
    """Fig. 2's panels (a 2-D task) or Fig. 4's arm (the arm) as STEM.png."""
    if not ctx.draw:
        return []
    from matplotlib import rc_context

    from graphrl.analysis.plots import STYLE

    with rc_context(STYLE):
        if task.prior.dim == 3:
            from graphrl.analysis.arm_plots import arm_figure

            fig = arm_figure(task, run_dir, title)
        else:
            from graphrl.analysis.graph_plots import graph_figure

            fig = graph_figure(task, run_dir, title)
        _png(fig, ctx.out / f"{stem}.png")
    return [f"{stem}.png"]


def _images(names: list[str], prefix: str = "") -> str:
    return "\n".join(f"![{n.removesuffix('.png')}]({prefix}{n})" for n in names)


def _task_of(ctx: Context, run_dir: Path):
    """(task, None) or (None, why not)."""
    if ctx.task_of is None:
        return None, "the run's task was not built (no task builder given)"
    try:
        return ctx.task_of(run_dir), None
    except Exception as err:  # noqa: BLE001 - one line in the page, the rest still written
        first = (str(err).strip().splitlines() or [type(err).__name__])[0]
        return None, f"the run's task could not be built: {first}"


def _guarded(what: str, make: Callable[[], list[Claim]], texts: list[str],
             why: str | None) -> list[Claim]:
    """The claims `make` computes; each not evaluated, saying why, where that fails."""
    if why is None:
        try:
            return make()
        except Exception as err:  # noqa: BLE001 - a broken table: one line in the page
            why = f"{what}: {(str(err).strip().splitlines() or [type(err).__name__])[0]}"
    return [cl.not_evaluated(t, "—", why) for t in texts]


FIG2_TEXTS = ["(a) The agent directs its initial exploration towards the goal, avoiding "
              "regions of negative reward", "The upper left part is avoided",
              "(b) At the first goal the agent knows a coarse path",
              "(c) The agent refines the graph, adding nodes in relevant regions",
              "The path is almost optimal and avoids all puddles"]
FIG4_TEXTS = ["The solution trajectory reaches the goal, avoiding the obstacles",
              "The centre of mass stays inside the neutral zone",
              "The trajectory takes the narrow passage"]


# --- the results page ----------------------------------------------------------------

@dataclass
class Section:
    key: str
    title: str
    intro: str
    images: list[str]
    table: str
    short_table: str
    optimum: str
    claims: list[Claim]
    readme_image: str | None = None

    def markdown(self, prefix: str = "") -> str:
        return "\n\n".join(p for p in [
            f"## {self.title}", self.intro, _images(self.images, prefix), self.table,
            self.optimum, claims_table(self.claims)] if p)

    def readme(self, prefix: str) -> str:
        image = f"![{self.key}]({prefix}{self.readme_image})" if self.readme_image else ""
        return "\n\n".join(p for p in [f"### {self.title}", self.short_table, image,
                                        claims_list(self.claims)] if p)


def fig2_section(ctx: Context) -> Section:
    exp = ctx.experiment("fig2", required=True)
    run_dir = Path(exp.runs.run_dir.iloc[0])
    task, why = _task_of(ctx, run_dir)
    images = graph_picture(ctx, task, run_dir, "fig2", "Maze puddle world, seed 0 (Fig. 2)") \
        if task is not None else []
    claims = _guarded("Fig. 2", lambda: _fig2_claims(ctx, exp, run_dir, task), FIG2_TEXTS,
                      why)
    return Section("fig2", f"Figure 2: the adaptive state graph on the maze ({_scope(exp)})",
                   "The graph agent (`agent=graph`) on `puddle_maze` (`experiment=fig2`): the "
                   "graph early on, when the goal is first reached, and at the end; the "
                   "greedy path in red. Puddles shaded by depth (hidden from the agent).",
                   images, results_table(exp), results_table(exp, short=True),
                   optimum_line(exp), claims, images[0] if images else None)


def _scope(exp: Experiment) -> str:
    """How many seeds (per curve) and what training budget the runs had."""
    n = sorted(set(int(x) for x in exp.summary.n_seeds))
    ends = exp.runs.groupby("run_dir").training_time.max()
    seeds = (f"seed {int(exp.runs.seed.iloc[0])}" if n == [1] else
             f"{n[0]} seeds" if len(n) == 1 else f"{n[0]}-{n[-1]} seeds")
    return f"{seeds}, {float(ends.median()):.0f} s"


def _fig2_claims(ctx: Context, exp: Experiment, run_dir: Path, task) -> list[Claim]:
    config = read_json(run_dir / "run.json").get("config", {})
    task_cfg = config.get("task", {}) if isinstance(config, dict) else {}
    delta = task_cfg.get("controller_delta") or cl.GRAZE
    return cl.fig2(exp, run_dir, task, route=cached_route(ctx, task, task_cfg),
                   penalty=task_cfg.get("penalty"), delta=float(delta))


def cached_route(ctx: Context, task, task_cfg: dict) -> np.ndarray:
    """The optimal route of a task config (half a minute or more), cached in ctx.cache by
    the config's fingerprint, where `graphrl placement` finds it too."""
    from graphrl.analysis.placement import cached_route as route

    return route(task, task_cfg, ctx.cache, ctx.say, ctx.note)


def fig3a_section(ctx: Context, name: str = "fig3a", title: str | None = None) -> Section:
    exp = ctx.experiment(name, required=(name == "fig3a"))
    images = curves(ctx, exp, name, title or f"Maze puddle world, {_scope(exp)} (Fig. 3a)")
    return Section(name, title or "Figure 3(a): the graph agent against PS, uniform graphs "
                   f"and TD (maze, {_scope(exp)})",
                   f"`experiment={name}`: every agent on `{exp.tasks()[0]}`, seeds 0-9; curves: "
                   f"{CURVES_NOTE.format(statistic='mean')} (the paper: average over 10 "
                   "trials).", images, results_table(exp), results_table(exp, short=True),
                   optimum_line(exp), cl.fig3a(exp), images[-1] if images else None)


def fig3b_section(ctx: Context, name: str = "fig3b", title: str | None = None) -> Section:
    exp = ctx.experiment(name, required=(name == "fig3b"))
    images = curves(ctx, exp, name, title or f"Maze: noise and unknown goal, {_scope(exp)} "
                    "(Fig. 3b)")
    return Section(name, title or "Figure 3(b): movement noise and an unknown goal (maze, "
                   f"{_scope(exp)})",
                   f"`experiment={name}`: `graph` deterministic, with 10 % velocity noise "
                   "(feedback controller, 10 evaluation rollouts) and with no V̂; every gap "
                   "is to the deterministic optimum. Evaluated every 5 episodes (Fig. 3(a) "
                   "also every 10 s of training), so its times are read more coarsely: the "
                   "deterministic row trains exactly as Fig. 3(a)'s `graph` (the same graphs, "
                   "the same final gap), its first goal seen at a later evaluation.", images,
                   results_table(exp, names=FIG3B_NAMES),
                   results_table(exp, names=FIG3B_NAMES, short=True), optimum_line(exp),
                   cl.fig3b(exp), images[-1] if images else None)


def fig4_section(ctx: Context) -> Section:
    exp = ctx.experiment("fig5", required=True)
    arm = exp.subset(lambda r: (r.group == "graph_arm") & (r.seed == 0))
    if arm.runs.empty:
        raise PageError(f"{ctx.runs / 'fig5'}: no completed run graph_arm_s0 (Fig. 4)")
    run_dir = Path(arm.runs.run_dir.iloc[0])
    task, why = _task_of(ctx, run_dir)
    images = graph_picture(ctx, task, run_dir, "fig4", "3-link arm: the learned motion, "
                           "seed 0 (Fig. 4)") if task is not None else []
    claims = _guarded("Fig. 4", lambda: cl.fig4(arm, run_dir, task), FIG4_TEXTS, why)
    return Section("fig4", f"Figure 4: the arm's learned motion ({_scope(arm)})",
                   "`graph_arm` seed 0 of `experiment=fig5`: the final greedy motion among "
                   "the obstacles (left) and its centre of mass against the neutral zone and "
                   "the support polygon (right).", images, results_table(arm),
                   results_table(arm, short=True), optimum_line(arm), claims,
                   images[0] if images else None)


def fig5_section(ctx: Context, name: str = "fig5") -> Section:
    exp = ctx.experiment(name, required=True)
    images = curves(ctx, exp, name, f"3-link arm, {_scope(exp)} (Fig. 5)", statistic="median")
    return Section(name, f"Figure 5: the graph agent against PS on the 3-link arm "
                   f"({_scope(exp)})",
                   "`experiment=fig5`: `graph_arm` and PS on four grids, seeds 0-9; curves: "
                   f"{CURVES_NOTE.format(statistic='median')} (the median: a seed that has "
                   "just found the goal, far from the optimum, does not pull it).", images,
                   results_table(exp), results_table(exp, short=True), optimum_line(exp),
                   cl.fig5(exp), images[-1] if images else None)


CURVES_NOTE = ("{statistic} over the seeds whose greedy policy reaches the goal at that time, "
               "with a 95 % bootstrap band; the panel below shows the share of the seeds that "
               "do (a return that misses the goal is cut off by the episode time and is never "
               "averaged in)")

CLAIMS_NOTE = (
    "Each claim is the paper's (Section 5), decided by the criterion in its row, with the "
    "thresholds of `graphrl/analysis/claims.py`; **holds** / **does not hold** is computed "
    "from the runs, never typed in. \"Never\" in a time: some seed did not get there, "
    "counted as infinitely late in a median over all seeds.")


def results(ctx: Context, readme: Path | None) -> list[Path]:
    sections = [fig2_section(ctx), fig3a_section(ctx), fig3b_section(ctx), fig4_section(ctx),
                fig5_section(ctx)]
    exps = [ctx.experiment(n) for n in ("fig2", "fig3a", "fig3b")] + [
        ctx.experiment("fig5")]
    st = stamp(run_dirs_of(*exps), ctx.repo)
    holds = sum(c.holds is True for s in sections for c in s.claims)
    total = sum(c.holds is not None for s in sections for c in s.claims)
    missing = sum(c.holds is None for s in sections for c in s.claims)
    tally = f"{holds} of the {total} claims evaluated hold" + (
        f" ({missing} could not be evaluated)" if missing else "")
    page = "\n\n".join([
        "# Results: the paper's figures, from the runs",
        "Generated by `graphrl report results` at the end of `make figures` from the runs "
        f"under `{ctx.runs}/`; do not edit by hand. `make figures` re-creates it (finished "
        "runs are kept), `graphrl report results` rewrites it from the runs as they are.",
        st.markdown(),
        f"Of the paper's claims below, {tally}, each by the criterion in its row.",
        TABLE_NOTE, CLAIMS_NOTE,
        *[s.markdown() for s in sections]])
    path = ctx.out / "results.md"
    write_page(path, page)
    written = [path]
    if readme is not None:
        rel = _relative(ctx.out, readme.parent)
        block = "\n\n".join([
            f"Generated from the runs by `make figures` (`graphrl report results`); the full "
            f"tables, every criterion and the provenance are in [{rel}results.md]"
            f"({rel}results.md). Of the paper's claims, {tally}.",
            *[s.readme(rel) for s in sections]])
        write_block(readme, "results", block)
        written.append(readme)
    return written


def _relative(target: Path, base: Path) -> str:
    try:
        rel = Path(target).resolve().relative_to(Path(base).resolve())
        return "" if str(rel) == "." else f"{rel.as_posix()}/"
    except ValueError:
        return f"{Path(target).resolve().as_posix()}/"


# --- the extras page -----------------------------------------------------------------

def _absent(ctx: Context, name: str, what: str) -> str:
    return f"*Not run: no completed runs under `{ctx.runs / name}` ({what}).*"


def ablation_table(exp: Experiment, task: str) -> str:
    lines = ["| entry | seeds | reach the goal | their final gap %, median [95 % CI] | "
             "against `none`: change in "
             "final gap, median [95 % CI] (points) | better / same / worse than `none` | "
             "nodes |", "|---|---|---|---|---|---|---|"]
    for label in _ablation_order(exp.labels(task)):
        r = exp.row(label, task)
        cells = [f"`{label}`", str(int(r.n_seeds)), k_of_n(int(r.n_reached_goal),
                                                          int(r.n_seeds)),
                 fmt_gap(*final_gap(exp, label, task))]
        if label == "none" or not exp.has("none", task):
            cells += ["(the reference)" if label == "none" else "—", "—"]
        else:
            e = paired_effect(paired(exp, label, "none", task))
            cells += ([_paired_change(e), _paired_counts(e)] if e["n"]
                      else ["no common seeds", "—"])
        cells.append(f"{r.n_nodes_median:.0f}")
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def _paired_change(e: dict) -> str:
    """The median change over the seeds on which both reach the goal, and how many those are."""
    if not e["n_both"]:
        return "no seed on which both reach the goal"
    both = "" if e["n_both"] == e["n"] else f" (the {e['n_both']} seeds both reach the goal)"
    return f"{e['median']:+.2f} [{e['lo']:+.2f}, {e['hi']:+.2f}]{both}"


def _paired_counts(e: dict) -> str:
    neither = f", neither reaches the goal on {e['neither']}" if e["neither"] else ""
    return f"{e['better']} / {e['same']} / {e['worse']} (of {e['n']}{neither})"


def _ablation_order(labels: list[str]) -> list[str]:
    head = [x for x in ("none", "paper") if x in labels]
    return head + sorted(x for x in labels if x not in head)


def extras(ctx: Context, additions: Path | None) -> list[Path]:
    parts, used = [], []

    abl = ctx.experiment("ablation")
    parts.append("## The ablation: what each addition buys (`experiment=ablation`)")
    if abl is None:
        parts.append(_absent(ctx, "ablation", "`graphrl train -m experiment=ablation`"))
    else:
        used.append(abl)
        parts.append(
            "`none` is `agent=graph` with every addition; `paper` is `agent=graph_paper` "
            "(Algorithm 1 as written); each `no_<addition>` switches one addition of `graph` "
            "off (`graphrl/conf/ablation/`), `epsilon` runs line 13 with graph_paper's "
            "ε = 0.05. The change is seed by seed (the entry's final gap minus `none`'s on the "
            "same seed): positive means worse without the addition; better / same / worse "
            "counts the seeds on which the entry ends below, equal to (bit-identical runs), or "
            "above `none`.")
        for task in abl.tasks():
            parts += [f"### `{task}`", ablation_table(abl, task), optimum_line(abl, task)]

    parts.append("## Where the nodes are: Fig. 2's claims over the ablation's seeds")
    if abl is None:
        parts.append(_absent(ctx, "ablation", "its `paper` and `none` runs are measured here"))
    else:
        parts += placement(ctx, abl)

    parts.append("## Fig. 3 on the classic puddle world")
    for name, maker, title in (
            ("fig3a_classic", fig3a_section, "Fig. 3(a)'s comparison on `puddle` (10 seeds, "
             "900 s)"),
            ("fig3b_classic", fig3b_section, "Fig. 3(b)'s variants on `puddle` (10 seeds, 900 s)")):
        exp = ctx.experiment(name)
        if exp is None:
            parts += [f"### {title}", _absent(ctx, name, f"`graphrl train -m experiment={name}`")]
            continue
        used.append(exp)
        s = maker(ctx, name, title)
        parts.append(s.markdown().replace("## ", "### ", 1))

    long = ctx.experiment("fig3b_unknown_long")
    det = ctx.experiment("fig3b")
    parts.append("## The unknown goal with a longer budget (`experiment=fig3b_unknown_long`)")
    if long is None or det is None:
        parts.append(_absent(ctx, "fig3b_unknown_long", "and `fig3b`, its known-goal reference"))
    else:
        used += [long]
        both = combine("unknown_long", long, det.subset(lambda r: r.group == "none"))
        images = curves(ctx, both, "fig3b_unknown_long",
                        f"Maze: unknown goal ({_scope(long)}) against the known goal")
        parts += ["The unknown goal given a longer budget, against the known goal's "
                  "runs of Fig. 3(b): does it ultimately reach the same level?",
                  _images(images), results_table(both, names={
                      "none": f"`graph`, known goal (`fig3b`, {_scope(det)})",
                      "unknown_goal": f"`graph`, unknown goal ({_scope(long)})"}),
                  claims_table(cl.unknown_goal(long, det))]

    parts.append("## Near-optimal with a longer budget (`experiment=near_optimal`)")
    near = ctx.experiment("near_optimal", seeds=None)
    if near is None:
        parts.append(_absent(ctx, "near_optimal", "`graphrl train -m experiment=near_optimal`"))
    else:
        used.append(near)
        parts.append(f"`graph` and `graph_paper` on both worlds with a longer budget "
                     f"({_scope(near)}): the exploration schedules end at episode 150, which "
                     "the maze's runs of Fig. 3 do not reach. Worst / median: the worst "
                     "seed's final gap over the median.")
        more = ctx.experiment("near_optimal_seeds10_19", seeds=None)
        if more is None:
            parts.append("*More seeds: not run (`graphrl train -m experiment=near_optimal "
                         "'seed=range(10,20)' hydra.sweep.dir=outputs/experiments/"
                         "near_optimal_seeds10_19`).*")
        else:
            used.append(more)
        for exp in (near, more):
            if exp is None:
                continue
            seeds = f"seeds {int(exp.runs.seed.min())}-{int(exp.runs.seed.max())}"
            for task in exp.tasks():
                parts += [f"### `{task}`, {seeds}", results_table(exp, task),
                          _worst(exp, task)]
        images = curves(ctx, near, "near_optimal", f"graph against graph_paper ({_scope(near)})",
                        statistic="median")
        parts.append(_images(images))

    eps = ctx.experiment("graph_paper_epsilon", seeds=None)
    parts.append("## Algorithm 1 as written: the choice of ε (`experiment=graph_paper_epsilon`)")
    if eps is None:
        parts.append(_absent(ctx, "graph_paper_epsilon",
                             "`graphrl train -m experiment=graph_paper_epsilon`"))
    else:
        used.append(eps)
        parts.append(f"`agent=graph_paper` with each ε of line 13 ({_scope(eps)} per ε and "
                     "task); the preset's ε is the one `graphrl/conf/agent/graph_paper.yaml` "
                     "names.")
        for task in eps.tasks():
            parts += [f"### `{task}`", results_table(eps, task)]

    parts.append("## The arm over 20 seeds (`experiment=fig5`, `graph_arm`, seeds 0-19)")
    arm = ctx.experiment("fig5", seeds=None)
    arm = arm.subset(lambda r: r.group == "graph_arm") if arm is not None else None
    if arm is None or arm.runs.empty or arm.runs.seed.max() < 10:
        parts.append(f"*Not run: `{ctx.runs / 'fig5'}` holds no `graph_arm` seeds beyond 9 "
                     "(`graphrl train -m experiment=fig5 agent=graph_arm 'seed=range(10,20)'`).*")
    else:
        used.append(arm)
        rows = combine("arm20", arm.subset(lambda r: r.seed < 10).relabel("seeds 0-9"),
                       arm.subset(lambda r: r.seed >= 10).relabel("seeds 10-19"),
                       arm.relabel("all seeds"))
        parts += ["`graph_arm` on fresh seeds, beside Fig. 5's seeds 0-9.",
                  results_table(rows, names={x: f"`graph_arm`, {x}" for x in rows.labels()}),
                  optimum_line(arm)]

    parts.append("## Known-map planners, not learners (`experiment=known_map`)")
    km = ctx.experiment("known_map", seeds=None)
    if km is None:
        parts.append(_absent(ctx, "known_map", "needs the optional package ompl: "
                             "`pip install 'graphrl[ompl]'`, then `make extras`"))
    else:
        from graphrl.analysis.known_map_plots import known_map_markdown

        used.append(km)
        learners = [e for e in (ctx.experiment("fig3a"), ctx.experiment("fig3a_classic"),
                                ctx.experiment("fig5")) if e is not None]
        runs = _concat(km.runs, *[e.runs for e in learners])
        parts.append(known_map_markdown(runs))

    page = "\n\n".join([
        "# Extras: our experiments beyond the paper's figures",
        "Generated by `graphrl report extras` at the end of `make extras` from the runs under "
        f"`{ctx.runs}/`; do not edit by hand. A section whose runs are absent says so. The "
        "paper's own figures are in [results.md](results.md); the additions beyond "
        "Algorithm 1 in [additions.md](additions.md).",
        stamp(run_dirs_of(*used), ctx.repo).markdown() if used else "*No runs found.*",
        TABLE_NOTE, *parts])
    path = ctx.out / "extras.md"
    write_page(path, page)
    written = [path]
    if additions is not None:
        write_block(additions, "additions", additions_block(abl, _presets(ctx)))
        written.append(additions)
    return written


def placement(ctx: Context, abl: Experiment) -> list[str]:
    """The shares of the nodes near the optimal route, in puddles and in the upper left, at
    the first goal, at fixed times and at the end, for `paper` and `none` of the ablation."""
    import pandas as pd

    from graphrl.analysis import placement as pl

    out = ["`graph_paper` (`paper`) and `graph` (`none`) of the ablation, median over the seeds. "
           "The route: the optimal route by fast marching, refined as the oracle refines its "
           "path; the last row of each table is the box's own area shares (nodes spread "
           "uniformly)."]
    for task in abl.tasks():
        dirs = [Path(d) for d in abl.table[(abl.table.task == task)
                                           & abl.table.agent.isin(["paper", "none"])].run_dir]
        if not dirs:
            continue
        built, why = _task_of(ctx, dirs[0])
        if built is None:
            out.append(f"*`{task}`: not measured: {why}.*")
            continue
        config = read_json(dirs[0] / "run.json").get("config", {})
        route = cached_route(ctx, built, config.get("task", {}) if isinstance(config, dict)
                             else {})
        p = built.prior
        rows = []
        for d in dirs:
            label = abl.table[abl.table.run_dir == str(d)].agent.iloc[0]
            rows += [r | {"agent": label} for r in pl.placement_rows(d, route, built.cost_rate)]
        out.append(pl.placement_markdown(pd.DataFrame(rows), pl.area_shares(
            route, built.cost_rate, p.lo, p.hi)).split("\n\nmedians over seeds")[0])
    return out


def _presets(ctx: Context) -> dict | None:
    """The presets' composed additions, or None (the registry's own words) if they fail."""
    if ctx.presets is None:
        return None
    try:
        return ctx.presets()
    except Exception as err:  # noqa: BLE001 - the table falls back to the registry
        ctx.note(f"warning: the agent presets could not be composed ({err}); the table's "
                 "'on in' column is the registry's")
        return None


def _worst(exp: Experiment, task: str) -> str:
    """The worst final gap over the median, among the seeds that reach the goal; the seeds
    that miss it are counted, never ranked by a gap they do not have."""
    parts = []
    for label in exp.labels(task):
        seeds = exp.seeds(label, task)
        g = seeds.gap_percent.dropna()
        missed = len(seeds) - len(g)
        also = f" ({missed} of {len(seeds)} seeds miss the goal)" if missed else ""
        if g.empty:
            parts.append(f"`{label}`: goal not reached on any seed")
            continue
        med = float(np.median(g))
        parts.append(f"`{label}`: worst seed {g.max():.2f} %, {g.max() / med:.2f}× the "
                     f"median{also}" if med > 0 else f"`{label}`: worst seed {g.max():.2f} %"
                     f"{also}")
    return "Worst / median (over the seeds reaching the goal): " + "; ".join(parts) + "."


def _concat(*frames):
    import pandas as pd

    return pd.concat([f for f in frames if f is not None and len(f)], ignore_index=True)
