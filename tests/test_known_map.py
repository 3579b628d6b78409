"""Known-map planners (OMPL's RRT* and BIT*): separate from the learning agents,
optional, and evaluated by the replay every agent's greedy policy gets."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pyarrow.parquet as pq
import pytest

from graphrl.params import ConfigError
from graphrl.planners_known_map import KNOWN_MAP, OMPLPlannerParams


def test_planner_params_are_checked():
    with pytest.raises(ConfigError, match="planner"):
        OMPLPlannerParams(name="x", planner="prm", planning_times=[1.0])
    with pytest.raises(ConfigError, match="planning_times"):
        OMPLPlannerParams(name="x", planner="rrtstar", planning_times=[2.0, 1.0])


def test_presets_compose_without_ompl(compose_cfg):
    from graphrl.app import config
    for name in ("ompl_rrtstar", "ompl_bitstar"):
        params = config.agent_params(compose_cfg(f"agent={name}"))
        assert isinstance(params, OMPLPlannerParams) and params.planning_times == [1, 10, 60]


MISSING_OMPL = """
import sys
sys.modules['ompl'] = None  # as if the optional package were not installed
sys.argv = ['graphrl', 'train', 'agent=ompl_rrtstar', 'progress=false',
            'hydra.run.dir={out}']
from graphrl.app.cli import app
app()
"""


@pytest.mark.slow
def test_without_ompl_one_error_line(tmp_path):
    out = tmp_path / "run"
    proc = subprocess.run([sys.executable, "-c", MISSING_OMPL.format(out=out)],
                          capture_output=True, text=True, timeout=300, cwd=tmp_path)
    assert proc.returncode == 2, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: agent=ompl_rrtstar"), proc.stderr
    assert "graphrl[ompl]" in lines[0] and "Traceback" not in proc.stderr
    assert not (out / "run.json").exists()


def test_rrtstar_on_puddle_reaches_the_goal_no_better_than_the_optimum(compose_cfg, tmp_path):
    pytest.importorskip("ompl")
    from graphrl.app.main import run_train

    cfg = compose_cfg("agent=ompl_rrtstar", "agent.planning_times=[0.5,2]")
    s = run_train(cfg, tmp_path / "run")
    metrics = pq.read_table(tmp_path / "run" / "metrics.parquet").to_pandas()
    # (on a loaded machine 0.5 s may find no path yet: that evaluation waits, as an agent's)
    assert len(metrics) == 2 and metrics["eval_reached_goal"].iloc[1]
    assert metrics["agent"].iloc[0] == f"ompl_rrtstar ({KNOWN_MAP})"
    # the x-axis: cumulative planning wall time, at least each budget
    assert np.all(metrics["training_time"].to_numpy() >= [0.5, 2.0])
    # replayed in the true world: achievable, so never better than the optimum (the coarse
    # test oracle on a 201² grid is within 0.5 % of the converged one)
    opt = float(metrics["optimal_return"].iloc[0])
    assert s.reached_goal and s.final_return <= opt + 0.005 * abs(opt)
    assert metrics["eval_return"].iloc[1] >= metrics["eval_return"].iloc[0] - 1e-9
    # the planner's own estimate and the replay agree (same integral, same path)
    path = pq.read_table(tmp_path / "run" / "known_map_path.parquet").to_pandas()
    last = path[path["budget"] == 1]
    assert np.isclose(-last["planner_cost"].iloc[0], s.final_return, rtol=1e-3)
    meta = json.loads((tmp_path / "run" / "run.json").read_text())
    assert meta["status"] == "completed" and meta["known_map"] is True
    # `graphrl evaluate` replays the same path (no ompl needed for that)
    from graphrl.app.main import evaluate_run
    again, _ = evaluate_run(tmp_path / "run")
    assert again.reached_goal and again.ret == s.final_return


def test_planner_rows_in_tables_and_the_planning_time_figure(compose_cfg, tmp_path):
    pytest.importorskip("ompl")
    from typer.testing import CliRunner

    from graphrl.app.cli import app
    from graphrl.app.main import run_train

    run_train(compose_cfg("agent=ompl_bitstar", "agent.planning_times=[0.5,1]"),
              tmp_path / "planner")
    run_train(compose_cfg("train.max_training_time=20"), tmp_path / "graph")
    out = tmp_path / "figs"
    res = CliRunner().invoke(app, ["plot", str(tmp_path / "planner"), str(tmp_path / "graph"),
                                   "--out", str(out), "--name", "mixed"])
    assert res.exit_code == 0, res.output
    table = (out / "mixed_summary.md").read_text()
    assert f"ompl_bitstar ({KNOWN_MAP})" in table and "planning wall time" in table
    # the learning curves are the learners' only (the planner's x-axis is planning time)
    runs = pq.read_table(out / "mixed_runs.parquet").to_pandas()
    assert set(runs.agent) == {"graph", f"ompl_bitstar ({KNOWN_MAP})"}
    res = CliRunner().invoke(app, ["known-map", str(tmp_path / "planner"),
                                   str(tmp_path / "graph"), "--out", str(out)])
    assert res.exit_code == 0, res.output
    assert (out / "known_map.png").stat().st_size > 0
    md = (out / "known_map_summary.md").read_text()
    assert "s of planning" in md and "learns without the map" in md and "optimum" in md
    res = CliRunner().invoke(app, ["known-map", str(tmp_path / "graph"), "--out", str(out)])
    assert res.exit_code == 2 and "no known-map planner runs" in res.output


def test_a_sweep_over_tasks_looks_up_each_oracle_under_its_own_name(tmp_path):
    # experiment=known_map sweeps task=puddle,puddle_maze,arm3: the launching process must
    # find (or compute) each task's oracle under its preset's name, as its job will
    from graphrl.app.cli import precheck

    cache = tmp_path / "cache"
    precheck("train", ["-m", "task=puddle,puddle_maze", f"hydra.sweep.dir={tmp_path / 's'}",
                       "oracle.resolutions=[51,101]", f"oracle.cache_dir={cache}",
                       "progress=false"])
    names = sorted(p.name.split("-")[0] for p in cache.glob("*.json"))
    assert names == ["puddle", "puddle_maze"]
