"""The `graphrl` command. Hydra owns the overrides: `train` and `oracle` hand their
arguments to Hydra entry points, so `-m`, `hydra.run.dir=...` and `--cfg job` all work."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Annotated

import typer

app = typer.Typer(add_completion=False, no_args_is_help=True,
                  help="Continuous-time RL with adaptive state graphs (Neumann et al. 2007).")

PASS_THROUGH = {"allow_extra_args": True, "ignore_unknown_options": True,
                "help_option_names": []}
# Hydra flags that take a value: skip the value when collecting overrides to pre-check
_VALUE_FLAGS = {"--cfg", "-c", "--package", "-p", "--config-path", "-cp", "--config-name",
                "-cn", "--config-dir", "-cd", "--experimental-rerun"}


def fail(message: str) -> None:
    typer.echo(f"error: {message}", err=True)
    raise typer.Exit(2)


def _overrides(args: list[str]) -> tuple[list[str], list[str]]:
    """The config overrides among Hydra's arguments, and the config dirs to search too
    (`--config-dir`, `hydra.searchpath=[...]`), so a user's own configs are pre-checked."""
    out, search, flag = [], [], None
    for a in args:
        if flag is not None:
            if flag in ("--config-dir", "-cd"):
                search.append(f"file://{Path(a).resolve()}")
            flag = None
        elif a.split("=", 1)[0] in ("--config-dir", "-cd") and "=" in a:
            search.append(f"file://{Path(a.split('=', 1)[1]).resolve()}")
        elif a in _VALUE_FLAGS:
            flag = a
        elif a.startswith("hydra.searchpath="):
            search.extend(s.strip() for s in a.split("=", 1)[1].strip("[]").split(",") if s)
        elif not a.startswith("-") and not a.startswith("hydra.") and not a.startswith("hydra/"):
            out.append(a)
    return out, search


def precheck(config_name: str, args: list[str]) -> None:
    """Compose the config (first value of each sweep) and build it; one line on failure."""
    from hydra import compose, initialize_config_dir
    from hydra.core.override_parser.overrides_parser import OverridesParser

    from graphrl.app import config
    from graphrl.app.config import CONF_DIR  # registers the schemas
    from graphrl.app.main import build_run_task, check_config
    from graphrl.params import ConfigError

    if any(a in ("--help", "-h", "--hydra-help", "--info", "-i") for a in args):
        return
    try:
        overrides, search = _overrides(args)
        parsed = OverridesParser.create().parse_overrides(overrides)
        first = []
        for o in parsed:
            if o.is_sweep_override():
                value = next(iter(o.sweep_string_iterator()), None)
                first.append(f"{o.get_key_element()}={value}")
            else:
                first.append(o.input_line)
        if search:
            config.IMPORT_DIRS[:] = [s.removeprefix("file://") for s in search]  # _target_
            first.append(f"hydra.searchpath=[{','.join(search)}]")
        with initialize_config_dir(config_dir=CONF_DIR, version_base="1.3"):
            cfg = compose(config_name=config_name, overrides=first)
        if config_name == "train":
            check_config(cfg)
        else:
            from graphrl.oracle import check_task

            check_task(build_run_task(cfg))  # a task the oracle cannot solve: one line
    except ConfigError as err:
        fail(str(err))
    except Exception as err:  # Hydra/OmegaConf composition errors: one line, exit 2
        fail(_one_line(err))


def _one_line(err: BaseException) -> str:
    """Hydra's message plus its cause (which names the bad key or value), on one line."""
    parts = []
    while err is not None and len(parts) < 3:
        text = str(err).split("Config search path")[0]
        text = " ".join(line.strip() for line in text.splitlines()
                        if line.strip() and not line.strip().startswith(("full_key", "object_type",
                                                                         "reference_type")))
        if text and text not in parts and "$VALUE" not in text:
            parts.append(text)
        err = err.__cause__ or err.__context__
    return " ".join(parts)


