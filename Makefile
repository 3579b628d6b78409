# Every target installs what it needs first; `make install` is a no-op when nothing changed.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: install run test test-fast lint bench seeds figures paper extras known-map-figure animation clean

$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[dev]'
	touch $(STAMP)

# the app's bytecode, compiled once here: where PYTHONDONTWRITEBYTECODE is set (as on this
# project's machines and in many containers) no run writes it, and every run would
# otherwise compile each module from source again (about 0.3 s of a run's start)
install: $(STAMP)
	@$(BIN)/python -m compileall -q graphrl

run: install
	$(BIN)/graphrl train task=puddle

# The tests on every core (pytest-xdist); TEST_JOBS=0 runs them in this process. `test` is
# every test (CI's); `test-fast` leaves out those marked slow (end-to-end runs and agents
# trained for many episodes, sweeps, oracle optimisations, console-script runs): the units,
# the config and CLI checks and the error cases, 70 s of CPU in one process. pytest may
# write bytecode here even where PYTHONDONTWRITEBYTECODE is set: it keeps its rewritten
# test modules (and those of the packages that bring pytest plugins, hydra and
# hypothesis) as bytecode, which every run would otherwise rewrite and compile again
# (about 4 s of a run's start)
TEST_JOBS ?= auto
PYTEST := env -u PYTHONDONTWRITEBYTECODE $(BIN)/python -m pytest -q
test: install
	$(PYTEST) -n $(TEST_JOBS)

test-fast: install
	$(PYTEST) -n $(TEST_JOBS) -m "not slow"

lint: install
	$(BIN)/ruff check graphrl tests benchmarks

# Where the time goes (measured, never asserted): whole runs, phases, planner scaling;
# tables in benchmarks/results/*.parquet and a figure. BENCH_ARGS=--sweep adds Fig. 3(a).
BENCH_ARGS ?=
bench: install
	$(BIN)/python benchmarks/bench.py $(BENCH_ARGS)

# The README's 10-seed table: 10 default runs, then one table.
SEEDS_DIR ?= outputs/seeds
seeds: install
	$(BIN)/graphrl train -m 'seed=range(10)' progress=false hydra.sweep.dir=$(SEEDS_DIR)
	$(BIN)/graphrl summary $(SEEDS_DIR)

# The paper's figures under outputs/figures/, from nothing. Every experiment is a sweep
# into a fixed directory, so re-running resumes it per job: a job whose run.json says
# `completed` for the same config is skipped, the others (never run, interrupted, failed)
# run again. Then the plots.
EXP := outputs/experiments
# Known-map planners, not learners: OMPL's RRT* and BIT* given the hidden world,
# run only where the optional package ompl is installed (pip install 'graphrl[ompl]').
# Their rows join the Fig. 3(a) and Fig. 5 tables (not the learning curves: their x-axis
# is planning time); `graphrl known-map` draws their return against planning time.
KNOWN_MAP := $(shell $(BIN)/python -c "import ompl" >/dev/null 2>&1 && echo yes)
PLANNERS = $(if $(KNOWN_MAP),$(EXP)/known_map/$(1))
# The paper's own figures (2, 3(a), 3(b), 4, 5) and their summary tables, nothing else:
# 151 runs and the oracles (the arm's is the longest); `extras` adds ours, about 590 more.
# The arm's oracle (minutes on one core) starts first, in the background, beside the maze
# sweeps; Fig. 5's sweep then waits on the oracle cache's file lock and reads it (should
# the background one fail, Fig. 5 computes it itself). Its output: outputs/oracle_arm3.log.
figures: install
	@mkdir -p outputs
	$(BIN)/graphrl oracle experiment=fig5 > outputs/oracle_arm3.log 2>&1 &
	$(if $(KNOWN_MAP),$(BIN)/graphrl train -m experiment=known_map)
	$(BIN)/graphrl train -m experiment=fig2
	$(BIN)/graphrl plot $(EXP)/fig2 --out outputs/figures --name fig2 \
		--title "Maze puddle world, seed 0 (Fig. 2)"
	$(BIN)/graphrl train -m experiment=fig3a
	$(BIN)/graphrl plot $(EXP)/fig3a $(call PLANNERS,puddle_maze) --out outputs/figures --name fig3a \
		--title "Maze puddle world, 10 seeds (Fig. 3a)"
	$(BIN)/graphrl train -m experiment=fig3b
	$(BIN)/graphrl plot $(EXP)/fig3b --out outputs/figures --name fig3b \
		--title "Maze puddle world: noise and unknown goal, 10 seeds (Fig. 3b)"
	$(BIN)/graphrl train -m experiment=fig5
	$(BIN)/graphrl plot $(EXP)/fig5 $(call PLANNERS,arm3) --out outputs/figures --name fig5 --statistic median \
		--title "3-link arm, 10 seeds (Fig. 5)"
	$(BIN)/graphrl plot $(EXP)/fig5/graph_arm_s0 --out outputs/figures --name fig4 \
		--title "3-link arm: the graph agent's learned motion, seed 0 (Fig. 4)"
	$(BIN)/graphrl report results

