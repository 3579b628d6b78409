"""`graphrl report`: the generated pages from (tiny, fake) run directories: the stamps, the
table's columns, the claims and their verdicts, the blocks between markers, atomic writes,
and one `error:` line with exit 2 for a missing run directory."""

from __future__ import annotations

import json
import os
from pathlib import Path

import pytest
from typer.testing import CliRunner

from graphrl.analysis.pages import TABLE_HEAD, PageError, replace_block
from graphrl.analysis.results import metrics_table
from graphrl.app.cli import app
from graphrl.files import write_table

OPT = -2.0
FLOATS = {"cpu": "Test CPU 9000", "numpy": "9.9.9", "scipy": "1.0", "numba": "0.1",
          "numpy_simd": ["X86_V2"], "machine": "x86_64", "gp_path": "fused"}


def write_run(run_dir: Path, task: str, agent: str, seed: int, gaps: list[float],
              nodes: int = 100, dt: float = 10.0, missed: float = -20.0) -> None:
    """A completed run whose evaluations have these gaps (%) at dt, 2 dt, ...; a gap of
    None is an evaluation that did not reach the goal (return `missed`)."""
    rows = []
    for i, g in enumerate(gaps):
        ret = missed if g is None else OPT * (1 + g / 100)
        rows.append({"task": task, "agent": agent, "seed": seed, "episode": 5 * i,
                     "training_time": dt * (i + 1), "eval_return": ret,
                     "eval_reached_goal": g is not None, "optimal_return": OPT,
                     "n_nodes": nodes, "n_edges": 4 * nodes, "wall_time": float(i)})
    write_table(metrics_table(rows), run_dir / "metrics.parquet")
    meta = {"status": "completed", "seed": seed, "task": task, "agent": agent,
            "wall_time": 1.0, "numpy": "9.9.9", "python": "3.11.7", "floats": FLOATS,
            "config": {"seed": seed, "agent": {"name": agent}, "task": {"kind": task}},
            "oracle": {"converged": True, "reference": "fast marching, converged",
                       "optimal_return": OPT}}
    (run_dir / "run.json").write_text(json.dumps(meta))


def sweep(root: Path, task: str, curves: dict[str, tuple[list, int]], seeds=range(3)) -> None:
    for label, (gaps, nodes) in curves.items():
        for s in seeds:
            write_run(root / f"{label}_s{s}", task, label, s, [g if g is None else g + 0.1 * s
                                                             for g in gaps], nodes)


@pytest.fixture
def experiments(tmp_path) -> Path:
    root = tmp_path / "experiments"
    write_run(root / "fig2", "puddle_maze", "graph", 0, [None, 8.0, 3.0, 0.9], 700)
    sweep(root / "fig3a", "puddle_maze", {
        "graph": ([None, 8.0, 3.0, 1.0], 700), "ps_maze_coarse": ([17.0] * 4, 256),
        "ps_maze_fine": ([12.0, 11.0, 9.5, 9.3], 2401),
        "uniform_500": ([None, None, 14.0, 13.0], 500),
        "td": ([None] * 4, 900)})
    sweep(root / "fig3b", "puddle_maze", {
        "none": ([None, 8.0, 3.0, 1.0], 700), "noise": ([None, 25.0, 20.0, 19.0], 650),
        "unknown_goal": ([None, None, 6.0, 1.05], 640)})
    sweep(root / "fig5", "arm3", {
        "graph_arm": ([None, 20.0, 5.0, 3.0], 1000), "ps_arm_coarse": ([40.0, 30, 25, 24], 729)})
    return root


def invoke(*args: str):
    return CliRunner().invoke(app, ["report", *args])


