"""`graphrl plot`: collected runs, learning-curve figures, the per-agent summary table."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pyarrow.parquet as pq
import pytest

from graphrl.analysis.plots import step_resample
from graphrl.analysis.results import COLLECTED_SCHEMA, SUMMARY_SCHEMA, metrics_table
from graphrl.analysis.summary import bootstrap_mean_ci, collect_runs, seed_table
from graphrl.files import write_table

GRAPHRL = str(Path(sys.executable).parent / "graphrl")
OPT = -1.2


def graphrl(*args: str, cwd: Path) -> subprocess.CompletedProcess:
    return subprocess.run([GRAPHRL, *args], cwd=cwd, capture_output=True, text=True,
                          timeout=120)


def write_run(run_dir: Path, agent: str, seed: int, times, returns, wall: float,
              reached=None) -> None:
    """A run's evaluations; an evaluation reaches the goal where its return is above -20,
    unless `reached` says otherwise."""
    reached = [r > -20 for r in returns] if reached is None else reached
    rows = [{"task": "puddle", "agent": agent, "seed": seed, "episode": 5 * i,
             "training_time": float(t), "eval_return": float(r), "eval_reached_goal": hit,
             "optimal_return": OPT, "n_nodes": 10 * (i + 1), "n_edges": 40 * (i + 1),
             "wall_time": wall * (i + 1) / len(times)}
            for i, (t, r, hit) in enumerate(zip(times, returns, reached, strict=True))]
    write_table(metrics_table(rows), run_dir / "metrics.parquet")
    (run_dir / "run.json").write_text(json.dumps({"wall_time": wall, "seed": seed}))


@pytest.fixture
def sweep(tmp_path) -> Path:
    """Two agents (graph: two seeds, evaluated at different times; qlearn: one seed)."""
    root = tmp_path / "sweep"
    write_run(root / "0_graph_s0", "graph", 0, [0, 10, 20, 30], [-20, -1.5, -1.25, -1.21], 5.0)
    write_run(root / "1_graph_s1", "graph", 1, [0, 12, 25, 31], [-20, -20, -1.3, -1.23], 7.0)
    write_run(root / "2_qlearn_s0", "qlearn", 0, [0, 15, 30], [-20, -1.9, -1.8], 3.0)
    return root


@pytest.mark.slow
def test_plot_cli_writes_figures_and_tables(sweep, tmp_path):
    out = tmp_path / "figs"
    proc = graphrl("plot", str(sweep), "--out", str(out), "--name", "t", "--title", "test",
                   cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    for f in ("t.png", "t.pdf", "t_gap.png", "t_gap.pdf"):
        assert (out / f).stat().st_size > 1000, f
    assert (out / "t.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert (out / "t.pdf").read_bytes()[:5] == b"%PDF-"
    runs = pq.read_table(out / "t_runs.parquet")
    assert runs.schema.equals(COLLECTED_SCHEMA)
    assert runs.num_rows == 11 and set(runs.column("agent").to_pylist()) == {"graph", "qlearn"}
    assert len(set(runs.column("run_dir").to_pylist())) == 3
    summary = pq.read_table(out / "t_summary.parquet")
    assert summary.schema.equals(SUMMARY_SCHEMA)
    s = summary.to_pandas().set_index("agent")
    assert s.loc["graph", "n_seeds"] == 2 and s.loc["qlearn", "n_seeds"] == 1
    assert s.loc["graph", "final_return_mean"] == pytest.approx(-1.22)
    assert s.loc["graph", "gap_percent"] == pytest.approx(100 * 0.02 / 1.2)
    # within 10 %: seed 0 at 20 s, seed 1 at 25 s; within 2 %: only seed 0 (at 30 s)
    assert s.loc["graph", "time_to_10pct_median"] == pytest.approx(22.5)
    assert s.loc["graph", "n_within_2pct"] == 1
    assert s.loc["graph", "time_to_2pct_median"] == pytest.approx(30.0)
    assert np.isnan(s.loc["qlearn", "time_to_10pct_median"])
    assert np.isnan(s.loc["qlearn", "final_return_ci_half_width"])  # one seed: no CI
    assert s.loc["graph", "wall_time_median"] == pytest.approx(6.0)
    md = (out / "t_summary.md").read_text()
    assert "| puddle | graph | 2 |" in md and "22.5 (2/2)" in md and "30.0 (1/2)" in md
    assert "— (0/1)" in md
    one_seed = next(line for line in md.splitlines() if "| qlearn |" in line)
    assert "±" not in one_seed and "[" not in one_seed  # no interval printed for n = 1
    assert md.strip() in proc.stdout
    assert not list(out.glob(".*.tmp"))


@pytest.mark.slow
def test_plot_default_name_and_out(sweep, tmp_path):
    proc = graphrl("plot", str(sweep / "0_graph_s0"), cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    # next to its input: in the run's own figures/, nothing in the working directory
    assert (sweep / "0_graph_s0" / "figures" / "0_graph_s0.png").exists()
    assert not (tmp_path / "outputs").exists()
    # several paths: figures/ in the directory that holds them all
    both = graphrl("plot", str(sweep / "0_graph_s0"), str(sweep / "1_graph_s1"), cwd=tmp_path)
    assert both.returncode == 0, both.stderr
    assert (sweep / "figures" / "curves.png").exists()


@pytest.mark.slow
@pytest.mark.parametrize("make", ["missing", "empty"])
def test_plot_bad_path_exits_2_with_one_line(tmp_path, make):
    path = tmp_path / "nope"
    if make == "empty":
        path.mkdir()
    proc = graphrl("plot", str(path), "--out", str(tmp_path / "figs"), cwd=tmp_path)
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error:") and "nope" in lines[0]
    assert not (tmp_path / "figs").exists()


def test_step_resample_hand_made():
    grid = [0, 1, 2, 3, 4.9, 5, 9]
    got = step_resample([3, 1, 5], [20, 10, 30], grid)  # unsorted on purpose
    np.testing.assert_array_equal(got, [10, 10, 10, 20, 20, 30, 30])


def test_bootstrap_ci_identical_seeds_zero_width():
    mean, lo, hi = bootstrap_mean_ci(np.full((8, 5), -1.2345))
    np.testing.assert_array_equal(lo, hi)
    np.testing.assert_array_equal(mean, lo)
    m, lo1, hi1 = bootstrap_mean_ci([1.0, 2.0, 3.0, 4.0])
    assert lo1 < m == 2.5 < hi1
    assert (lo1, hi1) == bootstrap_mean_ci([1.0, 2.0, 3.0, 4.0])[1:]  # reproducible


def test_bootstrap_median_ignores_one_failed_seed():
    from graphrl.analysis.summary import bootstrap_median_ci

    finals = np.array([-1.40, -1.41, -1.39, -1.42, -1.40, -1.38, -1.43, -1.41, -1.39, -30.0])
    med, lo, hi = bootstrap_median_ci(finals)
    assert med == pytest.approx(-1.405) and lo <= med <= hi
    assert lo > -1.5                                   # one failure of ten does not move it
    assert bootstrap_mean_ci(finals)[0] < -4           # the mean is dragged by the failure
    np.testing.assert_array_equal(bootstrap_median_ci(np.full((6, 3), 2.0))[1], 2.0)


@pytest.mark.slow
def test_plot_statistic_must_be_mean_or_median(sweep, tmp_path):
    proc = graphrl("plot", str(sweep), "--out", str(tmp_path / "figs"), "--statistic", "mode",
                   cwd=tmp_path)
    assert proc.returncode == 2
    assert proc.stderr.strip().startswith("error:") and "mode" in proc.stderr
    assert not (tmp_path / "figs").exists()


def test_seed_table_median_row_says_how_many_got_there(sweep):
    table = seed_table(collect_runs([sweep]))
    graph = next(line for line in table.splitlines() if line.startswith("| **puddle** | **graph"))
    # time to 2 %: only seed 0 got there (at 30 s); time to goal: both
    assert "30.0 (1/2)" in graph and "(2/2)" in graph
    qlearn = next(line for line in table.splitlines() if "**qlearn**" in line)
    assert "— (0/1)" in qlearn


def test_collected_frame_has_run_dirs(sweep):
    runs = collect_runs([sweep])
    assert isinstance(runs, pd.DataFrame) and runs.run_dir.nunique() == 3


@pytest.mark.slow
def test_graph_snapshots_and_figure(compose_cfg, tmp_path):
    from graphrl.app.main import run_train

    run_dir = tmp_path / "run"
    run_train(compose_cfg("train.max_training_time=80", "snapshots.times=[10]",
                          "snapshots.first_goal=true"), run_dir)
    snaps = sorted(p.name for p in (run_dir / "snapshots").iterdir())
    assert "t10" in snaps
    for name in snaps:
        for f in ("graph_nodes", "graph_edges", "best_path", "snapshot"):
            assert list((run_dir / "snapshots" / name).glob(f"{f}.*"))
    out = tmp_path / "fig"
    proc = subprocess.run([GRAPHRL, "plot", str(run_dir), "--out", str(out), "--name", "g"],
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    assert (out / "g_graph.png").stat().st_size > 10_000 and (out / "g_graph.pdf").exists()
    # two such runs: one figure each, not one overwriting the other
    run_train(compose_cfg("train.max_training_time=80", "snapshots.first_goal=true",
                          "seed=1"), tmp_path / "run2")
    out2 = tmp_path / "fig2"
    proc = subprocess.run([GRAPHRL, "plot", str(run_dir), str(tmp_path / "run2"), "--out",
                           str(out2), "--name", "g"], capture_output=True, text=True,
                          timeout=300)
    assert proc.returncode == 0, proc.stderr
    assert sorted(f.name for f in out2.glob("g_graph*.png")) == ["g_graph_run.png",
                                                                 "g_graph_run2.png"]


def test_agent_summary_has_median_gap_ci_and_first_goal_time(sweep):
    from graphrl.analysis.summary import agent_summary, summary_markdown
    s = agent_summary(collect_runs([sweep])).set_index("agent")
    # final gaps: seed 0 0.01/1.2, seed 1 0.03/1.2 (in %)
    assert s.loc["graph", "gap_percent_median"] == pytest.approx(100 * 0.02 / 1.2)
    assert (s.loc["graph", "gap_percent_median_ci_low"] == pytest.approx(100 * 0.01 / 1.2)
            and s.loc["graph", "gap_percent_median_ci_high"] == pytest.approx(100 * 0.03 / 1.2))
    assert s.loc["graph", "n_reached_goal"] == 2
    # first evaluation reaching the goal: seed 0 at 10 s, seed 1 at 25 s
    assert s.loc["graph", "time_to_goal_median"] == pytest.approx(17.5)
    assert s.loc["graph", "n_found_goal"] == 2
    md = summary_markdown(s.reset_index())
    assert "1.67 [0.83, 2.50]" in md and "17.5 (2/2)" in md and "| 2 of 2 reached |" in md


def test_bootstrap_is_scipys_and_one_seed_has_no_interval():
    from scipy.stats import bootstrap

    from graphrl.analysis.summary import BOOTSTRAP_SEED, agent_summary, summary_markdown

    x = np.array([1.0, 2.0, 4.0, 8.0, 3.0])
    ref = bootstrap((x,), np.mean, n_resamples=1000, method="percentile",
                    rng=np.random.default_rng(BOOTSTRAP_SEED)).confidence_interval
    _, lo, hi = bootstrap_mean_ci(x)
    assert (float(lo), float(hi)) == (ref.low, ref.high)
    mean, lo, hi = bootstrap_mean_ci([-1.5])
    assert mean == -1.5 and np.isnan(lo) and np.isnan(hi)
    runs = pd.DataFrame({"task": "puddle", "agent": "graph", "seed": 0, "episode": [0, 5],
                         "training_time": [0.0, 10.0], "eval_return": [-20.0, -1.3],
                         "eval_reached_goal": [False, True], "optimal_return": -1.2,
                         "n_nodes": [1, 50], "wall_time": [0.1, 1.0], "run_dir": "r0",
                         "run_wall_time": 1.0})
    table = summary_markdown(agent_summary(runs))
    row = table.splitlines()[2]
    assert "±" not in row and "[" not in row and "| -1.3000 |" in row


def test_reference_line_says_what_the_reference_is(tmp_path):
    """The optimum's legend entry names the oracle's kind stored in run.json; runs from
    before it was stored say "oracle"."""
    from graphrl.analysis.plots import agent_curves
    from graphrl.oracle import reference_label

    arm = {"methods_difference": 0.00078, "optimised_return": -1.333, "refined_return": -1.34}
    assert reference_label(arm) == ("best achievable: path optimisation, replayed; fast "
                                    "marching within 0.08 %")
    assert reference_label({"converged": True}) == "fast marching, converged"
    assert reference_label({"converged": False}) == "fast marching, NOT converged"
    write_run(tmp_path / "a", "graph", 0, [0, 10], [-20, -1.3], 1.0)
    write_run(tmp_path / "b", "graph", 1, [0, 10], [-20, -1.4], 1.0)
    meta = json.loads((tmp_path / "b" / "run.json").read_text())
    meta["oracle"] = {"reference": reference_label(arm)}
    (tmp_path / "b" / "run.json").write_text(json.dumps(meta))
    kinds = {c["optimal_kind"] for c in agent_curves(collect_runs([tmp_path / "b"]))}
    assert kinds == {reference_label(arm)}
    kinds = {c["optimal_kind"] for c in agent_curves(collect_runs([tmp_path / "a"]))}
    assert kinds == {"oracle"}


def test_the_arm_figure_reads_the_path_times_as_they_are_stored(tmp_path):
    from graphrl.analysis.arm_plots import path_states
    from graphrl.training import Rollout

    # three moves of 0.5, 0.25 and 0.25 s: the table stores the time since the start
    states = [np.zeros(3), np.ones(3), 2 * np.ones(3), 3 * np.ones(3)]
    path = Rollout(-1.5, True, 1.0, states=states, rewards=[-0.75, -0.4, -0.35],
                   times=[0.5, 0.75, 1.0])
    pq.write_table(path.table(), tmp_path / "best_path.parquet")
    got_states, times, ret = path_states(tmp_path, 3)
    np.testing.assert_array_equal(times, [0.0, 0.5, 0.75, 1.0])  # not summed once more
    np.testing.assert_array_equal(got_states, np.array(states))
    assert ret == pytest.approx(-1.5)


@pytest.fixture
def mixed(tmp_path) -> Path:
    """graph: seeds 0 and 1 end at the goal, seed 2 ends missing it with a return cut off
    above the optimum (a gap of -99 %: "better than optimal"), seed 3 with a timed-out
    return (a gap of 1567 %); qlearn: no seed reaches the goal."""
    root = tmp_path / "mixed"
    write_run(root / "0_graph_s0", "graph", 0, [0, 10, 20], [-20, -1.3, -1.21], 5.0)
    write_run(root / "1_graph_s1", "graph", 1, [0, 10, 20], [-20, -1.25, -1.23], 5.0)
    write_run(root / "2_graph_s2", "graph", 2, [0, 10, 20], [-20, -1.3, -0.01], 5.0,
              reached=[False, True, False])
    write_run(root / "3_graph_s3", "graph", 3, [0, 10, 20], [-20, -1.4, -20], 5.0)
    write_run(root / "4_qlearn_s0", "qlearn", 0, [0, 20], [-20, -0.02], 3.0,
              reached=[False, False])
    return root


def test_a_missed_run_has_no_gap_and_the_medians_are_over_the_runs_at_the_goal(mixed):
    from graphrl.analysis.summary import per_run

    runs = collect_runs([mixed])
    table = per_run(runs).set_index(["agent", "seed"])
    assert np.isnan(table.loc[("graph", 2), "gap_percent"])  # not -99 %
    assert np.isnan(table.loc[("graph", 3), "gap_percent"])  # not 1567 %
    text = seed_table(runs)
    for seed in (2, 3):
        row = next(x for x in text.splitlines() if x.startswith(f"| puddle | graph | {seed} |"))
        assert "| goal not reached |" in row
    graph = next(x for x in text.splitlines() if x.startswith("| **puddle** | **graph"))
    # return and gap: seeds 0 and 1 only (-1.21, -1.23: median -1.22, gap 1.67 %)
    assert "median (2 of 4 reached) | -1.2200 | 1.67 |" in graph
    qlearn = next(x for x in text.splitlines() if "**qlearn**" in x)
    assert "median (0 of 1 reached) | — | goal not reached |" in qlearn
    assert "-99" not in text and "1567" not in text and "1566" not in text


def test_agent_summary_is_over_the_seeds_at_the_goal(mixed):
    from graphrl.analysis.summary import agent_summary, summary_markdown

    s = agent_summary(collect_runs([mixed])).set_index("agent")
    assert s.loc["graph", "n_reached_goal"] == 2 and s.loc["graph", "n_seeds"] == 4
    assert s.loc["graph", "final_return_mean"] == pytest.approx(-1.22)
    assert s.loc["graph", "gap_percent_median"] == pytest.approx(100 * 0.02 / 1.2)
    assert np.isnan(s.loc["qlearn", "final_return_mean"])
    assert np.isnan(s.loc["qlearn", "gap_percent_median"])
    md = summary_markdown(s.reset_index())
    graph = next(x for x in md.splitlines() if x.startswith("| puddle | graph |"))
    assert "| 2 of 4 reached | -1.2200 ± " in graph and "| 1.67 [" in graph
    qlearn = next(x for x in md.splitlines() if x.startswith("| puddle | qlearn |"))
    assert "| 0 of 1 reached | goal not reached | goal not reached | goal not reached |" in qlearn


def test_curves_are_over_the_seeds_at_the_goal_with_their_count(mixed, tmp_path):
    from graphrl.analysis.plots import agent_curves, write_figures

    runs = collect_runs([mixed])
    curves = {c["agent"]: c for c in agent_curves(runs)}
    graph = curves["graph"]
    at = {float(t): i for i, t in enumerate(graph["grid"])}
    # at 0 s no seed is at the goal: no curve, and the count says so
    assert np.isnan(graph["mean"][at[0.0]]) and graph["n_reached"][at[0.0]] == 0
    # at 10 s all four are: their mean
    assert graph["mean"][at[10.0]] == pytest.approx(np.mean([-1.3, -1.25, -1.3, -1.4]))
    # at 20 s only seeds 0 and 1 are: the others' -0.01 and -20 are never averaged in
    assert graph["mean"][at[20.0]] == pytest.approx(-1.22)
    assert (graph["n_reached"][at[20.0]], graph["n_running"][at[20.0]]) == (2, 4)
    assert np.all(np.isnan(curves["qlearn"]["mean"]))  # never at the goal: no curve at all
    written = write_figures(runs, tmp_path / "figs", "m")
    assert all(p.stat().st_size > 1000 for p in written)


def test_run_json_and_the_final_line_of_a_missed_run_have_no_gap():
    from graphrl.app.run import TrainSummary

    missed = TrainSummary(Path("r"), -0.01, -1.2, False, 10, 1.0, 1, 1.0)
    assert missed.gap_percent is None
    assert missed.outcome() == "return -0.0100 (optimum -1.2000), goal not reached"
    hit = TrainSummary(Path("r"), -1.212, -1.2, True, 10, 1.0, 1, 1.0)
    assert hit.outcome() == "return -1.2120 (optimum -1.2000, gap 1.00 %), goal reached"


def test_known_map_rows_are_over_the_seeds_whose_path_reaches_the_goal():
    from graphrl.analysis.known_map_plots import known_map_markdown
    from graphrl.planners_known_map import KNOWN_MAP

    planner = f"ompl_rrtstar ({KNOWN_MAP})"
    rows = [{"task": "puddle", "agent": planner, "seed": s, "episode": 1,
             "training_time": 1.0, "eval_return": r, "eval_reached_goal": hit,
             "optimal_return": OPT, "run_dir": f"p{s}"}
            for s, (r, hit) in enumerate([(-1.212, True), (-1.224, True), (-0.3, False)])]
    rows += [{"task": "puddle", "agent": "graph", "seed": 0, "episode": 5,
              "training_time": 900.0, "eval_return": -20.0, "eval_reached_goal": False,
              "optimal_return": OPT, "run_dir": "g0"}]
    md = known_map_markdown(pd.DataFrame(rows))
    row = next(x for x in md.splitlines() if planner in x)
    # seeds 0 and 1: median -1.218, gap 1.50 %; seed 2's -0.3 (cut off) is not in it
    assert "| 2 of 3 reached | -1.2180 | 1.50 |" in row
    learner = next(x for x in md.splitlines() if "learns without the map" in x)
    assert "| 0 of 1 reached | — | goal not reached |" in learner
