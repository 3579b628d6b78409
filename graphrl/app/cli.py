"""The `graphrl` command. Hydra owns the overrides: `train` and `oracle` hand their
arguments to Hydra entry points, so `-m`, `hydra.run.dir=...` and `--cfg job` all work."""

from __future__ import annotations

import contextlib
import json
import os
import re
import signal
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated

import typer

from graphrl.app import mistakes

app = typer.Typer(add_completion=False, no_args_is_help=True,
                  help="Continuous-time RL with adaptive state graphs (Neumann et al. 2007).")


def _version(value: bool) -> None:
    if value:
        from importlib.metadata import version

        typer.echo(f"graphrl {version('graphrl')}")
        raise typer.Exit()


@app.callback()
def _main(version: Annotated[bool, typer.Option(
        "--version", callback=_version, is_eager=True,
        help="Print graphrl's version and exit.")] = False) -> None:
    """Continuous-time RL with adaptive state graphs (Neumann et al. 2007)."""

PASS_THROUGH = {"allow_extra_args": True, "ignore_unknown_options": True,
                "help_option_names": []}
# Hydra flags that take a value: skip the value when collecting overrides to pre-check
_VALUE_FLAGS = {"--cfg", "-c", "--package", "-p", "--config-path", "-cp", "--config-name",
                "-cn", "--config-dir", "-cd", "--experimental-rerun"}


def fail(message: str) -> None:
    typer.echo(f"error: {message}", err=True)
    raise typer.Exit(2)


def _overrides(args: list[str]) -> tuple[list[str], list[str], list[str]]:
    """The config overrides among Hydra's arguments, the `hydra.*` overrides, and the config
    dirs to search too (`--config-dir`, `hydra.searchpath=[...]`), so a user's own configs
    are pre-checked."""
    out, hydra_args, search, flag = [], [], [], None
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
        elif a.startswith(("hydra.", "hydra/", "+hydra.", "~hydra.")):
            hydra_args.append(a)
        elif not a.startswith("-"):
            out.append(a)
    return out, hydra_args, search


@dataclass
class Job:
    """One job of a sweep, as the pre-check composed it."""

    num: int
    overrides: list[str]
    out: Path | None  # its run directory (None if it could not be resolved)
    swept: frozenset[str] = frozenset()  # the keys the sweep varies: they name the job
    completed: bool = False  # a finished run of exactly this config is there already

    @property
    def name(self) -> str:
        shown = [o for o in self.overrides if o.split("=", 1)[0] in self.swept]
        return f"job {self.num} ({' '.join(shown or self.overrides)})"


def _multirun(args: list[str]) -> bool:
    return any(a in ("-m", "--multirun") for a in args)


def _task_cfg(cfg):
    """The composed config without its `hydra` node: what the run itself sees."""
    from omegaconf import OmegaConf, open_dict

    cfg = OmegaConf.masked_copy(cfg, [k for k in cfg.keys() if k != "hydra"]) \
        if "hydra" in cfg else cfg
    with open_dict(cfg):
        cfg.pop("hydra", None)
    return cfg


def precheck(config_name: str, args: list[str],
             overwrite: bool = False) -> tuple[list[Job], str | None] | None:
    """Compose the config and build it; one line on failure. With `-m`, every job of the
    sweep (the command line's and the config's `hydra.sweeper.params`, combined as Hydra's
    sweeper combines them), then the oracle of each distinct task, once. Returns the jobs
    and the sweep dir to pin (None if fixed), or None for a single run."""
    from hydra import compose, initialize_config_dir
    from hydra.core.override_parser.overrides_parser import OverridesParser

    from graphrl.app import config
    from graphrl.app.config import CONF_DIR  # registers the schemas
    from graphrl.params import ConfigError

    if any(a in ("--help", "-h", "--hydra-help", "--info", "-i") for a in args):
        return None
    if any(a.split("=", 1)[0] in ("--shell-completion", "-sc") for a in args):
        if not any(a.split("=", 1)[0] in ("install", "uninstall", "query") for a in args):
            fail("--shell-completion needs one of install=SHELL, uninstall=SHELL or query=... "
                 "(e.g. `graphrl train --shell-completion install=bash`)")
        return None
    overrides: list[str] = []
    printing = any(a in ("--cfg", "-c") for a in args)  # --cfg only prints: nothing is made
    try:
        overrides, hydra_args, search = _overrides(args)
        extra = list(hydra_args)
        missing = mistakes.missing_config_dirs(search)
        if missing:
            fail(missing)
        if search:
            config.IMPORT_DIRS[:] = [s.removeprefix("file://") for s in search]  # _target_
            extra.append(f"hydra.searchpath=[{','.join(search)}]")
        parser = OverridesParser.create()
        parsed = parser.parse_overrides(overrides)
        if not _multirun(args):
            first = []
            for o in parsed:
                if o.is_sweep_override():
                    value = next(iter(o.sweep_string_iterator()), None)
                    first.append(f"{o.get_key_element()}={value}")
                else:
                    first.append(o.input_line)
            with initialize_config_dir(config_dir=CONF_DIR, version_base="1.3"):
                full = compose(config_name=config_name, overrides=first + extra,
                               return_hydra_config=True)
            _check(config_name, _task_cfg(full), {})
            if not printing:
                _check_run_dir(full, overwrite, runs=config_name == "train")
            return None
        with initialize_config_dir(config_dir=CONF_DIR, version_base="1.3"):
            fixed = [o.input_line for o in parsed if not o.is_sweep_override()]
            master = compose(config_name=config_name, overrides=fixed + extra,
                             return_hydra_config=True)
            # --cfg/--info only print: check every job, start nothing (no oracle)
            return _check_sweep(config_name, master, overrides, extra, compose,
                                prepare=not printing, overwrite=overwrite)
    except typer.Exit:
        raise
    except ConfigError as err:
        fail(str(err))
    except Exception as err:  # Hydra/OmegaConf composition errors: one line, exit 2
        fail(config.uncomposed_addition(config_name, overrides) or mistakes.mistyped_option(err)
             or _mistyped_key(err, config_name, overrides, extra)
             or mistakes.bad_override(err) or _one_line(err))
    return None