def _hand_to_hydra(entry, name: str, args: list[str]) -> None:
    sys.argv = [f"graphrl {name}", *args]
    try:
        entry()
    except ValueError as err:  # Hydra's own command-line checks (e.g. -m with --cfg)
        fail(str(err).replace("\n", " "))


@app.command(context_settings=PASS_THROUGH)
def train(ctx: typer.Context) -> None:
    """Train an agent on a task: `graphrl train task=puddle seed=3` (Hydra overrides, -m sweeps)."""
    precheck("train", list(ctx.args))
    from graphrl.app.main import train_main

    _hand_to_hydra(train_main, "train", list(ctx.args))


@app.command(context_settings=PASS_THROUGH)
def oracle(ctx: typer.Context) -> None:
    """Optimal return of a task by second-order fast marching, with a refinement check."""
    precheck("oracle", list(ctx.args))
    from graphrl.app.main import oracle_main

    _hand_to_hydra(oracle_main, "oracle", list(ctx.args))


@app.command()
def evaluate(run_dir: Annotated[Path, typer.Argument(
        help="A finished `graphrl train` run directory.")]) -> None:
    """Re-execute a finished run's greedy policy and print its return."""
    from graphrl.app.main import evaluate_run
    from graphrl.params import ConfigError

    if not run_dir.is_dir():
        fail(f"run directory {str(run_dir)!r} does not exist")
    try:
        result, meta = evaluate_run(run_dir)
    except ConfigError as err:
        fail(str(err))
    goal = "reached" if result.reached_goal else "NOT reached"
    typer.echo(f"return {result.ret:.6f}  goal {goal}"
               f"  duration {result.duration:.4f} s  ({meta['task']}/{meta['agent']} "
               f"seed {meta['seed']})")


@app.command()
def summary(paths: Annotated[list[Path], typer.Argument(
        help="Run or sweep directories.")]) -> None:
    """Table of finished runs: final return, gap to the optimum, times to 5 % / 2 %, nodes."""
    from graphrl.analysis.summary import collect_runs, seed_table

    for p in paths:
        if not p.exists():
            fail(f"path {str(p)!r} does not exist")
    runs = collect_runs(paths)
    if runs.empty:
        fail(f"no finished runs (metrics.parquet) under: {', '.join(map(str, paths))}")
    typer.echo(seed_table(runs))


@app.command()
def plot(
    paths: Annotated[list[Path], typer.Argument(help="Run or sweep directories.")],
    out: Annotated[Path, typer.Option(help="Directory for figures and tables.")] = Path(
        "outputs/figures"),
    name: Annotated[str | None, typer.Option(
        help="File name stem (default: the single path's name, else 'curves').")] = None,
    title: Annotated[str | None, typer.Option(help="Figure title (default: none).")] = None,
    statistic: Annotated[str, typer.Option(
        help="Curve over seeds: mean, or median (robust to a seed that never reaches the "
             "goal).")] = "mean",
) -> None:
    """Learning curves (mean or median over seeds, 95 % bootstrap band) and a summary
    table per agent."""
    if statistic not in ("mean", "median"):
        fail(f"--statistic {statistic!r} is not one of: mean, median")
    for p in paths:
        if not p.exists():
            fail(f"path {str(p)!r} does not exist")
    from graphrl.analysis.plots import write_figures
    from graphrl.analysis.results import write_table, write_text
    from graphrl.analysis.summary import (
        agent_summary,
        collect_runs,
        collected_table,
        summary_markdown,
        summary_table,
    )

    runs = collect_runs(paths)
    if runs.empty:
        fail(f"no finished runs (metrics.parquet) under: {', '.join(map(str, paths))}")
    if name is None:
        name = paths[0].resolve().name if len(paths) == 1 else "curves"
    write_table(collected_table(runs), out / f"{name}_runs.parquet")
    figures = write_figures(runs, out, name, title, statistic)
    for p in paths:  # a run with graph snapshots also gets the Fig. 2 panels
        if (p / "snapshots").is_dir() and (p / "run.json").exists():
            from graphrl.analysis.graph_plots import write_graph_figure
            from graphrl.app.main import build_run_task, load_run

            cfg, meta = load_run(p)
            figures += write_graph_figure(build_run_task(cfg, label=meta["task"]), p, out,
                                          f"{name}_graph", title)
    summary = agent_summary(runs)
    markdown = summary_markdown(summary)
    write_table(summary_table(summary), out / f"{name}_summary.parquet")
    write_text(markdown + "\n", out / f"{name}_summary.md")
    typer.echo(markdown)
    typer.echo(f"\nwrote {out / name}_runs.parquet, {name}_summary.md/.parquet, "
               + ", ".join(f.name for f in figures))


