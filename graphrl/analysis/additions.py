"""The graph agent's additions beyond Algorithm 1: a registry of what each does and where
it is on, and the table of docs/additions.md, whose ablation column `graphrl report
extras` computes from `experiment=ablation`'s runs.

The descriptive columns are written here, once; the measured column is never typed in.
Each addition is `agent.additions.<name>` (absent or null: off); `agent=graph_paper` has
none of them.
"""

from __future__ import annotations

from dataclasses import dataclass

from graphrl.analysis.experiments import Experiment, paired, paired_effect

# the ablation's tasks, as the table names them
TASK_NAMES = {"puddle_maze": "maze", "puddle": "classic"}


@dataclass(frozen=True)
class Addition:
    key: str       # under agent.additions
    what: str      # what it does
    paper: str     # the part of Algorithm 1 it changes
    on: str        # the presets that compose it (used when the presets cannot be composed)
    entries: tuple[str, ...] = ()  # experiment=ablation's entries that switch it off
    where: str = ""                # the code


@dataclass(frozen=True)
class Removed:
    key: str       # its old switch (agent.<key>)
    what: str
    measured: str  # why it went: what it measured (10 seeds, 900 s unless said)


REMAINING = (
    Addition("goal_bias", "Proposes the nearest goal state as a candidate once the goal is "
             "within one longest step (an RRT-style goal bias); only when the goal is known.",
             "§4.1 sample_new_node: random steps only", "graph, graph_arm", ("no_goal_bias",),
             "additions/goal_bias.py"),
    Addition("shortcuts", "At each visit of a best-path node p_i, one more candidate between "
             "p_{i+1} and the chord p_i → p_{i+2}, scored by σ like any candidate and exempt "
             "from θexp_min (it lies next to p_{i+1} by construction).",
             "§4.1 and line 8", "graph, graph_arm", ("no_shortcuts",), "additions/shortcuts.py"),
    Addition("shortcuts.new_states", "A shortcut candidate must lie farther than δ from every "
             "node: one within δ is that node (line 20) and its visit only re-walks an edge.",
             "(within shortcuts)", "graph, graph_arm", ("no_shortcut_new_states",),
             "additions/shortcuts.py"),
    Addition("shortcuts.region", "`segment_or_triangle_sides`: where the segment to the chord "
             "has no new state, the candidate is drawn in the triangle p_i, p_{i+1}, p_{i+2}, "
             "half of the draws on its two path sides (entries: the segment only; the "
             "triangle without its sides; on the arm the triangle measured worse).",
             "(within shortcuts)",
             "graph (graph_arm: `segment`)", ("no_shortcut_triangle", "no_shortcut_sides"),
             "additions/shortcuts.py"),
    Addition("shortcuts.detours", "A path edge whose observed reward fell short of r̂ gets a "
             "candidate beside it, up to half its length to either side: the one move "
             "outwards.", "(within shortcuts)", "graph", ("no_shortcut_detours",),
             "additions/shortcuts.py"),
    Addition("shortcuts.spacing", "Shortcut candidates keep 0.01 from the path's nodes (never "
             "less than δ): at δ = 0.005 the maze's exploration does not end.",
             "(within shortcuts)", "graph, graph_arm", (), "additions/shortcuts.py"),
    Addition("shortcuts.final_spacing", "Once every exploration schedule has ended (episode "
             "150), the spacing is δ: the route is found, only its nodes' places improve.",
             "(within shortcuts)", "graph", ("no_shortcut_final_spacing",),
             "additions/shortcuts.py"),
    Addition("shortcuts.goal_chord", "`final`: once the schedules end, on a straight final "
             "leg (within 1 % of the line to the nearest goal state) the chord runs to that "
             "goal state, not to p_{i+2}.", "(within shortcuts)", "graph",
             ("no_shortcut_goal_chord",), "additions/shortcuts.py"),
    Addition("blocked_cones", "A move stopped dead rules out the candidates and untried edges "
             "within `angle` (45°) of it from nodes within `radius` (0.05): without it the "
             "arm presses into the same obstacle from neighbouring nodes again and again.",
             "lines 16-17: a blocked move only replaces its edge", "graph, graph_arm",
             ("no_blocked_cones",), "additions/blocked.py"),
    Addition("blocked_cones.contact_angle", "Contact cones: a move stopped part way by contact "
             "also rules out, from the nodes near its start, the moves into its cone (this "
             "half-angle) that would go past where it stopped; null: off.",
             "(within blocked_cones)", "graph_arm (45°)", (), "additions/blocked.py"),
    Addition("blocked_variance", "A blocked move's target lowers var_σ around it, so the GP "
             "stops proposing candidates there.", "§4.2 var_σ", "graph, graph_arm",
             ("no_blocked_variance",), "additions/blocked.py"),
    Addition("goal_variance", "A candidate inside the goal measures its density among goal "
             "nodes only (its value is known: 0).", "§4.2 var_σ over all nodes",
             "graph, graph_arm", ("no_goal_variance",), "additions/goal_nodes.py"),
    Addition("goal_ends_exploration", "An episode ends at a goal node, so V^exp has no edge "
             "out of one and no exploration edge starts at one.",
             "§4.3-4.4 V^exp, §4.6 exploration edges", "graph, graph_arm",
             ("no_goal_ends_exploration",), "additions/graph_links.py"),
    Addition("link_came_from", "A new node also links to and from the node it was reached "
             "from, however far: otherwise a node reached by a long step can be a dead end.",
             "§4.6 insert_new_node: the neighbourhood only", "graph, graph_arm",
             ("no_link_came_from",), "additions/graph_links.py"),
    Addition("bound_gp_mean", "A candidate's GP mean is capped at V̂ (the weights can "
             "extrapolate above the optimistic bound) and is 0 inside the goal.",
             "§4.2 the GP posterior mean", "graph, graph_arm", ("no_bound_gp_mean",),
             "additions/bounds.py"),
    Addition("bound_exploration_edges", "An exploration edge is a target only if its σ, an "
             "optimistic return through it, beats the best return found so far.",
             "§4.6 exploration edges: any edge that shortens the path to its end",
             "graph, graph_arm", ("no_bound_exploration_edges",), "additions/bounds.py"),
    Addition("bound_edge_rewards", "An observed edge reward is capped at r̂ of the edge's own "
             "ends: line 20 snaps an arrival within δ to the node, so a move that stopped "
             "short would be recorded as quicker than the edge can be.",
             "§4.6 update_edge", "graph, graph_arm", ("no_bound_edge_rewards",),
             "additions/bounds.py"),
    Addition("path_refinement", "At a node of the best path, line 8's θexp_min is `factor` "
             "(0.1) times lower: late in a run the path's neighbourhood is dense at β and "
             "nearly every candidate there fails line 8 (on the arm it measured worse).",
             "§4.2 and line 8",
             "graph (off in graph_arm: worse on the arm)", ("no_path_refinement",),
             "additions/path_refinement.py"),
)

