"""The learned graph as a picture: picture snapshots kept by default (without changing any
result), `graphrl plot` drawing a run's final graph or greedy path, `graphrl animate`
writing the graph's growth as a GIF, and their one-line errors."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pandas as pd
import pyarrow as pa
import pytest
from hydra import compose, initialize_config_dir
from PIL import Image
from typer.testing import CliRunner

from graphrl.app.cli import app
from graphrl.app.config import CONF_DIR, SnapshotConfig
from graphrl.app.snapshots import picture_tables, picture_times

PNG = b"\x89PNG\r\n\x1a\n"


def invoke(*args: str):
    return CliRunner().invoke(app, list(args))


def one_line_error(result) -> str:
    assert result.exit_code == 2, (result.stdout, result.stderr)
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), result.stderr
    return lines[0]


def _train(root: Path, name: str, *overrides: str) -> Path:
    from graphrl.app.main import run_train

    with initialize_config_dir(config_dir=CONF_DIR, version_base="1.3"):
        cfg = compose("train", overrides=["oracle.resolutions=[51,101]", "progress=false",
                                          f"oracle.cache_dir={root / 'cache'}", *overrides])
    run_train(cfg, root / name)
    return root / name


@pytest.fixture(scope="module")
def runs(tmp_path_factory) -> dict[str, Path]:
    """Tiny runs on puddle: the graph agent with the default snapshots (a picture every
    10 s here), the same without any, and prioritized sweeping."""
    root = tmp_path_factory.mktemp("pictures")
    return {"graph": _train(root, "graph", "train.max_training_time=40", "snapshots.every=10"),
            "bare": _train(root, "bare", "train.max_training_time=40", "snapshots.every=null",
                           "snapshots.first_goal=false"),
            "ps": _train(root, "ps", "agent=ps_coarse", "train.max_training_time=20")}


# ---- snapshots kept by default


def test_the_default_keeps_pictures_and_the_first_goal():
    with initialize_config_dir(config_dir=CONF_DIR, version_base="1.3"):
        cfg = compose("train")
    assert cfg.snapshots.every is not None and cfg.snapshots.first_goal
    # a modest rate: about a dozen frames over the default budget
    assert 8 <= cfg.train.max_training_time / cfg.snapshots.every <= 16


def test_picture_times_every_step_before_the_end_graph_agents_only():
    snaps = SnapshotConfig(times=[20.0], first_goal=True, every=10.0)
    assert picture_times(snaps, 50.0, graph_agent=True) == [10.0, 30.0, 40.0]  # 20: full
    assert picture_times(snaps, 50.0, graph_agent=False) == []
    assert picture_times(SnapshotConfig([], True, None), 50.0, graph_agent=True) == []


def test_snapshots_every_must_be_positive(compose_cfg):
    from graphrl.app.main import check_config
    from graphrl.params import ConfigError

    with pytest.raises(ConfigError, match="snapshots.every"):
        check_config(compose_cfg("snapshots.every=0"))


def test_a_picture_keeps_the_nodes_and_traversed_edges_only():
    nodes = pa.table({"node": [0, 1], "x0": [0.1, 0.2], "x1": [0.3, 0.4],
                      "in_goal": [False, True], "value": [-1.0, 0.0],
                      "value_exp": [-1.0, 0.0], "path_value": [-1.0, 0.0]})
    edges = pa.table({"src": [0, 1, 0], "dst": [1, 0, 0], "reward": [-0.1, -0.1, 0.0],
                      "visited": [True, False, True], "n_visits": [1, 0, 2]})
    cut = picture_tables({"graph_nodes": nodes, "graph_edges": edges,
                          "graph_targets": pa.table({"x0": [0.5]})})
    assert set(cut) == {"graph_nodes", "graph_edges"}
    assert cut["graph_nodes"].column_names == ["node", "x0", "x1", "in_goal", "value"]
    assert cut["graph_edges"].to_pydict() == {"src": [0, 0], "dst": [1, 0],
                                              "visited": [True, True]}


@pytest.mark.slow
def test_pictures_are_written_and_change_no_result(runs):
    snaps = runs["graph"] / "snapshots"
    pictures = sorted(d.name for d in snaps.iterdir() if d.name != "first_goal")
    assert pictures == ["t10", "t20", "t30"]
    for name in pictures:
        meta = json.loads((snaps / name / "snapshot.json").read_text())
        assert meta["picture"] and meta["training_time"] >= float(name[1:])
        assert pd.read_parquet(snaps / name / "graph_edges.parquet").visited.all()
        assert not (snaps / name / "graph_targets.parquet").exists()
    assert not (runs["bare"] / "snapshots").exists()
    assert not (runs["ps"] / "snapshots" / "t10").exists()  # not a graph agent: no pictures
    # snapshots roll out on their own generator: every table is the same without them
    for table in sorted(p.name for p in runs["bare"].glob("*.parquet")):
        a, b = (pd.read_parquet(r / table) for r in (runs["graph"], runs["bare"]))
        cols = [c for c in a.columns if "wall" not in c]
        pd.testing.assert_frame_equal(a[cols], b[cols])


@pytest.mark.slow
def test_a_run_from_before_the_pictures_still_counts_as_completed(runs, tmp_path):
    from graphrl.app.main import load_run, run_completed

    old = tmp_path / "old"
    shutil.copytree(runs["bare"], old)
    shutil.rmtree(old / ".hydra", ignore_errors=True)  # load from run.json's config
    meta = json.loads((old / "run.json").read_text())
    del meta["config"]["snapshots"]["every"]  # written before the key existed
    (old / "run.json").write_text(json.dumps(meta))
    cfg, _ = load_run(old)
    assert cfg.snapshots.every is None  # it took no pictures
    with initialize_config_dir(config_dir=CONF_DIR, version_base="1.3"):
        today = compose("train", overrides=[
            "oracle.resolutions=[51,101]", "progress=false", "train.max_training_time=40",
            f"oracle.cache_dir={meta['config']['oracle']['cache_dir']}"])
    assert today.snapshots.every is not None  # the default now takes pictures
    assert run_completed(old, today)  # ... which changes no result: a re-run skips it


# ---- graphrl plot: the final graph, or the greedy path


def _is_png(path: Path, min_bytes: int = 10_000) -> bool:
    return path.read_bytes()[:8] == PNG and path.stat().st_size > min_bytes


@pytest.mark.slow
def test_plot_draws_the_final_graph_and_the_panels(runs, tmp_path):
    result = invoke("plot", str(runs["graph"]), "--out", str(tmp_path), "--name", "g")
    assert result.exit_code == 0, result.stderr
    assert _is_png(tmp_path / "g_final.png") and (tmp_path / "g_final.pdf").exists()
    assert _is_png(tmp_path / "g_graph.png")
    assert "g_final.png" in result.stdout


@pytest.mark.slow
def test_plot_draws_the_greedy_path_of_an_agent_without_a_graph(runs, tmp_path):
    result = invoke("plot", str(runs["ps"]), "--out", str(tmp_path), "--name", "p")
    assert result.exit_code == 0, result.stderr
    assert _is_png(tmp_path / "p_final.png")
    assert not (tmp_path / "p_graph.png").exists()


def test_the_figure_panels_are_the_asked_for_snapshots_and_one_early_picture(tmp_path):
    from graphrl.analysis.graph_plots import figure_frames, frames

    for name, t, picture in (("t10", 11.0, True), ("first_goal", 15.0, False),
                             ("t20", 21.0, True), ("t30", 31.0, True)):
        (tmp_path / "snapshots" / name).mkdir(parents=True)
        (tmp_path / "snapshots" / name / "snapshot.json").write_text(
            json.dumps({"training_time": t, "picture": picture}))
    (tmp_path / "run.json").write_text(json.dumps({"training_time": 40.0}))
    assert [f.path.name for f in frames(tmp_path)][:-1] == ["t10", "first_goal", "t20", "t30"]
    assert [f.path.name for f in figure_frames(tmp_path)] == ["t10", "first_goal",
                                                              tmp_path.name]


# ---- the arm: drawn from hand-made tables (its oracle is too slow for a unit test)


def _arm_run(root: Path, snapshots: int = 2) -> Path:
    """A run directory of the arm with a graph and a greedy path, and its snapshots."""
    from graphrl.files import write_table
    from graphrl.training import Rollout

    rng = np.random.default_rng(0)

    def tables(where: Path, n: int) -> None:
        q = rng.uniform(-1.0, 1.0, size=(n, 3))
        write_table(pa.table({"node": np.arange(n), "x0": q[:, 0], "x1": q[:, 1],
                              "x2": q[:, 2], "in_goal": np.zeros(n, bool),
                              "value": -rng.uniform(0, 2, n)}), where / "graph_nodes.parquet")
        write_table(pa.table({"src": [0], "dst": [1], "visited": [True]}),
                    where / "graph_edges.parquet")
        states = [np.zeros(3), np.array([0.3, -0.2, 0.4]), np.array([0.6, -0.4, 0.7])]
        write_table(Rollout(-1.0, True, 0.5, states=states, rewards=[-0.5, -0.5],
                            times=[0.25, 0.5]).table(), where / "best_path.parquet")

    run = root / "arm"
    for k in range(snapshots):
        where = run / "snapshots" / f"t{10 * (k + 1)}"
        tables(where, 20 * (k + 1))
        (where / "snapshot.json").write_text(json.dumps(
            {"training_time": 10.0 * (k + 1), "return": -1.5, "reached_goal": True,
             "picture": True}))
    tables(run, 80)
    (run / "run.json").write_text(json.dumps({"training_time": 30.0, "final_return": -1.0,
                                              "reached_goal": True, "task": "arm3",
                                              "agent": "graph_arm", "seed": 0}))
    return run


def test_the_arm_s_final_figure_and_animation(compose_cfg, tmp_path):
    from graphrl.analysis.animation import write_animation
    from graphrl.analysis.final_plots import write_final_figure
    from graphrl.app.main import build_run_task

    task = build_run_task(compose_cfg("task=arm3"), label="arm3")
    run = _arm_run(tmp_path)
    png, pdf = write_final_figure(task, run, tmp_path / "figs", "arm")
    assert _is_png(png) and pdf.exists()
    gif = tmp_path / "figs" / "arm.gif"
    assert write_animation(task, run, gif, fps=4, dpi=40) == 3
    with Image.open(gif) as im:
        assert im.n_frames > 1


# ---- graphrl animate


@pytest.mark.slow
def test_animate_writes_a_gif_in_the_run_directory(runs, tmp_path):
    result = invoke("animate", str(runs["graph"]), "--dpi", "40")
    assert result.exit_code == 0, result.stderr
    gif = runs["graph"] / "figures" / "graph.gif"
    with Image.open(gif) as im:
        assert im.format == "GIF" and im.n_frames > 1
        # the snapshots (three pictures, maybe the first goal) and the end
        assert im.n_frames >= 4
    assert not list(gif.parent.glob(".*tmp*"))  # written atomically: no temp file left
    result = invoke("animate", str(runs["graph"]), "--out", str(tmp_path), "--name", "m",
                    "--fps", "4", "--dpi", "40")
    assert result.exit_code == 0, result.stderr
    assert (tmp_path / "m.gif").stat().st_size > 1000


def test_animate_a_missing_run_is_one_line(tmp_path):
    assert "does not exist" in one_line_error(invoke("animate", str(tmp_path / "nothing")))


@pytest.mark.slow
def test_animate_errors_are_one_line(runs, tmp_path, monkeypatch):
    line = one_line_error(invoke("animate", str(runs["bare"])))
    assert "no snapshots" in line and "snapshots.every" in line  # and how to get them
    line = one_line_error(invoke("animate", str(runs["ps"])))
    assert "ps_coarse" in line and "grows no graph" in line
    line = one_line_error(invoke("animate", str(runs["graph"]), "--format", "avi"))
    assert "--format" in line
    from matplotlib import animation

    monkeypatch.setattr(animation.writers, "is_available", lambda name: False)
    line = one_line_error(invoke("animate", str(runs["graph"]), "--format", "mp4"))
    assert "ffmpeg" in line and "--format gif" in line
    assert not (runs["graph"] / "figures" / "graph.mp4").exists()