# an alias of `figures`
paper: figures

# `figures`, then our extra experiments: the classic-world counterparts, the unknown goal at
# 2700 s, the choice of ε for Algorithm 1 as written, the ablation, the 1800 s runs
# (near_optimal) and the node placement
extras: figures
	$(BIN)/graphrl train -m experiment=fig3b_unknown_long
	$(BIN)/graphrl plot $(EXP)/fig3b_unknown_long $(EXP)/fig3b/none_s* --out outputs/figures \
		--name fig3b_unknown_long \
		--title "Maze: unknown goal at 2700 s against the known goal at 900 s, 10 seeds"
	$(BIN)/graphrl train -m experiment=fig3a_classic
	$(BIN)/graphrl plot $(EXP)/fig3a_classic $(call PLANNERS,puddle) --out outputs/figures --name fig3a_classic \
		--title "Classic puddle world, 10 seeds (Fig. 3a's comparison)"
	$(BIN)/graphrl train -m experiment=fig3b_classic
	$(BIN)/graphrl plot $(EXP)/fig3b_classic --out outputs/figures --name fig3b_classic \
		--title "Classic puddle world: noise and unknown goal, 10 seeds (Fig. 3b's variants)"
	$(BIN)/graphrl train -m experiment=graph_paper_epsilon
	$(BIN)/graphrl plot $(EXP)/graph_paper_epsilon --out outputs/figures \
		--name graph_paper_epsilon --statistic median \
		--title "Algorithm 1 as written: the choice of epsilon, 5 seeds"
	$(BIN)/graphrl train -m experiment=ablation
	$(BIN)/graphrl plot $(EXP)/ablation --out outputs/figures --name ablation \
		--statistic median --title "What each addition buys, 10 seeds (ablation)"
	$(BIN)/graphrl train -m experiment=near_optimal
	$(BIN)/graphrl plot $(EXP)/near_optimal --out outputs/figures --name near_optimal \
		--title "Near-optimal at 1800 s: the graph agent against Algorithm 1, 10 seeds"
	$(BIN)/graphrl placement $(EXP)/ablation/*/paper_s* \
		$(EXP)/ablation/*/none_s* --out outputs/figures --name fig2_placement
	$(if $(KNOWN_MAP),$(MAKE) known-map-figure)
	$(BIN)/graphrl report extras

# return against planning time, with the optimum and the graph agent's final return
known-map-figure: install
	$(BIN)/graphrl known-map $(EXP)/known_map $(EXP)/fig3a/graph_s* \
		$(EXP)/fig3a_classic/graph_s* $(EXP)/fig5/graph_arm_s* --out outputs/figures \
		--title "Known-map planners (not learners) against the graph agent's final return"

# docs/maze_graph.gif: the graph agent's graph growing on the maze (seed 0, the default
# budget and snapshots), trained afresh into its own directory (about 20 s)
ANIM_RUN := outputs/runs/maze_anim
animation: install
	rm -rf $(ANIM_RUN)
	$(BIN)/graphrl train task=puddle_maze seed=0 progress=false hydra.run.dir=$(ANIM_RUN)
	$(BIN)/graphrl animate $(ANIM_RUN) --out docs --name maze_graph

clean:
	rm -rf $(VENV) .pytest_cache