def _mistyped_key(err: BaseException, config_name: str, overrides: list[str],
                  extra: list[str]) -> str | None:
    """"did you mean ...?" for an override of a key the config does not have: the config
    composed without it gives the keys and groups there are."""
    from hydra import compose, initialize_config_dir
    from omegaconf import OmegaConf

    from graphrl.app.config import CONF_DIR

    m = mistakes._NO_KEY.search(str(err))
    if not m:
        return None
    rest = [o for o in overrides if o.split("=", 1)[0].lstrip("+~") != m.group(1)]
    try:
        with initialize_config_dir(config_dir=CONF_DIR, version_base="1.3"):
            full = compose(config_name=config_name, overrides=rest + extra,
                           return_hydra_config=True)
        groups = [str(g) for g in full.hydra.runtime.choices.keys()
                  if not str(g).startswith("hydra")]
        keys = mistakes.dotted_keys(OmegaConf.to_container(_task_cfg(full), resolve=False))
    except Exception:  # the rest fails as well: Hydra's message for the first
        return None
    return mistakes.mistyped_key(err, overrides, keys, groups)


def _check_run_dir(full, overwrite: bool, runs: bool) -> None:
    """A single run's directory: one that can be made, and (`runs`: a training run) that
    holds nothing the command would destroy; with --overwrite, what is there is cleared."""
    from hydra.core.hydra_config import HydraConfig
    from hydra.core.utils import setup_globals

    from graphrl.app.main import blocking_run, clear_run

    setup_globals()
    try:
        HydraConfig.instance().set_config(full)
        run_dir = str(full.hydra.run.dir)
    finally:
        HydraConfig.instance().cfg = None
    unwritable = mistakes.unwritable_dir("hydra.run.dir", run_dir)
    if unwritable:
        fail(unwritable)
    if not runs:
        return
    blocking = blocking_run(Path(run_dir), _task_cfg(full), resumes_completed=False)
    if blocking and not overwrite:
        fail(f"hydra.run.dir: {blocking}; nothing was overwritten: choose another "
             "hydra.run.dir, or add --overwrite to replace it")
    if blocking:
        clear_run(Path(run_dir))


def _check(config_name: str, cfg, tasks: dict, label: str | None = None):
    """Build the run's objects (the task once per distinct task config): ConfigError.
    `label`: the task's name (its preset), which names its oracle cache entry."""
    from graphrl.app.config import plain
    from graphrl.app.main import build_run_task, check_config

    key = json.dumps([label, *(plain(cfg.get(k)) for k in ("task", "controller", "variant"))],
                     sort_keys=True)
    new = key not in tasks
    if new:
        tasks[key] = build_run_task(cfg, label)
    if config_name == "train":
        warnings = check_config(cfg, tasks[key])
        for line in warnings if new else ():  # once per distinct task of a sweep
            typer.echo(line, err=True)
    else:
        from graphrl.oracle import check_task

        check_task(tasks[key])  # a task the oracle cannot solve: one line
    return tasks[key]


def _check_sweep(config_name: str, master, overrides: list[str], extra: list[str], compose,
                 prepare: bool = True, overwrite: bool = False):
    from hydra._internal.core_plugins.basic_sweeper import BasicSweeper
    from hydra.core.hydra_config import HydraConfig
    from hydra.core.override_parser.overrides_parser import OverridesParser
    from hydra.core.utils import setup_globals
    from omegaconf import OmegaConf, open_dict, read_write

    from graphrl.app.config import plain
    from graphrl.app.main import blocking_run, clear_run, run_completed
    from graphrl.app.run import optimal_return, task_spec
    from graphrl.params import ConfigError
    from graphrl.reachable import check_episode_time_oracle

    setup_globals()
    params = [f"{k}={v}" for k, v in (master.hydra.sweeper.params or {}).items()]
    parser = OverridesParser.create()
    every = parser.parse_overrides(params + overrides)
    swept = frozenset(o.get_key_element() for o in every if o.is_sweep_override())
    (batch,) = BasicSweeper.split_arguments(every, None)
    raw_dir = OmegaConf.to_container(master.hydra.sweep, resolve=False)["dir"]
    sweep_dir = str(master.hydra.sweep.dir)
    pin = None
    if "${" in str(raw_dir) and not set("'\"\\") & set(sweep_dir):
        # a time stamp: pin it, so the jobs go where the pre-check looked for them
        pin = f"hydra.sweep.dir='{sweep_dir}'"
        extra = [*extra, pin]
    jobs, tasks, oracles, done, composed = [], {}, {}, 0, {}
    for num, job_overrides in enumerate(batch):
        job = Job(num, list(job_overrides), None, swept)
        try:
            full = _compose_job(compose, config_name, extra, job.overrides, composed, parser)
            cfg = _task_cfg(full)
            # the job's task preset names its task (and its oracle cache entry), as in the
            # job itself; without it a sweep over `task` would look up every oracle as
            # `puddle-<key>` and compute the others again
            label = OmegaConf.select(full, "hydra.runtime.choices.task", default=None)
            task = _check(config_name, cfg, tasks, None if label is None else str(label))
        except ConfigError as err:
            fail(f"{job.name}: {err}")
        except Exception as err:
            fail(f"{job.name}: {_one_line(err)}")
        with read_write(full.hydra), open_dict(full):
            full.hydra.job.num = num
        try:
            HydraConfig.instance().set_config(full)
            job.out = Path(str(full.hydra.sweep.dir)) / str(full.hydra.sweep.subdir)
        except Exception:
            job.out = None
        finally:
            HydraConfig.instance().cfg = None
        jobs.append(job)
        if config_name != "train" or not prepare:
            continue
        blocking = None if job.out is None else blocking_run(job.out, cfg,
                                                             resumes_completed=True)
        if blocking and not overwrite:
            fail(f"{job.name}: {blocking}; nothing was overwritten: choose another "
                 "hydra.sweep.dir, or add --overwrite to replace it")
        if blocking:
            clear_run(job.out)
        if job.out is not None and run_completed(job.out, cfg):
            done += 1
            job.completed = True
        else:
            key = json.dumps([task_spec(cfg), plain(cfg.oracle)], sort_keys=True)
            oracles.setdefault(key, (job, cfg, task))
    if config_name == "train" and prepare:
        unwritable = mistakes.unwritable_dir("hydra.sweep.dir", sweep_dir)
        if unwritable:
            fail(unwritable)
    if done:
        typer.echo(f"resume: {done} of {len(jobs)} jobs already completed in {sweep_dir}: "
                   f"skipping them, running the other {len(jobs) - done}")
    if config_name == "train" and prepare:
        from graphrl.app.callbacks import SKIPPED_ENV

        os.environ[SKIPPED_ENV] = str(done)  # the progress line counts them as done
    # the oracle of each distinct task, here and once, before any job starts
    for job, cfg, task in oracles.values():
        try:
            check_episode_time_oracle(task, optimal_return(cfg, task))
        except ConfigError as err:
            fail(f"{job.name}: {err}")
    return jobs, pin, sweep_dir


