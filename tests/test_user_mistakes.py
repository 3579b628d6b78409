"""A new user's mistakes, each one line with the fix and exit 2, and nothing a user made
lost: the cases of trying graphrl as a newcomer would (the missed-goal claims, the
pictures and the progress of first uses have their own tests in test_summary.py,
test_pictures.py and test_progress.py)."""

from __future__ import annotations

import dataclasses
import json
import re
import subprocess
import sys
from pathlib import Path

import pytest
from typer.testing import CliRunner

from graphrl.app.cli import app, precheck
from graphrl.app.main import run_train
from graphrl.tasks.arm import ArmTaskParams
from graphrl.tasks.puddle import PuddleTaskParams

ROOT = Path(__file__).resolve().parent.parent
GRAPHRL = str(Path(sys.executable).parent / "graphrl")


def fast(tmp_path: Path) -> list[str]:
    return ["oracle.resolutions=[51,101]", f"oracle.cache_dir={tmp_path / 'cache'}",
            "progress=false"]


def train(*args: str):
    return CliRunner().invoke(app, ["train", *args])


def one_error(result, *needles: str) -> str:
    assert result.exit_code == 2, (result.stdout, result.stderr)
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error:"), result.stderr
    for needle in needles:
        assert needle in lines[0], lines[0]
    assert "Traceback" not in result.stderr
    return lines[0]


# ---------- every mistake is one line, with the fix ----------

@pytest.mark.parametrize("args", [["--config-dir", "/no/such/dir"],
                                  ["--config-dir", "/no/such/dir", "task=mymaze"],
                                  ["--config-dir=/no/such/dir", "task=mymaze"]])
def test_a_missing_config_dir_is_named_not_the_preset(args, tmp_path):
    line = one_error(train(*args, *fast(tmp_path)), "--config-dir '/no/such/dir' does not exist")
    assert "Could not find" not in line and "HYDRA_FULL_ERROR" not in line


def test_a_run_dir_that_cannot_be_made_is_one_line(tmp_path):
    blocker = tmp_path / "a_file"
    blocker.write_text("")
    one_error(train(f"hydra.run.dir={blocker / 'run'}", *fast(tmp_path)),
              f"hydra.run.dir='{blocker / 'run'}' cannot be created")
    if Path("/proc").is_dir():
        one_error(train("hydra.run.dir=/proc/nope", *fast(tmp_path)),
                  "hydra.run.dir='/proc/nope' cannot be created")


def test_a_sweep_dir_that_cannot_be_made_is_one_line(tmp_path):
    blocker = tmp_path / "a_file"
    blocker.write_text("")
    one_error(train("-m", "seed=0,1", f"hydra.sweep.dir={blocker / 'sweep'}", *fast(tmp_path)),
              "hydra.sweep.dir=", "cannot be created")


@pytest.mark.parametrize("override, hint", [
    ("task.penalt=100", "did you mean task.penalty?"),
    ("+task.penalt=100", "did you mean task.penalty?"),
    ("agnet=graph", "did you mean agent?"),
    ("task.puddles.0.radiu=0.2", "did you mean task.puddles.0.radius?"),
    ("agent.betta=0.1", "did you mean agent.beta?"),
    ("task=puddle_maz", "did you mean task=puddle_maze"),
])
def test_a_mistyped_key_or_preset_gets_the_nearest_ones(override, hint, tmp_path):
    line = one_error(train(override, *fast(tmp_path)), hint)
    assert "To append to your config use +" not in line


@pytest.mark.parametrize("override, needle", [
    ("seed=abc", "seed=abc: 'abc' is not an integer"),
    ("task.penalty=abc", "task.penalty=abc: 'abc' is not a number"),
    ("progress=maybe", "progress=maybe: 'maybe' is not true or false"),
    ("~task.penalty", "task.penalty cannot be removed"),
    ("task.start.5=1", "index 5 is past the end of task.start"),
    ("task.puddles.5.radius=0.1", "index 5 is past the end of task.puddles"),
])
def test_a_bad_value_names_what_is_allowed(override, needle, tmp_path):
    line = one_error(train(override, *fast(tmp_path)), needle)
    assert "Error merging override" not in line


def test_a_preset_with_only_the_changed_keys_says_how_to_start_it(tmp_path):
    (tmp_path / "conf" / "task").mkdir(parents=True)
    (tmp_path / "conf" / "task" / "partial.yaml").write_text("penalty: 100\n")
    one_error(train("--config-dir", str(tmp_path / "conf"), "task=partial", *fast(tmp_path)),
              "task.kind is missing", "defaults: [puddle, _self_]")


# ---------- layouts that make no sense: refused, or warned about ----------