REMOVED = (
    Removed("heuristic_weight", "The exploration scores saw w·V̂ instead of V̂ (w > 1: "
            "greedier, w < 1: broader).", "On the arm (10 seeds, 3000 s) worse both ways: "
            "w = 1.5 median gap 12.8 % (first goal 648 s), w = 0.7 7.2 % (989 s), against "
            "4.39 % (439 s) with w = 1."),
    Removed("goal_bias_repeat: once", "The goal bias proposed the goal state from a node the "
            "first time only.", "On the arm (10 seeds, 3000 s) median gap 7.64 % against "
            "2.92 % with a proposal at every step."),
    Removed("goal_bias_repeat: until_missed", "... until a move from the node to the goal "
            "had missed.", "On the arm (10 seeds) 6.06 % against 2.92 %: worse on 5 seeds, "
            "better on 2."),
    Removed("goal_bias_repeat: until_repeated", "... but not again from the exact state a "
            "missed move started from.", "On the arm (20 seeds) 6.12 % against 6.38 %, first "
            "goal 688 s against 549 s: better on 9, worse on 7, not separable."),
    Removed("blocked_short", "A move stopped part way counted as blocked from where it "
            "stopped, so the dead-end cones acted there too.", "On the arm seeds 0 and 1 ended "
            "47.9 % and 17.3 % off, against 6.7 % and 11.8 % (it also prunes the passage); "
            "the puddle worlds bit-identical."),
    Removed("rescore_targets", "Re-scored the current θσ targets with today's V before each "
            "re-plan.", "No better on `puddle` (in the parameter sweeps that left the median "
            "above 2 %); the paper scores a candidate once."),
    Removed("new_states_only", "Line 8 also rejected a random candidate within δ of a node.",
            "`puddle`, 10 seeds: 0.53 % [0.47, 0.72] against 0.53 % [0.47, 0.76]; eight seeds "
            "within 0.01 points."),
    Removed("eligible_sigma_max", "σ_max, the top of the θσ window, taken over the items "
            "that may be targets only.", "`puddle`, 10 seeds: 1.20 % against 1.35 %, better "
            "on 5 of 10: within the seeds' spread."),
)