def _compose_job(compose, config_name: str, extra: list[str], overrides: list[str],
                 composed: dict, parser):
    """A job's config. Jobs that differ only in the seed share one composition (Hydra's
    composition is the slow part of checking a large sweep); the seed is set on a copy."""
    import copy

    from omegaconf import OmegaConf

    seeds = [o for o in overrides if o.split("=", 1)[0] == "seed"]
    rest = tuple(o for o in overrides if o.split("=", 1)[0] != "seed")
    if len(seeds) != 1 or rest not in composed:
        full = compose(config_name=config_name, overrides=extra + list(overrides),
                       return_hydra_config=True)
        if len(seeds) == 1:
            composed[rest] = full
        return full
    full = copy.deepcopy(composed[rest])
    (seed,) = parser.parse_overrides(seeds)
    OmegaConf.update(full, "seed", seed.value(), merge=False)
    return full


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
    # the structured configs' schemas are not options a user picks (as in --help)
    return re.sub(r" \w+_schema\b", "", " ".join(parts))


def child_pids(pid: int | str = "self") -> set[int]:
    """The child processes of `pid` (Linux /proc; none elsewhere)."""
    pids = set()
    for children in Path(f"/proc/{pid}/task").glob("*/children"):
        with contextlib.suppress(OSError):
            pids.update(int(p) for p in children.read_text().split())
    return pids


def _workers() -> list[int]:
    """The joblib (loky) worker processes of this process (Linux /proc; none elsewhere)."""
    out = []
    for pid in sorted(child_pids()):
        with contextlib.suppress(OSError):
            if b"popen_loky" in Path(f"/proc/{pid}/cmdline").read_bytes():
                out.append(pid)
    return out


WORKER_GRACE = 3.0  # seconds the workers get to write what they have


def _quiet_resource_tracker() -> None:
    """Start joblib's (loky's) resource tracker now, with its stderr on /dev/null.

    It outlives the sweep by a moment and, after workers were stopped by a signal, warns
    about the semaphores it then cleans up itself (with a traceback at times): lines after
    the sweep's own last line that tell a user nothing. The launcher later finds it
    running and uses it as it is.
    """
    try:
        from joblib.externals.loky.backend import resource_tracker
    except ImportError:  # another launcher's environment: nothing to quiet
        return
    # the tracker inherits file descriptor 2 itself: point it at /dev/null while it starts
    sys.stderr.flush()
    saved = os.dup(2)
    with open(os.devnull, "w") as null:
        os.dup2(null.fileno(), 2)
        try:
            resource_tracker.ensure_running()
        finally:
            os.dup2(saved, 2)
            os.close(saved)


@contextlib.contextmanager
def _sweep_sigterm():
    """SIGTERM to a sweep's launching process: passed on to its workers first (each writes
    its metrics and run.json status: interrupted), then the sweep stops as on Ctrl-C."""
    def handler(signum, frame):
        from graphrl.app.interrupts import record

        record(signum)
        for pid in _workers():
            with contextlib.suppress(OSError):
                os.kill(pid, signal.SIGTERM)
        time.sleep(WORKER_GRACE)
        raise KeyboardInterrupt

    try:
        old = signal.signal(signal.SIGTERM, handler)
    except ValueError:  # not the main thread
        yield
        return
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, old)


def _help_without_schemas(entry) -> None:
    """Hydra's --help, without the `*_schema` entries: those are the typed schemas the
    presets extend (graphrl/app/config.py), not choices of their own."""
    import io

    buf = io.StringIO()
    with contextlib.redirect_stdout(buf), contextlib.suppress(SystemExit):
        entry()
    for line in buf.getvalue().splitlines():
        group, sep, options = line.partition(": ")
        if sep and "_schema" in options:
            kept = [o for o in options.split(", ") if not o.endswith("_schema")]
            line = f"{group}: {', '.join(kept)}"
        typer.echo(line)


