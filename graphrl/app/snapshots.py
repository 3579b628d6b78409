"""Which snapshots a run takes, and what a picture snapshot keeps.

`snapshots.times` and `snapshots.first_goal` save all of the agent's tables (Fig. 2 and its
claims read them). `snapshots.every` adds pictures of a graph agent's graph for
`graphrl animate`: only what is drawn (the nodes with their values, the traversed edges,
the greedy path), so that keeping them by default costs little disk.
"""

from __future__ import annotations

import pyarrow as pa

from graphrl.app.config import SnapshotConfig

# the columns of graph_nodes a picture draws (besides the state's x0, x1, ...)
_NODE_COLUMNS = ("node", "in_goal", "value")
_EDGE_COLUMNS = ("src", "dst", "visited")


def snapshot_label(t: float) -> str:
    """A time snapshot's directory name (`graphrl.training.train` names them so)."""
    return f"t{t:g}"


def picture_times(snapshots: SnapshotConfig, max_training_time: float,
                  graph_agent: bool) -> list[float]:
    """Training times of the picture snapshots: every `every` seconds before the budget
    ends (the final graph is the run's own), none for agents without a graph, and none
    where `times` already takes a full snapshot."""
    if snapshots.every is None or not graph_agent:
        return []
    full = {snapshot_label(t) for t in snapshots.times}
    times, k = [], 1
    while k * snapshots.every < max_training_time:
        t = k * snapshots.every
        if snapshot_label(t) not in full:
            times.append(t)
        k += 1
    return times


def picture_tables(tables: dict[str, pa.Table]) -> dict[str, pa.Table]:
    """The graph tables cut to what a picture draws: the queue of exploration targets and
    the untraversed edges are most of a graph's bytes and are not drawn."""
    nodes = tables["graph_nodes"]
    nodes = nodes.select([c for c in nodes.column_names if c in _NODE_COLUMNS or c[:1] == "x"])
    edges = tables["graph_edges"].select(list(_EDGE_COLUMNS))
    # a boolean mask, not a compute expression: ten times faster on a small table
    edges = edges.filter(edges.column("visited").combine_chunks())
    return {"graph_nodes": _narrow(nodes), "graph_edges": _narrow(edges)}


def _narrow(table: pa.Table) -> pa.Table:
    """32-bit numbers: a picture needs no more, and its files are then half the size."""
    narrow = {pa.float64(): pa.float32(), pa.int64(): pa.int32()}
    return table.cast(pa.schema([f.with_type(narrow.get(f.type, f.type))
                                 for f in table.schema]))