def test_results_page_stamps_table_claims_and_readme_block(experiments, tmp_path):
    docs, readme = tmp_path / "docs", tmp_path / "README.md"
    readme.write_text("# Title\n\n<!-- generated:results -->\nold table\n<!-- /generated -->\n"
                      "\n## Kept\n")
    result = invoke("results", "--runs", str(experiments), "--out", str(docs), "--readme",
                    str(readme), "--no-figures")
    assert result.exit_code == 0, result.output
    page = (docs / "results.md").read_text()
    # the stamps, from the runs' run.json (and git, where the report runs)
    for stamp in ("| code (git commit) |", "| CPU | Test CPU 9000 |", "| numpy | 9.9.9 |",
                  "| BLAS |", "UTC |"):
        assert stamp in page, stamp
    # one section per figure, each with the table's columns and its claims
    for title in ("Figure 2", "Figure 3(a)", "Figure 3(b)", "Figure 4", "Figure 5"):
        assert f"## {title}" in page
    assert page.count("| " + " | ".join(TABLE_HEAD) + " |") == 5
    # median and CI of 1.0-1.2 %, over the 3 of 3 seeds that reach the goal
    assert "| `graph` | 3 | 3 of 3 reached | 1.10 [1.00, 1.20] |" in page
    # no TD seed reaches the goal: no gap, and no number in its place
    assert "| `td` | 3 | 0 of 3 reached | goal not reached |" in page
    assert "The refined graph contains about 730 nodes" in page
    assert "cannot reach the same performance" in page
    assert "ultimately reaches the same performance level" in page
    assert "more accurate trajectories than PS" in page
    # computed verdicts: the fake runs are built so that these go either way
    line = next(x for x in page.splitlines() if "reasonable performance faster" in x)
    assert line.endswith("**holds** |")
    line = next(x for x in page.splitlines() if "approximately a fourth" in x)
    assert "700 / 2401 = 0.29" in line and line.endswith("**holds** |")
    line = next(x for x in page.splitlines() if "cannot reach the same" in x)
    assert line.endswith("**holds** |")
    line = next(x for x in page.splitlines() if "initially finds the goal faster" in x)
    assert line.endswith("**does not hold** |")  # the fake uniform graph is no faster
    # Fig. 2 and 4 need the task, which fake runs cannot build: said so, not guessed
    assert "not evaluated" in page
    text = readme.read_text()
    assert "old table" not in text and text.startswith("# Title") and "## Kept" in text
    assert "### Figure 3(a)" in text and "docs/results.md" in text


def test_a_run_that_misses_the_goal_has_no_gap_and_is_not_in_the_median(experiments,
                                                                         tmp_path):
    """Seed 2 of `graph` ends with a policy that misses the goal: once with the return of a
    timed-out path (gap 900 %), once with a return cut off above the optimum (a gap of
    -99.5 %, "better than optimal"). Neither is a gap: the median is over seeds 0 and 1."""
    for ret in (-20.0, -0.01):
        write_run(experiments / "fig3a" / "graph_s2", "puddle_maze", "graph", 2,
                  [None, 8.2, 3.2, None], 700, missed=ret)
        docs = tmp_path / f"docs{ret}"
        result = invoke("results", "--runs", str(experiments), "--out", str(docs),
                        "--readme", "none", "--no-figures")
        assert result.exit_code == 0, result.output
        page = (docs / "results.md").read_text()
        page = page[page.index("## Figure 3(a)"):page.index("## Figure 3(b)")]
        row = next(x for x in page.splitlines() if x.startswith("| `graph` |"))
        # seeds 0 and 1: 1.0 and 1.1 %
        assert row.startswith("| `graph` | 3 | 2 of 3 reached | 1.05 [1.00, 1.10] |"), row
        assert "900.00" not in page and "99.50" not in page
        line = next(x for x in page.splitlines() if "slightly outperforms" in x)
        assert "(2 of 3 reached)" in line


def test_a_missing_run_directory_is_one_line_and_exit_2(experiments, tmp_path):
    import shutil

    shutil.rmtree(experiments / "fig3b")
    result = invoke("results", "--runs", str(experiments), "--out", str(tmp_path / "d"),
                    "--readme", "none", "--no-figures")
    assert result.exit_code == 2
    lines = result.output.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: run directory")
    assert "fig3b" in lines[0] and "does not exist" in lines[0]
    assert not (tmp_path / "d" / "results.md").exists()
    result = invoke("results", "--runs", str(tmp_path / "nowhere"), "--readme", "none")
    assert result.exit_code == 2 and result.output.startswith("error: run directory")


def test_pages_are_written_atomically(experiments, tmp_path, monkeypatch):
    docs = tmp_path / "docs"
    docs.mkdir()
    (docs / "results.md").write_text("the previous page\n")

    def refuse(src, dst):
        raise OSError("disk full")

    monkeypatch.setattr(os, "replace", refuse)
    result = invoke("results", "--runs", str(experiments), "--out", str(docs), "--readme",
                    "none", "--no-figures")
    assert result.exit_code != 0
    # the old page is whole, and no temp file is left beside it
    assert (docs / "results.md").read_text() == "the previous page\n"
    assert sorted(p.name for p in docs.iterdir()) == ["results.md"]