def _hand_to_hydra(entry, name: str, args: list[str]) -> None:
    from graphrl.app.interrupts import interrupts

    sys.argv = [f"graphrl {name}", *args]
    sweep = _multirun(args)
    # a sweep's launcher errors reach us (not Hydra's traceback printer): one line each
    full_error = os.environ.get("HYDRA_FULL_ERROR")
    if sweep:
        os.environ["HYDRA_FULL_ERROR"] = "1"
    if any(a in ("--help", "-h") for a in args):
        _help_without_schemas(entry)
        return
    if sweep:
        _quiet_resource_tracker()
    try:
        # SIGTERM as Ctrl-C: a run writes what it has; a sweep passes it on to its jobs
        with interrupts(), (_sweep_sigterm() if sweep else contextlib.nullcontext()), \
                _mode_known(args):
            entry()
    except ValueError as err:  # Hydra's own command-line checks (e.g. -m with --cfg)
        fail(str(err).replace("\n", " "))
    except Exception as err:
        if not sweep:
            raise
        if type(err).__name__ == "TerminatedWorkerError":  # killed by the OS (memory?)
            fail("a worker process was killed (by a signal, or the system ran out of "
                 "memory); the sweep stopped: re-run the same command to resume it "
                 "(completed jobs are skipped)")
        fail(_one_line(err))
    except KeyboardInterrupt:  # a sweep's launching process, or a run not yet started
        typer.echo("interrupted: the sweep stopped; re-run the same command to resume it "
                   "(completed jobs are skipped)" if _multirun(args) else
                   "interrupted: before the run started; nothing written", err=True)
        from graphrl.app.interrupts import exit_code

        raise typer.Exit(exit_code()) from None
    finally:
        if sweep:
            if full_error is None:
                os.environ.pop("HYDRA_FULL_ERROR", None)
            else:
                os.environ["HYDRA_FULL_ERROR"] = full_error


# what can make Hydra's `hydra.mode` other than unset: the override itself, or configs from
# elsewhere (graphrl's own set no mode: tests/test_config.py)
_MODE_SOURCES = ("hydra.mode", "hydra.searchpath")
_CONFIG_FLAGS = ("--config-dir", "-cd", "--config-path", "-cp", "--config-name", "-cn")


def _override_keys(args: list[str]) -> list[str]:
    """The key each argument overrides (`+a.b=1` and `~a.b` -> `a.b`)."""
    return [a.split("=", 1)[0].lstrip("+~") for a in args]


@contextlib.contextmanager
def _mode_known(args: list[str]):
    """Hydra composes the whole config once only to read `hydra.mode` (`Hydra.get_mode`),
    then again to run it. None of graphrl's configs sets the mode, so for a single run
    whose arguments name no mode and no other configs the answer is known (unset, which
    Hydra's own composition returns too) and that composition is skipped: 0.15-0.3 s of
    every run's start."""
    from hydra._internal.hydra import Hydra

    keys = _override_keys(args)
    if (_multirun(args) or any(k in _MODE_SOURCES for k in keys)
            or any(a.startswith(_CONFIG_FLAGS) for a in args)
            or not callable(getattr(Hydra, "get_mode", None))):
        yield
        return
    original = Hydra.get_mode
    Hydra.get_mode = lambda self, config_name, overrides: None
    try:
        yield
    finally:
        Hydra.get_mode = original


def report_jobs(jobs: list[Job]) -> None:
    """After a sweep: one line per job that did not complete, and exit 2 if any."""
    from graphrl.analysis.results import COMPLETED, run_status
    from graphrl.files import RunFileError, read_json

    failed = 0
    for job in jobs:
        if job.out is None:
            continue
        try:
            meta = read_json(job.out / "run.json")
        except RunFileError as err:
            meta = {"status": "failed", "error": f"no result ({err})"}
        if run_status(meta) != COMPLETED:
            failed += 1
            reason = meta.get("error") or f"status: {run_status(meta)}"
            typer.echo(f"error: {job.name} failed: {reason}", err=True)
    if failed:  # re-running the same command redoes only these
        raise typer.Exit(2)


def _with_pin(args: list[str], checked) -> list[str]:
    """The arguments with the pinned sweep dir among the overrides: Hydra's parser takes
    overrides only before its first flag that follows them (`... --config-dir DIR`)."""
    if not (checked and checked[1]):
        return list(args)
    flag = None
    for i, a in enumerate(args):
        if flag is None and not a.startswith("-"):
            return [*args[:i], checked[1], *args[i:]]  # before the first override
        flag = a if a in _VALUE_FLAGS and flag is None else None
    at = next(i for i, a in enumerate(args) if a in ("-m", "--multirun")) + 1
    return [*args[:at], checked[1], *args[at:]]


@app.command(context_settings=PASS_THROUGH)
def train(ctx: typer.Context) -> None:
    """Train an agent on a task: `graphrl train task=puddle seed=3` (Hydra overrides, -m
    sweeps). A run directory that holds a run is never overwritten unless --overwrite."""
    args = [a for a in ctx.args if a != OVERWRITE]
    checked = precheck("train", args, overwrite=OVERWRITE in ctx.args)
    from graphrl.app.main import train_main

    if checked and checked[0] and all(job.completed for job in checked[0]):
        # a resumed sweep with nothing left: launching it would only skip every job
        typer.echo("nothing to run: every job of the sweep has completed")
        sweep_table(Path(checked[2]))
        return
    _hand_to_hydra(train_main, "train", _with_pin(args, checked))
    if checked and not any(a in ("--cfg", "-c") for a in args):
        try:
            report_jobs(checked[0])
        finally:
            sweep_table(Path(checked[2]))


# `graphrl train --overwrite ...`: may replace a run of another config (or a completed run
# given as hydra.run.dir); taken off before Hydra sees the arguments
OVERWRITE = "--overwrite"


def sweep_table(sweep_dir: Path) -> None:
    """The end of a sweep: its table (as `graphrl summary DIR` prints it) and where it is."""
    from graphrl.analysis.summary import collect_runs, seed_table
    from graphrl.app.upgrade import upgraded_config

    try:
        runs = collect_runs([sweep_dir], False, warn=lambda message: None,
                            normalise=upgraded_config)
    except Exception:  # a broken run is reported by `graphrl summary` itself
        runs = None
    if runs is not None and not runs.empty:
        typer.echo("\n" + seed_table(runs))
    typer.echo(f"\nsweep directory: {sweep_dir}  (table again: graphrl summary {sweep_dir})")