@app.command()
def placement(
    paths: Annotated[list[Path], typer.Argument(help="Run or sweep directories.")],
    out: Annotated[Path, typer.Option(help="Directory for the table and figure.")] = Path(
        "outputs/figures"),
    name: Annotated[str, typer.Option(help="File name stem.")] = "placement",
) -> None:
    """Where the graph agent's nodes are (Fig. 2's claims): shares near the optimal route,
    inside puddles and in the upper left, per snapshot time, median over seeds."""
    import pandas as pd

    from graphrl.analysis import placement as pl
    from graphrl.analysis.results import write_text
    from graphrl.app.main import build_run_task, load_run

    runs = sorted({f.parent for p in paths for f in Path(p).rglob("graph_nodes.parquet")
                   if (f.parent / "run.json").exists()})
    if not runs:
        fail(f"no finished graph runs under: {', '.join(map(str, paths))}")
    rows, uniform, routes = [], {}, {}
    for run in runs:
        cfg, meta = load_run(run)
        if meta["task"] not in routes:
            task = build_run_task(cfg, label=meta["task"])
            p = task.prior
            route = pl.optimal_route(task.cost_rate, p.goal.signed_distance, p.lo, p.hi,
                                     p.start, task.blocked, in_goal=p.in_goal, v_max=p.v_max)
            routes[meta["task"]] = (route, task.cost_rate)
            uniform[meta["task"]] = pl.area_shares(*routes[meta["task"]], p.lo, p.hi)
        rows += [r | {"run_dir": str(run)} for r in pl.placement_rows(run, *routes[meta["task"]])]
    df = pd.DataFrame(rows)
    parts = [pl.placement_markdown(df[df.task == t], uniform[t]) for t in sorted(uniform)]
    markdown = "\n\n".join(parts)
    write_text(markdown + "\n", out / f"{name}_summary.md")  # `graphrl report` collects it
    df.to_parquet(out / f"{name}.parquet", index=False)
    figures = pl.write_placement_figure(df, uniform, out, name)
    typer.echo(markdown)
    typer.echo(f"\nwrote {out / name}_summary.md, .parquet, " + ", ".join(f.name for f in figures))


@app.command()
def report(
    figures: Annotated[Path, typer.Argument(help="A directory `graphrl plot` wrote into.")] = Path(
        "outputs/figures"),
) -> None:
    """Collect every experiment's summary table and figures into FIGURES/README.md."""
    if not figures.is_dir():
        fail(f"figures directory {str(figures)!r} does not exist")
    from graphrl.analysis.results import write_text

    parts = ["# Every experiment's summary\n",
             "Written by `graphrl report` (`make figures`); each table is the final "
             "evaluation of every run, mean over seeds with a 95 % bootstrap interval.\n"]
    for md in sorted(figures.glob("*_summary.md")):
        stem = md.name.removesuffix("_summary.md")
        parts.append(f"## {stem}\n")
        images = sorted(p.name for p in figures.glob(f"{stem}*.png"))
        parts.extend(f"![{name}]({name})\n" for name in images)
        parts.append(md.read_text())
    if len(parts) == 2:
        fail(f"no *_summary.md in {str(figures)!r}: run `graphrl plot` first")
    write_text("\n".join(parts), figures / "README.md")
    typer.echo(f"wrote {figures / 'README.md'}")


if __name__ == "__main__":
    app()