def test_extras_page_ablation_pairs_and_additions_block(tmp_path):
    root = tmp_path / "experiments"
    for task in ("puddle", "puddle_maze"):
        sweep(root / "ablation" / task, task, {
            "none": ([None, 2.0, 1.0], 600), "paper": ([None, 8.0, 5.0], 650),
            "no_goal_bias": ([None, 2.0, 1.5], 610)})
    additions = tmp_path / "additions.md"
    additions.write_text("# Additions\n<!-- generated:additions -->\n<!-- /generated -->\n"
                         "hand-written\n")
    result = invoke("extras", "--runs", str(root), "--out", str(tmp_path / "docs"),
                    "--additions", str(additions), "--no-figures")
    assert result.exit_code == 0, result.output
    page = (tmp_path / "docs" / "extras.md").read_text()
    assert "| CPU | Test CPU 9000 |" in page
    # each entry against `none`, seed by seed: no_goal_bias is 0.5 points worse on all 3
    line = next(x for x in page.splitlines() if x.startswith("| `no_goal_bias`"))
    assert "+0.50 [+0.50, +0.50]" in line and "0 / 0 / 3 (of 3)" in line
    # sections without runs say so in one line
    assert page.count("*Not run:") >= 5
    text = additions.read_text()
    assert text.endswith("hand-written\n")
    row = next(x for x in text.splitlines() if x.startswith("| `goal_bias`"))
    assert "maze +0.50 [+0.50, +0.50], worse on 3/3" in row
    assert "| `heuristic_weight` |" in text  # the removed ones too


def test_a_block_needs_its_markers():
    assert replace_block("a\n<!-- generated:x -->\nold\n<!-- /generated -->\nb", "x", "new",
                         "f") == "a\n<!-- generated:x -->\nnew\n<!-- /generated -->\nb"
    with pytest.raises(PageError, match="no <!-- generated:x --> marker"):
        replace_block("no markers", "x", "new", "f")


def test_the_additions_registry_covers_the_agent_and_the_ablation():
    """docs/additions.md's rows cannot drift from the code: every addition the agent
    composes has a row, and every ablation entry switches off one of them."""
    from graphrl.analysis.additions import REMAINING
    from graphrl.app.main import CONF_DIR

    registry = pytest.importorskip("graphrl.agents.graph.additions.registry")
    assert set(registry.ADDITIONS) == {a.key.split(".")[0] for a in REMAINING}
    entries = {p.stem for p in (Path(CONF_DIR) / "ablation").glob("*.yaml")}
    assert entries - {"none", "paper", "epsilon"} == {e for a in REMAINING for e in a.entries}


def test_where_an_addition_is_on_comes_from_the_composed_presets():
    from graphrl.analysis.additions import REMAINING, on_in

    rows = {a.key: a for a in REMAINING}
    presets = {"graph": {"goal_bias": {}, "shortcuts": {"region": "segment_or_triangle_sides",
                                                        "final_spacing": "${controller.delta}"},
                         "path_refinement": {"factor": 0.1}},
               "graph_arm": {"goal_bias": {}, "shortcuts": {"region": "segment",
                                                            "final_spacing": None},
                             "path_refinement": None},
               "graph_paper": {"goal_bias": None, "shortcuts": None, "path_refinement": None}}
    assert on_in(rows["goal_bias"], presets) == "graph, graph_arm"
    assert on_in(rows["path_refinement"], presets) == "graph"
    assert on_in(rows["shortcuts.region"], presets) == (
        "graph: `segment_or_triangle_sides`; graph_arm: `segment`")
    assert on_in(rows["shortcuts.final_spacing"], presets) == "graph: δ; graph_arm: off"
    assert on_in(rows["goal_bias"], None) == rows["goal_bias"].on  # without the presets


def test_a_seed_that_misses_the_goal_is_worse_in_a_pair_never_a_gap():
    import numpy as np
    import pandas as pd

    from graphrl.analysis.experiments import paired_effect

    nan = float("nan")
    pairs = pd.DataFrame({"gap": [1.0, 2.0, nan, 1.0, nan],
                          "base": [0.5, 2.5, 1.0, nan, nan]}, index=range(5))
    e = paired_effect(pairs)
    # the median change is over seeds 0 and 1 (+0.5, -0.5), both reaching the goal
    assert e["n"] == 5 and e["n_both"] == 2 and e["median"] == 0.0
    # better: seed 1, and seed 3 (reaches where the base misses); worse: seed 0, and seed 2
    assert (e["better"], e["same"], e["worse"], e["neither"]) == (2, 0, 2, 1)
    none = paired_effect(pairs.iloc[2:])
    assert none["n_both"] == 0 and np.isnan(none["median"])


def test_a_curve_never_settles_while_a_seed_misses_the_goal():
    import numpy as np

    from graphrl.analysis.experiments import settling_time

    t = np.array([0.0, 10.0, 20.0, 30.0])
    assert settling_time(t, np.array([9.0, 2.0, 2.1, 2.0])) == 10.0
    # at 10 s one seed misses the goal: settled only from 20 s
    assert settling_time(t, np.array([9.0, 2.0, 2.1, 2.0]),
                         np.array([False, False, True, True])) == 20.0
    # no gap at the end (no seed at the goal): never
    assert settling_time(t, np.array([9.0, 2.0, 2.1, np.nan])) == float("inf")