@pytest.mark.parametrize("override, needle", [
    ("task.penalty=1e9", "task.penalty=1e+09 makes the cost rate reach 1e+08 per second"),
    ("task=arm3 task.stability_weight=1e9", "task.stability_weight=1e+09"),
    ("task.puddles.0.radius=5", "covers both the start and the goal"),
    ("agent.schedule.t_min.start=0.001", "agent.schedule.t_min.start=0.001 is below its end"),
    ("agent.schedule.theta_exp_min.end=0.9", "agent.schedule.theta_exp_min.start=0.5 is below"),
])
def test_a_layout_or_schedule_that_makes_no_sense_is_refused(override, needle, tmp_path):
    one_error(train(*override.split(), *fast(tmp_path)), needle)


def test_a_start_inside_a_puddle_is_a_warning_once(tmp_path):
    result = train("task.start=[0.3,0.75]", *fast(tmp_path), "--cfg", "job")
    assert result.exit_code == 0, result.stderr
    warnings = [x for x in result.stderr.splitlines() if x.startswith("warning:")]
    assert len(warnings) == 1 and "task.start=[0.3, 0.75] lies inside task.puddles.0" in \
        warnings[0]


def test_a_goal_inside_a_puddle_is_a_warning(tmp_path):
    result = train("task=puddle_maze", "task.goal.center=[0.45,0.3]", "task.goal.radius=0.02",
                   *fast(tmp_path), "--cfg", "job")
    assert result.exit_code == 0, result.stderr
    assert "warning: the goal lies inside task.puddles.0" in result.stderr


def test_the_shipped_configs_raise_no_layout_warning(tmp_path):
    for task in ("puddle", "puddle_maze", "arm3", "arm3_blocked"):
        result = train(f"task={task}", *fast(tmp_path), "--cfg", "job")
        assert result.exit_code == 0 and "warning" not in result.stderr, (task, result.stderr)


# ---------- own presets in one step ----------

def _readme() -> str:
    return (ROOT / "README.md").read_text()


@pytest.mark.parametrize("name", ["my_puddle", "my_arm"])
def test_the_readme_presets_are_the_example_files_and_compose(name, tmp_path):
    text = (ROOT / "examples" / "presets" / "task" / f"{name}.yaml").read_text()
    body = "\n".join(x for x in text.splitlines() if not x.startswith("#")).strip()
    assert f"# examples/presets/task/{name}.yaml\n{body}\n```" in _readme()
    assert body.startswith("defaults: [")
    result = train("--config-dir", str(ROOT / "examples" / "presets"), f"task={name}",
                   *fast(tmp_path), "--cfg", "job")
    assert result.exit_code == 0, result.stderr


@pytest.mark.parametrize("label, cls", [("a puddle task", PuddleTaskParams),
                                        ("the arm", ArmTaskParams)])
def test_the_readme_lists_exactly_the_schema_keys(label, cls):
    text = " ".join(_readme().split())
    m = re.search(rf"Keys of {label} \(`{cls.__name__}`\): (.*?)\. ", text)
    assert m, f"README lists no keys of {label}"
    listed = re.findall(r"`(\w+)`", m.group(1))
    assert listed == [f.name for f in dataclasses.fields(cls)]


# ---------- nothing a user made is lost ----------

@pytest.fixture(scope="module")
def finished(tmp_path_factory):
    """One short finished run and the overrides that made it."""
    from hydra import compose, initialize_config_dir

    from graphrl.app.config import CONF_DIR

    root = tmp_path_factory.mktemp("finished")
    overrides = ["train.max_training_time=5", *fast(root)]
    with initialize_config_dir(config_dir=CONF_DIR, version_base="1.3"):
        cfg = compose("train", overrides=overrides)
    run_train(cfg, root / "run")
    return overrides, root / "run"


def test_training_into_a_finished_run_refuses_unless_overwrite(finished):
    overrides, run = finished
    before = (run / "metrics.parquet").read_bytes()
    one_error(train(f"hydra.run.dir={run}", *overrides),
              f"{run} holds a completed run of this config", "--overwrite")
    one_error(train(f"hydra.run.dir={run}", *overrides, "seed=1"),
              f"{run} holds a completed run of another config")
    assert (run / "metrics.parquet").read_bytes() == before


def test_an_unfinished_run_of_the_same_config_is_resumed(finished, tmp_path):
    import shutil

    overrides, run = finished
    copy = tmp_path / "run"
    shutil.copytree(run, copy)
    meta = json.loads((copy / "run.json").read_text())
    (copy / "run.json").write_text(json.dumps({**meta, "status": "interrupted"}))
    assert precheck("train", [f"hydra.run.dir={copy}", *overrides]) is None
    one_error(train(f"hydra.run.dir={copy}", *overrides, "seed=2"),
              "holds an unfinished run (interrupted) of another config")


def test_a_sweep_refuses_a_job_dir_that_holds_another_config(finished, tmp_path):
    import shutil

    overrides, run = finished
    sweep = tmp_path / "sweep"
    shutil.copytree(run, sweep / "1_graph_s1")  # seed 0's run where seed 1's job goes
    one_error(train("-m", "seed=0,1", f"hydra.sweep.dir={sweep}", *overrides),
              "job 1 (seed=1)", "holds a completed run of another config", "--overwrite")