@app.command(context_settings=PASS_THROUGH)
def oracle(ctx: typer.Context) -> None:
    """Optimal return of a task by second-order fast marching, with a refinement check."""
    checked = precheck("oracle", list(ctx.args))
    from graphrl.app.main import oracle_main

    _hand_to_hydra(oracle_main, "oracle", _with_pin(list(ctx.args), checked))


@app.command()
def evaluate(run_dir: Annotated[Path, typer.Argument(
        help="A finished `graphrl train` run directory.")]) -> None:
    """Re-execute a finished run's greedy policy and print its return."""
    from graphrl.app.main import evaluate_run
    from graphrl.params import ConfigError

    if run_dir.is_file():  # `graphrl evaluate run/run.json`: the run it belongs to
        if run_dir.name != "run.json":
            fail(f"{str(run_dir)!r} is a file: give a run directory (or its run.json)")
        run_dir = run_dir.parent
    if not run_dir.is_dir():
        fail(f"run directory {str(run_dir)!r} does not exist")
    try:
        result, meta = evaluate_run(run_dir)
    except ConfigError as err:
        fail(str(err))
    typer.echo(f"return {result.ret:.6f}  {_evaluated_goal(result, meta)}"
               f"  duration {result.duration:.4f} s  ({meta['task']}/{meta['agent']} "
               f"seed {meta['seed']})")


def _evaluated_goal(result, meta: dict) -> str:
    """`goal reached  gap 1.23 %` (against the run's optimum, where run.json has it), or
    `goal not reached`: a return cut off by the episode time has no gap."""
    from graphrl.analysis.results import NOT_REACHED, gap_percent_of

    if not result.reached_goal:
        return NOT_REACHED
    optimum = (meta.get("oracle") or {}).get("optimal_return")
    if not isinstance(optimum, (int, float)):
        return "goal reached"
    return f"goal reached  gap {float(gap_percent_of(result.ret, optimum)):.2f} %"


INCLUDE_UNFINISHED = typer.Option(
    "--include-unfinished", help="Also interrupted and unfinished runs (their metrics so far).")


def _collect(paths: list[Path], include_unfinished: bool):
    """The runs under paths, grouped; one line naming a broken file given as a run."""
    from graphrl.analysis.summary import collect_runs
    from graphrl.app.progress import ticker
    from graphrl.app.upgrade import upgraded_config
    from graphrl.params import ConfigError

    for p in paths:
        if not p.exists():
            fail(f"path {str(p)!r} does not exist")
    tick = ticker("reading runs", "read")  # hundreds of runs take half a minute

    def normalise(config: dict) -> dict:
        tick()
        return upgraded_config(config)
    try:
        runs = collect_runs(paths, include_unfinished,
                            warn=lambda message: typer.echo(message, err=True),
                            normalise=normalise)
    except ConfigError as err:
        fail(str(err))
    if runs.empty:
        fail(f"no finished runs (metrics.parquet) under: {', '.join(map(str, paths))}")
    return runs


# what `graphrl plot --name NAME` writes (besides one NAME_graph_RUN / NAME_final_RUN per
# run when several runs are given)
PLOT_FILES = ("_runs.parquet", "_summary.md", "_summary.parquet", ".png", ".pdf", "_gap.png",
              "_gap.pdf", "_graph.png", "_graph.pdf", "_final.png", "_final.pdf")


def _run_figures(draw, runs: list[Path], out: Path, stem: str, title: str | None,
                 include_unfinished: bool) -> list[Path]:
    """`draw(task, run, out, stem, title)` for each run: one file per run when several are
    given (they would overwrite one another), named after the run (and its parent where
    two runs share a name). A run that cannot be drawn is skipped with a warning."""
    from graphrl.app.main import build_run_task, load_run
    from graphrl.params import ConfigError

    names = [p.name for p in runs]
    figures = []
    for p in runs:
        label = p.name if names.count(p.name) == 1 else f"{p.parent.name}_{p.name}"
        try:
            cfg, meta = load_run(p, unfinished_ok=include_unfinished)
            figures += draw(build_run_task(cfg, label=meta["task"]), p, out,
                            stem if len(runs) == 1 else f"{stem}_{label}", title)
        except ConfigError as err:
            typer.echo(f"warning: no {stem.rpartition('_')[2]} figure of {p}: {err}", err=True)
    return figures


OUT = typer.Option("--out", help="Directory for the figures and tables (default: figures/ "
                                  "inside the one run or sweep directory given, else inside "
                                  "the directory that holds all the paths).")


def _claim_out(out: Path | None, paths: list[Path], command: str, names: list[str]) -> Path:
    """The output directory (next to the input unless --out), refusing in one line to
    write over a file another analysis command wrote there."""
    from graphrl.app import outputs

    out = outputs.default_out(out, paths)
    clash = outputs.clash(out, command, names)
    if clash:
        fail(clash)
    return out


@app.command()
def summary(paths: Annotated[list[Path], typer.Argument(
        help="Run or sweep directories.")],
        include_unfinished: Annotated[bool, INCLUDE_UNFINISHED] = False) -> None:
    """Table of finished runs: final return, gap to the optimum ("goal not reached" for a
    run whose final policy misses it), times to the goal, to 5 % and to 2 %, nodes and wall
    time; then the median per task and agent over the runs that reach the goal."""
    from graphrl.analysis.summary import seed_table

    runs = _collect(paths, include_unfinished)
    typer.echo(seed_table(runs))