# the agent presets whose additions the table shows, as `graphrl train` composes them
PRESETS = ("graph", "graph_arm", "graph_paper")
Presets = dict[str, dict]  # preset -> its `agent.additions` (plain, unresolved)


def _shown(value) -> str:
    if value == "${controller.delta}":
        return "δ"
    if value is None:
        return "off"
    return f"`{str(value).lower() if isinstance(value, bool) else value}`"


def on_in(addition: Addition, presets: Presets | None) -> str:
    """Where the addition is on, read from the composed presets: the presets that compose
    it, or for a key within one (`shortcuts.region`), its value in each preset that has the
    addition. Without presets: the registry's own words."""
    if not presets:
        return addition.on
    name, _, sub = addition.key.partition(".")
    have = {p: (a.get(name) if isinstance(a, dict) else None) for p, a in presets.items()}
    if not sub:
        on = [p for p, v in have.items() if v is not None]
        return ", ".join(on) if on else "none"
    parts = [f"{p}: {_shown(v.get(sub))}" for p, v in have.items()
             if isinstance(v, dict) and sub in v]
    return "; ".join(parts) if parts else "none"


def code_of(addition: Addition) -> str:
    """Where the addition lives: from the agent's registry of additions when it loads (so the
    column follows the code), else as written here."""
    try:
        from graphrl.agents.graph.additions.registry import ADDITIONS
    except ImportError:
        return addition.where
    cls = ADDITIONS.get(addition.key.split(".")[0])
    if cls is None:
        return addition.where
    module = cls.__module__.removeprefix("graphrl.agents.graph.").replace(".", "/")
    return f"{module}.py (`{cls.__name__}`)"


def _effect(abl: Experiment | None, entry: str) -> str:
    """Removing it, per task: the median seed-by-seed change in the final gap with its
    95 % CI, and on how many seeds it is worse without the addition."""
    if abl is None:
        return "not run (`make extras`)"
    parts = []
    for task in abl.tasks():
        if not (abl.has(entry, task) and abl.has("none", task)):
            continue
        e = paired_effect(paired(abl, entry, "none", task))
        if not e["n"]:
            continue
        same = f", the same on {e['same']}" if e["same"] else ""
        # the change is over the seeds on which both reach the goal; a seed missing it
        # counts as worse (or better) below, never as a gap
        change = (f"{e['median']:+.2f} [{e['lo']:+.2f}, {e['hi']:+.2f}]" if e["n_both"]
                  else "no seed on which both reach the goal")
        if e["n_both"] and e["n_both"] < e["n"]:
            change += f" over the {e['n_both']} seeds both reach the goal"
        parts.append(f"{TASK_NAMES.get(task, task)} {change}, worse on "
                     f"{e['worse']}/{e['n']}{same}")
    return "; ".join(parts) or f"not run (no `{entry}` runs)"


def additions_block(abl: Experiment | None, presets: Presets | None = None) -> str:
    """The two tables of docs/additions.md: the additions that remain (where each is on,
    read from the composed presets when given, and the ablation's effect of switching each
    off) and those removed."""
    lines = ["| addition (`agent.additions.…`) | what it does | paper part it changes | on in | "
             "ablation: final gap without it minus with it, median [95 % CI] (points), seeds "
             "worse without it | code (`graphrl/agents/graph/`) |",
             "|---|---|---|---|---|---|"]
    for a in REMAINING:
        effect = "; ".join(f"`{e}`: {_effect(abl, e)}" for e in a.entries) or \
            "no ablation entry"
        lines.append(f"| `{a.key}` | {a.what} | {a.paper} | {on_in(a, presets)} | {effect} | "
                     f"{code_of(a)} |")
    lines += ["", "Removed (off in every preset, measured no better; their switches are gone):",
              "", "| removed | what it did | what it measured |", "|---|---|---|"]
    lines += [f"| `{r.key}` | {r.what} | {r.measured} |" for r in REMOVED]
    if abl is not None:
        lines += ["", f"Ablation: `experiment=ablation`, {_seeds(abl)} per entry and task, "
                  "900 s; positive: worse without the addition; the interval is a percentile "
                  "bootstrap over the seeds' differences. The full table, with `paper` "
                  "(Algorithm 1 as written), is in [extras.md](extras.md)."]
    return "\n".join(lines)


def _seeds(abl: Experiment) -> str:
    n = sorted(set(abl.summary.n_seeds))
    return f"{n[0]} seeds" if len(n) == 1 else f"{n[0]}-{n[-1]} seeds"