@pytest.mark.slow
def test_a_sweep_ends_with_its_table_and_directory(tmp_path):
    sweep = tmp_path / "sweep"
    args = [GRAPHRL, "train", "-m", "seed=0,1", "train.max_training_time=5",
            f"hydra.sweep.dir={sweep}", *fast(tmp_path)]
    proc = subprocess.run(args, cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    for seed in (0, 1):
        assert re.search(rf"^\| puddle \| graph \| {seed} \|", proc.stdout, re.M), proc.stdout
    assert proc.stdout.rstrip().splitlines()[-1].startswith(f"sweep directory: {sweep}")
    again = subprocess.run(args, cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert "nothing to run" in again.stdout and f"sweep directory: {sweep}" in again.stdout


# ---------- analysis commands write next to their input, never over another's files ----------

def test_plot_writes_next_to_its_input(finished, tmp_path, monkeypatch):
    _, run = finished
    monkeypatch.chdir(tmp_path)
    result = CliRunner().invoke(app, ["plot", str(run), "--name", "mine"])
    assert result.exit_code == 0, result.stderr
    assert (run / "figures" / "mine_runs.parquet").exists()
    assert not (tmp_path / "outputs").exists()


def test_no_analysis_command_writes_over_another_s_file(finished, tmp_path):
    from graphrl.app import outputs

    _, run = finished
    out = tmp_path / "figs"
    out.mkdir()
    (out / "fig2_summary.md").write_text("placement's table\n")
    outputs.record(out, "placement", ["fig2_summary.md"])
    result = CliRunner().invoke(app, ["plot", str(run), "--out", str(out), "--name", "fig2"])
    one_error(result, "fig2_summary.md was written by `graphrl placement`", "--name or --out")
    assert (out / "fig2_summary.md").read_text() == "placement's table\n"
    again = CliRunner().invoke(app, ["plot", str(run), "--out", str(out), "--name", "mine"])
    assert again.exit_code == 0, again.stderr
    assert outputs.clash(out, "plot", ["mine_summary.md"]) is None  # its own: rewritten


def test_a_directory_of_other_files_is_not_a_run_to_overwrite(finished, tmp_path):
    overrides, _ = finished
    mine = tmp_path / "mine"
    (mine / "snapshots").mkdir(parents=True)
    (mine / "snapshots" / "notes.txt").write_text("precious\n")
    (mine / "metrics.parquet").write_text("data\n")
    one_error(train(f"hydra.run.dir={mine}", *overrides),
              f"{mine} holds files that are not a run of this config (metrics.parquet, "
              "snapshots)")
    assert (mine / "snapshots" / "notes.txt").read_text() == "precious\n"


def test_a_time_stamped_run_dir_of_the_user_is_checked_too(finished, tmp_path):
    import shutil

    overrides, run = finished
    day = tmp_path / "daily"
    stamp = subprocess.run(["date", "-u", "+%Y"], capture_output=True, text=True).stdout.strip()
    shutil.copytree(run, day / stamp)
    one_error(train("hydra.run.dir=" + str(day) + "/${now:%Y}", *overrides, "seed=2"),
              "holds a completed run of another config")


def test_overwrite_clears_the_old_run_s_tables(finished, tmp_path):
    import shutil

    overrides, run = finished
    copy = tmp_path / "run"
    shutil.copytree(run, copy)
    (copy / "figures").mkdir(exist_ok=True)
    (copy / "mine.txt").write_text("kept\n")
    assert precheck("train", [f"hydra.run.dir={copy}", *overrides, "agent=ps_coarse"],
                    overwrite=True) is None
    assert not list(copy.glob("*.parquet")) and not (copy / "run.json").exists()
    assert not (copy / "figures").exists() and (copy / "mine.txt").exists()


def test_checking_a_run_dir_makes_no_directory(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert precheck("train", fast(tmp_path)) is None  # the default, time-stamped
    assert not (tmp_path / "outputs").exists()


def test_the_pinned_sweep_dir_goes_among_the_overrides():
    from graphrl.app.cli import _with_pin

    pin = "hydra.sweep.dir='x'"
    assert _with_pin(["-m", "seed=0,1", "--config-dir", "d"], ([], pin)) == \
        ["-m", pin, "seed=0,1", "--config-dir", "d"]
    assert _with_pin(["--config-dir", "d", "-m", "seed=0,1"], ([], pin)) == \
        ["--config-dir", "d", "-m", pin, "seed=0,1"]
    assert _with_pin(["-m", "--config-dir", "d"], ([], pin)) == ["-m", pin, "--config-dir", "d"]


def test_out_into_a_run_directory_is_refused(finished, tmp_path):
    _, run = finished
    one_error(CliRunner().invoke(app, ["plot", str(run), "--out", str(run), "--name",
                                       "metrics"]),
              "is a run's own directory", f"{run / 'figures'}")


def test_too_many_pictures_are_refused(tmp_path):
    one_error(train("snapshots.every=0.001", *fast(tmp_path)),
              "snapshots.every=0.001 would keep 900000 pictures", "allowed: >= 1 s")