@app.command()
def plot(
    paths: Annotated[list[Path], typer.Argument(help="Run or sweep directories.")],
    out: Annotated[Path | None, OUT] = None,
    name: Annotated[str | None, typer.Option(
        help="File name stem (default: the single path's name, else 'curves').")] = None,
    title: Annotated[str | None, typer.Option(help="Figure title (default: none).")] = None,
    statistic: Annotated[str, typer.Option(
        help="Curve over the seeds whose greedy policy reaches the goal at each time (their "
             "share in a panel below): mean, or median.")] = "mean",
    include_unfinished: Annotated[bool, INCLUDE_UNFINISHED] = False,
) -> None:
    """Learning curves (mean or median over the seeds at the goal, 95 % bootstrap band, and
    the share of seeds at the goal) and a summary table per agent; for each run given
    itself, its final graph and greedy path over the world (NAME_final), and the graph at
    its snapshots (NAME_graph, Fig. 2)."""
    if statistic not in ("mean", "median"):
        fail(f"--statistic {statistic!r} is not one of: mean, median")
    for p in paths:
        if not p.exists():
            fail(f"path {str(p)!r} does not exist")
    from graphrl.analysis.plots import write_figures
    from graphrl.analysis.summary import (
        agent_summary,
        collected_table,
        summary_markdown,
        summary_table,
    )
    from graphrl.files import write_table, write_text

    runs = _collect(paths, include_unfinished)
    if name is None:
        name = paths[0].resolve().name if len(paths) == 1 else "curves"
    out = _claim_out(out, paths, "plot", [f"{name}{end}" for end in PLOT_FILES])
    write_table(collected_table(runs), out / f"{name}_runs.parquet")
    figures = write_figures(runs, out, name, title, statistic)
    plotted = set(runs.run_dir)
    # a run with graph snapshots also gets the Fig. 2 panels; each its own file when
    # several runs are given (they overwrote one another). Agents without a graph (PS, TD)
    # keep a first-goal snapshot too, of their own tables: no panels for them
    snapshot_runs = [p for p in paths if (p / "snapshots").is_dir()
                     and (p / "graph_nodes.parquet").exists()
                     and (p / "run.json").exists() and str(p) in plotted]
    from graphrl.analysis.final_plots import write_final_figure
    from graphrl.analysis.graph_plots import write_graph_figure

    figures += _run_figures(write_graph_figure, snapshot_runs, out, f"{name}_graph", title,
                            include_unfinished)
    # and every run given as a path: its final graph (or its greedy path) over the world
    final_runs = [p for p in paths if (p / "best_path.parquet").exists()
                  and (p / "run.json").exists() and str(p) in plotted]
    figures += _run_figures(write_final_figure, final_runs, out, f"{name}_final", title,
                            include_unfinished)
    summary = agent_summary(runs)
    markdown = summary_markdown(summary)
    write_table(summary_table(summary), out / f"{name}_summary.parquet")
    write_text(markdown + "\n", out / f"{name}_summary.md")
    from graphrl.app import outputs

    outputs.record(out, "plot", [f"{name}_runs.parquet", f"{name}_summary.md",
                                 f"{name}_summary.parquet", *(f.name for f in figures)])
    typer.echo(markdown)
    typer.echo(f"\nwrote {out / name}_runs.parquet, {name}_summary.md/.parquet, "
               + ", ".join(f.name for f in figures))


@app.command()
def animate(
    run_dir: Annotated[Path, typer.Argument(
        help="A finished run of a graph agent (with snapshots/, kept by default).")],
    out: Annotated[Path | None, typer.Option(
        help="Directory for the animation (default: RUN/figures).")] = None,
    name: Annotated[str, typer.Option(help="File name stem.")] = "graph",
    fps: Annotated[float, typer.Option(help="Frames (snapshots) per second.")] = 2.0,
    dpi: Annotated[int, typer.Option(help="Resolution: pixels per inch of a 4.2 x 3.8 in "
                                          "frame.")] = 100,
    fmt: Annotated[str, typer.Option("--format", help="gif, or mp4 (needs ffmpeg).")] = "gif",
) -> None:
    """The graph's growth as an animation: one frame per snapshot, then the final graph
    (nodes coloured by value, the greedy path, the puddles; the arm's motion for the arm)."""
    from graphrl.agents import AGENTS, agent_kind
    from graphrl.analysis.animation import AnimationError, check_format, write_animation
    from graphrl.app import config
    from graphrl.app.main import build_run_task, load_run
    from graphrl.params import ConfigError

    if not fps > 0 or not dpi > 0:
        fail(f"--fps {fps:g} and --dpi {dpi} must be > 0")
    if not run_dir.is_dir():
        fail(f"run directory {str(run_dir)!r} does not exist")
    path = _claim_out(out, [run_dir], "animate", [f"{name}.{fmt}"]) / f"{name}.{fmt}"
    try:
        check_format(fmt)
        cfg, meta = load_run(run_dir)
        if agent_kind(config.agent_params(cfg)) is not AGENTS["graph"]:
            fail(f"{run_dir} is a run of agent {meta['agent']!r}, which grows no graph: "
                 "`graphrl animate` draws a graph agent's growth (`graphrl plot` draws any "
                 "run's greedy path)")
        n = write_animation(build_run_task(cfg, label=meta["task"]), run_dir, path, fps, dpi,
                            fmt)
    except (AnimationError, ConfigError) as err:
        fail(str(err))
    from graphrl.app import outputs

    outputs.record(path.parent, "animate", [path.name])
    typer.echo(f"wrote {path} ({n} frames, {path.stat().st_size / 1024:.0f} KB)")


@app.command(name="known-map")
def known_map(
    paths: Annotated[list[Path], typer.Argument(
        help="Known-map planner runs (experiment=known_map) and the learning runs to "
             "compare with (e.g. outputs/experiments/fig3a).")],
    out: Annotated[Path | None, OUT] = None,
    name: Annotated[str, typer.Option(help="File name stem.")] = "known_map",
    title: Annotated[str | None, typer.Option(help="Figure title (default: none).")] = None,
) -> None:
    """Known-map planners (not learners): return against planning time, with the optimum
    and the graph agent's final return as lines, and their table."""
    from graphrl.analysis.known_map_plots import (
        has_planner_runs,
        known_map_markdown,
        write_known_map,
    )
    from graphrl.files import write_text

    runs = _collect(paths, include_unfinished=False)
    if not has_planner_runs(runs):
        fail(f"no known-map planner runs (agent=ompl_*) under: {', '.join(map(str, paths))}")
    from graphrl.app import outputs

    out = _claim_out(out, paths, "known-map", [f"{name}_summary.md", f"{name}.png"])
    figures = write_known_map(runs, out, name, title)
    markdown = known_map_markdown(runs)
    write_text(markdown + "\n", out / f"{name}_summary.md")  # `graphrl report` collects it
    outputs.record(out, "known-map", [f"{name}_summary.md", *(f.name for f in figures)])
    typer.echo(markdown)
    typer.echo(f"\nwrote {out / name}_summary.md, " + ", ".join(f.name for f in figures))


