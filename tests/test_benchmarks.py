"""Smoke tests of the tools in benchmarks/: each answers --help without doing any work, and
runs on a tiny budget (seconds). What they measure is not asserted, only that they run and
write what they say."""

from __future__ import annotations

import importlib.util
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest
from hydra import compose, initialize_config_dir

from graphrl.app.main import CONF_DIR, run_train

ROOT = Path(__file__).resolve().parent.parent
BENCH = ROOT / "benchmarks"
TOOLS = ("bench.py", "exploration_time.py", "node_set_optimum.py", "ps_grid_optimum.py",
         "side_by_side.sh")
# coarse oracle grids: the optimum is not what these tools are tested on
ORACLE = ["oracle.resolutions=[21,31]", "progress=false"]


def tool(name: str):
    """A benchmarks/ script as a module; importing it does no work."""
    spec = importlib.util.spec_from_file_location(f"benchmarks_{Path(name).stem}", BENCH / name)
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # where a dataclass looks its module up
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="module")
def cache(tmp_path_factory) -> Path:
    return tmp_path_factory.mktemp("oracle_cache")


def train_run(out: Path, cache: Path, *overrides: str) -> Path:
    with initialize_config_dir(config_dir=CONF_DIR, version_base="1.3"):
        cfg = compose(config_name="train",
                      overrides=[*ORACLE, f"oracle.cache_dir={cache}", *overrides])
    run_train(cfg, out)
    return out


GRAPH_RUN = ("task=puddle", "train.max_training_time=15")


@pytest.fixture(scope="module")
def graph_run(tmp_path_factory, cache) -> Path:
    return train_run(tmp_path_factory.mktemp("graph_run"), cache, *GRAPH_RUN)


@pytest.fixture(scope="module")
def ps_run(tmp_path_factory, cache) -> Path:
    return train_run(tmp_path_factory.mktemp("ps_run"), cache, "task=puddle",
                     "agent=ps_coarse", "train.max_training_time=3")


def test_benchmarks_holds_the_tested_tools_only():
    kept = sorted(p.name for p in BENCH.iterdir() if p.is_file() and p.suffix in (".py", ".sh"))
    assert kept == sorted(TOOLS)


@pytest.mark.parametrize("name", TOOLS)
def test_help(name):
    command = ["bash" if name.endswith(".sh") else sys.executable, str(BENCH / name), "--help"]
    done = subprocess.run(command, capture_output=True, text=True, timeout=60)
    assert done.returncode == 0, done.stderr
    assert done.stdout.startswith("usage:")


@pytest.mark.slow
def test_bench_scaling(tmp_path, capsys):
    tool("bench.py").main(["--only", "scaling", "--max-nodes", "600", "--out", str(tmp_path)])
    df = pd.read_parquet(tmp_path / "scaling.parquet")
    assert df.nodes.tolist() == [250, 500] and (df.dijkstra_ms > 0).all()
    assert (tmp_path / "scaling.png").stat().st_size > 0
    assert "exponents" in capsys.readouterr().out


def test_bench_phases(tmp_path):
    tool("bench.py").main(["--only", "phases", "--training-time", "5", "--out", str(tmp_path)])
    df = pd.read_parquet(tmp_path / "phases.parquet")
    assert {"planning", "sampling", "scoring", "world", "incorporation"} <= set(df.phase)
    assert abs(df.share.sum() - 1.0) < 1e-9


@pytest.mark.slow
def test_bench_runs(tmp_path, cache):
    tool("bench.py").main(["--only", "runs", "--tasks", "puddle", "--repeat", "1",
                           "--training-time", "2", "--override", ORACLE[0],
                           "--override", f"oracle.cache_dir={cache}", "--out", str(tmp_path)])
    df = pd.read_parquet(tmp_path / "runs.parquet")
    assert df.run.tolist() == ["puddle, 2 s"] and (df.wall_s > 0).all() and (df.peak_mb > 0).all()


@pytest.mark.slow
@pytest.mark.skipif(os.cpu_count() < 2 or not shutil.which("taskset")
                    or not Path("/usr/bin/time").exists(),
                    reason="needs two cores, taskset and /usr/bin/time")
def test_side_by_side(cache):
    graphrl = str(Path(sys.executable).parent / "graphrl")
    done = subprocess.run(["bash", str(BENCH / "side_by_side.sh"), graphrl, graphrl, "1",
                           "task=puddle", "train.max_training_time=1", ORACLE[0],
                           f"oracle.cache_dir={cache}"],
                          capture_output=True, text=True, timeout=300, cwd=ROOT)
    assert done.returncode == 0, done.stderr
    assert done.stdout.startswith("round 1: base ") and "ratio" in done.stdout


def test_exploration_time_is_the_same_run_from_its_directory(tmp_path, graph_run, cache):
    """The same run twice, from overrides and from the run directory: the same steps."""
    from graphrl.agents.graph.agent import GraphAgent

    plain = GraphAgent.incorporate
    et = tool("exploration_time.py")
    et.main([*GRAPH_RUN, *ORACLE, f"oracle.cache_dir={cache}", "--until", "5",
             "--out", str(tmp_path / "fresh.parquet")])
    et.main(["--from-run", str(graph_run), "--until", "5", "--out", str(tmp_path / "re.parquet")])
    assert GraphAgent.incorporate is plain  # the recording is undone
    fresh, again = (pd.read_parquet(tmp_path / f) for f in ("fresh.parquet", "re.parquet"))
    pd.testing.assert_frame_equal(fresh, again)
    assert set(fresh.kind) <= set(et.KINDS) and set(fresh.outcome) <= set(et.OUTCOMES)
    assert 5.0 <= fresh.time_s.sum() < 6.0 and abs(fresh.share_pct.sum() - 100) < 1e-6
    assert (fresh.steps > 0).all() and "new" in set(fresh.outcome)


def test_exploration_time_refuses_other_agents(cache):
    with pytest.raises(SystemExit, match="graph agent"):
        tool("exploration_time.py").main(["agent=ps_coarse", *ORACLE])


def test_node_set_optimum(graph_run, capsys):
    tool("node_set_optimum.py").main(["0.1", str(graph_run)])
    row = capsys.readouterr().out.splitlines()[-1].split("|")
    assert row[1].strip() == str(graph_run) and float(row[5]) <= 0.0  # a return


def test_ps_grid_optimum(ps_run, capsys):
    tool("ps_grid_optimum.py").main([str(ps_run), f"{ps_run}@8"])
    rows = capsys.readouterr().out.splitlines()[2:]
    assert [r.split("|")[2].strip() for r in rows] == ["18^2", "8^2"]
    assert rows[1].split("|")[5].strip().startswith("nan")  # another grid: no final return


def test_tools_refuse_what_is_not_their_run(graph_run, ps_run):
    with pytest.raises(SystemExit, match="not a PS run"):
        tool("ps_grid_optimum.py").main([str(graph_run)])
    with pytest.raises(SystemExit, match="no graph_nodes"):
        tool("node_set_optimum.py").main(["0.1", str(ps_run)])
    with pytest.raises(SystemExit, match="missing run.json"):
        tool("node_set_optimum.py").main(["0.1", str(graph_run / "nothing")])