@app.command()
def placement(
    paths: Annotated[list[Path], typer.Argument(help="Run or sweep directories.")],
    out: Annotated[Path | None, OUT] = None,
    name: Annotated[str, typer.Option(help="File name stem.")] = "placement",
) -> None:
    """Where the graph agent's nodes are (Fig. 2's claims): shares near the optimal route,
    inside puddles and in the upper left, per snapshot time, median over seeds."""
    import pandas as pd

    from graphrl.analysis import placement as pl
    from graphrl.app import outputs
    from graphrl.app.main import build_run_task, load_run
    from graphrl.app.progress import Steps
    from graphrl.files import write_table, write_text
    from graphrl.params import ConfigError

    runs = sorted({f.parent for p in paths for f in Path(p).rglob("graph_nodes.parquet")
                   if (f.parent / "run.json").exists()})
    if not runs:
        fail(f"no finished graph runs under: {', '.join(map(str, paths))}")
    out = _claim_out(out, paths, "placement", [f"{name}_summary.md", f"{name}.parquet",
                                               f"{name}.png"])
    rows, uniform, routes = [], {}, {}
    with Steps("placement", len(runs)) as steps:
        for run in runs:
            steps.step(str(run))
            try:
                cfg, meta = load_run(run)
            except ConfigError as err:
                fail(str(err))
            if meta["task"] not in routes:
                task = build_run_task(cfg, label=meta["task"])
                p = task.prior
                # the route of a task config is computed once (a minute), then read
                stored = meta.get("config")
                task_cfg = stored.get("task", {}) if isinstance(stored, dict) else {}
                route = pl.cached_route(task, task_cfg, pl.ROUTE_CACHE, steps.note)
                routes[meta["task"]] = (route, task.cost_rate)
                uniform[meta["task"]] = pl.area_shares(*routes[meta["task"]], p.lo, p.hi)
            rows += [r | {"run_dir": str(run)}
                     for r in pl.placement_rows(run, *routes[meta["task"]])]
    df = pd.DataFrame(rows)
    parts = [pl.placement_markdown(df[df.task == t], uniform[t]) for t in sorted(uniform)]
    markdown = "\n\n".join(parts)
    write_text(markdown + "\n", out / f"{name}_summary.md")  # `graphrl report` collects it
    write_table(pl.placement_table(df), out / f"{name}.parquet")
    figures = pl.write_placement_figure(df, uniform, out, name)
    outputs.record(out, "placement", [f"{name}_summary.md", f"{name}.parquet",
                                      *(f.name for f in figures)])
    typer.echo(markdown)
    typer.echo(f"\nwrote {out / name}_summary.md, .parquet, " + ", ".join(f.name for f in figures))


@app.command()
def gaps(
    paths: Annotated[list[Path], typer.Argument(help="Run or sweep directories.")],
    out: Annotated[Path | None, OUT] = None,
    name: Annotated[str, typer.Option(help="File name stem.")] = "gap_split",
    panels: Annotated[int, typer.Option(help="Runs drawn in the figure (the first ones).")] = 2,
) -> None:
    """Where the last percent goes: each run's gap to the optimum split into node placement
    (removed by optimising its path within the same route) and route (what is left)."""
    import pandas as pd
    import pyarrow as pa

    from graphrl.analysis import gap_split as gs
    from graphrl.analysis.gap_split import GAP_SCHEMA
    from graphrl.analysis.plots import save_png_pdf
    from graphrl.app.main import build_run_task, load_run
    from graphrl.app.progress import Steps
    from graphrl.files import read_json, read_parquet, write_table, write_text
    from graphrl.params import ConfigError

    runs = sorted({f.parent for p in paths for f in Path(p).rglob("best_path.parquet")
                   if (f.parent / "run.json").exists() and f.parent.name != "first_goal"
                   and "snapshots" not in f.parent.parts})
    if not runs:
        fail(f"no finished runs under: {', '.join(map(str, paths))}")
    out = _claim_out(out, paths, "gaps", [f"{name}_summary.md", f"{name}.parquet",
                                          f"{name}.png"])
    rows, drawn, tasks = [], [], {}
    for run in Steps("gaps", len(runs)).over(runs):  # each run's path refined: seconds
        try:
            cfg, meta = load_run(run)
            info = read_json(run / "run.json")
            table = read_parquet(run / "best_path.parquet").to_pandas()
        except ConfigError as err:
            fail(str(err))
        if not info.get("reached_goal"):
            typer.echo(f"warning: skipping {run}: its greedy path does not reach the goal",
                       err=True)
            continue
        if meta["task"] not in tasks:
            tasks[meta["task"]] = build_run_task(cfg, label=meta["task"])
        task = tasks[meta["task"]]
        path = table[[c for c in table.columns if c.startswith("x")]].to_numpy()
        split, corridor = gs.split_gap(task, path, float(info["final_return"]),
                                       float(info["oracle"]["optimal_return"]))
        rows.append({"run_dir": str(run), "task": meta["task"], "agent": meta["agent"],
                     "seed": int(meta["seed"]), "final_return": split.agent_return,
                     "corridor_return": split.corridor_return,
                     "optimal_return": split.optimal_return, "gap_percent": split.gap_percent,
                     "placement_percent": split.placement_percent,
                     "route_percent": split.route_percent})
        if len(drawn) < panels and task.prior.dim == 2:
            drawn.append((f"{meta['task']}/{meta['agent']} seed {meta['seed']}", task, path,
                          corridor, split))
    if not rows:
        fail("no run whose greedy path reaches the goal")
    df = pd.DataFrame(rows)
    lines = ["| task | agent | seed | final return | gap % | placement % | route % |",
             "|---|---|---|---|---|---|---|"]
    lines += [f"| {r.task} | {r.agent} | {r.seed} | {r.final_return:.4f} | "
              f"{r.gap_percent:.2f} | {r.placement_percent:.2f} | {r.route_percent:.2f} |"
              for r in df.itertuples()]
    for (task, agent), g in df.groupby(["task", "agent"]):
        lines.append(f"| **{task}** | **{agent}** | median of the {len(g)} that reach the "
                     "goal | | "
                     f"{g.gap_percent.median():.2f} | {g.placement_percent.median():.2f} | "
                     f"{g.route_percent.median():.2f} |")
    markdown = "\n".join(lines)
    out.mkdir(parents=True, exist_ok=True)
    write_text(markdown + "\n", out / f"{name}_summary.md")
    write_table(pa.Table.from_pandas(df, schema=GAP_SCHEMA, preserve_index=False),
                out / f"{name}.parquet")
    written = []
    if drawn:
        written = [p.name for p in save_png_pdf(gs.gap_split_figure(drawn), out, name)]
    from graphrl.app import outputs

    outputs.record(out, "gaps", [f"{name}_summary.md", f"{name}.parquet", *written])
    typer.echo(markdown)
    typer.echo(f"\nwrote {out / name}_summary.md, .parquet" +
               "".join(f", {w}" for w in written))


@app.command()
def report(
    page: Annotated[str, typer.Argument(
        help="results: the paper's figures (docs/results.md and the README's generated "
             "block); extras: ours (docs/extras.md and the table of docs/additions.md).")
    ] = "results",
    runs: Annotated[Path, typer.Option(help="The experiments' run directories.")] = Path(
        "outputs/experiments"),
    out: Annotated[Path, typer.Option(help="Directory of the page and its PNG figures.")] = Path(
        "docs"),
    readme: Annotated[str, typer.Option(
        help="results: the file whose <!-- generated:results --> block is rewritten "
             "('none': no file).")] = "README.md",
    additions: Annotated[str, typer.Option(
        help="extras: the file whose <!-- generated:additions --> block is rewritten "
             "('none': no file).")] = "docs/additions.md",
    figures: Annotated[bool, typer.Option(help="Draw the pages' figures.")] = True,
) -> None:
    """Write a results page from the runs: every table, figure and verdict on the paper's
    claims computed from the run directories, stamped with the commit, the runs' dates,
    CPU, numpy and BLAS (atomically: a temp file, then a rename)."""
    if page not in ("results", "extras"):
        fail(f"page {page!r} is not one of: results, extras")
    if not runs.is_dir():
        fail(f"run directory {str(runs)!r} does not exist: run `make figures` first")
    from graphrl.analysis import report as rp
    from graphrl.analysis.pages import PageError
    from graphrl.app.main import build_run_task, load_run
    from graphrl.app.progress import Notes
    from graphrl.app.upgrade import upgraded_config
    from graphrl.params import ConfigError

    def task_of(run_dir: Path):
        cfg, meta = load_run(run_dir)
        return build_run_task(cfg, label=meta["task"])

    def presets() -> dict:
        """Each agent preset's `agent.additions` as `graphrl train` composes it."""
        from hydra import compose, initialize_config_dir
        from hydra.core.global_hydra import GlobalHydra
        from omegaconf import OmegaConf

        from graphrl.analysis.additions import PRESETS
        from graphrl.app.main import CONF_DIR

        GlobalHydra.instance().clear()
        found = {}
        with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
            for name in PRESETS:
                task = ["task=arm3"] if name == "graph_arm" else []
                cfg = compose("train", overrides=[*task, f"agent={name}"])
                found[name] = OmegaConf.to_container(cfg.agent.get("additions") or {},
                                                     resolve=False)
        return found

    notes = Notes("report")  # a page takes a minute or more: what it is reading, computing
    ctx = rp.Context(runs, out, normalise=upgraded_config, task_of=task_of,
                     warn=lambda message: typer.echo(message, err=True), draw=figures,
                     cache=Path("outputs/.cache/route"), presets=presets, progress=notes)
    target = None if (readme if page == "results" else additions) == "none" else Path(
        readme if page == "results" else additions)
    try:
        out.mkdir(parents=True, exist_ok=True)
        written = (rp.results(ctx, target) if page == "results" else rp.extras(ctx, target))
    except (PageError, ConfigError) as err:
        fail(str(err))
    finally:
        notes.close()
    typer.echo("wrote " + ", ".join(map(str, written)))


def main() -> None:
    """The `graphrl` console script: the app, then, for anything but a sweep, an exit that
    skips the interpreter's teardown.

    When a command returns, its results are written and closed; what is left of the
    process is the teardown of numba's compiled code, about 0.3 s of every run (a fifth
    of a short run's start-up). So output and log handlers are flushed and the process
    ends at once with the command's exit code. A sweep (`-m`, or a `hydra.mode=` override)
    exits normally: its pool of worker processes is shut down at exit. An exception
    propagates as usual. Run as `python -m graphrl.app.cli` (under a profiler, say), the
    process exits normally.
    """
    try:
        app()
    except SystemExit as done:
        args = sys.argv[1:]
        if _multirun(args) or "hydra.mode" in _override_keys(args):
            raise  # a sweep (or one asked for by its mode): exit normally
        code = done.code
        if code is not None and not isinstance(code, int):
            print(code, file=sys.stderr)  # as the interpreter would print it
            code = 1
        import logging

        logging.shutdown()
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(code or 0)


if __name__ == "__main__":
    # `python -m graphrl.app.cli` exits normally: a profiler wrapping it writes its report
    # at exit
    app()
