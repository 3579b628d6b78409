"""§4.3 insert_exploration_node: the exploration queue Q and its θσ targets.

Q holds exploration nodes (candidates x̃ that passed the var_σ test, §4.2) and exploration
edges (optimistic edges that would shorten a visited path, §4.6), ranked by their score σ.
The items within θσ of σ_max are the *targets*: the terminals of V^exp (§4.4).

Every change to Q that can move a planner exit goes through this class, which records the
parents it touches in `changed` (see `take_changed`): the exits of V and V^exp at a node are
the best exit values of that node's items, so they must be re-set exactly at those parents.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numba import njit

NODE, EDGE = 0, 1  # item kinds: exploration node x̃ / exploration edge e

INITIAL_CAPACITY = 4096  # items; the arrays double when full
# consumed items are dropped from the arrays once they are an eighth of the live ones (and
# at least this many): every step's θσ scan is O(n), a compaction costs about one
# millisecond (puddle, seed 0: 17 compactions; the scan 5,400 items a step, not 7,900)
COMPACT_MIN = 256
COMPACT_FRACTION = 8


class ExplorationQueue:
    """Q: exploration nodes and exploration edges, ranked by their score σ.

    Stored as flat arrays rather than a heap: the agent needs σ_max, the set of items within
    θσ of it, and the items near a point, each a vectorised scan over a few thousand entries.
    An item's `exit_value` is the reward of its virtual terminal edge from `parent`.
    """

    def __init__(self, dim: int, capacity: int = INITIAL_CAPACITY) -> None:
        self.dim = dim
        self.n = 0
        self.kind = np.zeros(capacity, dtype=np.int8)
        self.parent = np.zeros(capacity, dtype=np.int64)
        self.edge = np.full(capacity, -1, dtype=np.int64)
        self.pos = np.zeros((capacity, dim))
        self.sigma = np.zeros(capacity)
        self.exit_value = np.zeros(capacity)
        self.active = np.zeros(capacity, dtype=bool)
        self.n_active = 0  # active items, kept as they change (compact asks every step)
        # items within θσ of σ_max as of the last `select_targets` (the terminals of V^exp)
        self.in_targets = np.zeros(capacity, dtype=bool)
        # each parent's items, ascending (consumed ones are dropped when read, see best_exits)
        self.by_parent: dict[int, np.ndarray] = {}
        # nodes whose exits (best exit value among their items) may have changed since the
        # planners last read them: the one place this state lives, drained by take_changed
        self.changed: set[int] = set()

    def compact(self) -> None:
        """Drop the inactive items, keeping the live ones in their order (ids renumbered).

        Only called where no caller holds an item id (the start of `select_targets`). The
        order of items, of every `by_parent` list and of the targets is unchanged, and an
        inactive item is never read again, so nothing the agent computes changes.
        """
        n = self.n
        m = self.n_active
        if n - m < max(m // COMPACT_FRACTION, COMPACT_MIN):
            return
        live = np.flatnonzero(self.active[:n])
        for name in ("kind", "parent", "edge", "sigma", "exit_value", "active", "in_targets"):
            a = getattr(self, name)
            a[:m] = a[live]
        self.pos[:m] = self.pos[live]
        self.active[m:n] = False
        self.in_targets[m:n] = False
        parents = self.parent[:m]
        order = np.argsort(parents, kind="stable")  # each parent's items stay ascending
        keys, starts = np.unique(parents[order], return_index=True)
        self.by_parent = (dict(zip(keys.tolist(), np.split(order, starts[1:]), strict=True))
                          if m else {})
        self.n = m

    def _grow(self, extra: int) -> None:
        need = self.n + extra
        if need <= len(self.kind):
            return
        size = max(need, 2 * len(self.kind))
        for name in ("kind", "parent", "edge", "sigma", "exit_value", "active", "in_targets"):
            old = getattr(self, name)
            new = np.zeros(size, dtype=old.dtype) if name != "edge" else np.full(size, -1)
            new[: self.n] = old[: self.n]
            setattr(self, name, new)
        pos = np.zeros((size, self.dim))
        pos[: self.n] = self.pos[: self.n]
        self.pos = pos

    def _push(self, kind: int, parents: np.ndarray, pos: np.ndarray, sigma: np.ndarray,
              exit_value: np.ndarray, edge: np.ndarray | None = None) -> np.ndarray:
        """Append items (ids in the given order); each parent's list gains its ids in order."""
        m = len(sigma)
        if not m:
            return np.zeros(0, dtype=np.int64)
        self._grow(m)
        ids = np.arange(self.n, self.n + m, dtype=np.int64)
        parents = np.asarray(parents, dtype=np.int64)
        self.kind[ids] = kind
        self.parent[ids] = parents
        self.pos[ids] = pos
        self.sigma[ids] = sigma
        self.exit_value[ids] = exit_value
        self.edge[ids] = -1 if edge is None else edge
        self.active[ids] = True
        self.n_active += m
        if m == 1 or (parents == parents[0]).all():
            groups = [(int(parents[0]), ids)]
        else:  # the parents in order of first appearance, as one push after another would
            keys, first = np.unique(parents, return_index=True)
            groups = [(int(p), ids[parents == p]) for p in keys[np.argsort(first)]]
        for parent, own in groups:
            old = self.by_parent.get(parent)
            self.by_parent[parent] = own if old is None else np.concatenate([old, own])
        self.n += m
        self.changed.update(parents.tolist())
        return ids

    def insert_exploration_node(self, parent: int, candidates: np.ndarray, sigma: np.ndarray,
                                exit_value: np.ndarray) -> np.ndarray:
        """Line 9: put the candidates x̃ (created at `parent`) on Q with their scores σ."""
        return self._push(NODE, np.full(len(sigma), parent), candidates, sigma, exit_value)

    def insert_exploration_edge(self, edge: int, parent: int, end: np.ndarray, sigma: float,
                                exit_value: float) -> np.ndarray:
        """§4.6: put the untried edge `edge` (parent -> end) on Q as an exploration edge."""
        return self.insert_exploration_edges(np.array([edge]), np.array([parent]), end[None],
                                             np.array([sigma]), np.array([exit_value]))

    def insert_exploration_edges(self, edges: np.ndarray, parents: np.ndarray,
                                 ends: np.ndarray, sigma: np.ndarray,
                                 exit_value: np.ndarray) -> np.ndarray:
        """`insert_exploration_edge` for each edge in turn, in one batch."""
        return self._push(EDGE, parents, ends, sigma, exit_value, edge=edges)

    def deactivate(self, ids: np.ndarray) -> None:
        """Drop items from Q (consumed, invalidated or pruned); their parents' exits change."""
        ids = np.asarray(ids, dtype=np.int64)
        ids = np.unique(ids[self.active[ids]])  # an id given twice is dropped once
        self.active[ids] = False
        self.n_active -= len(ids)
        self.changed |= set(self.parent[ids].tolist())

    def set_exit_values(self, ids: np.ndarray, exit_value: np.ndarray) -> None:
        """Replace the exit values of items (a re-score); parents of changed ones are marked."""
        moved = exit_value != self.exit_value[ids]
        self.exit_value[ids] = exit_value
        self.changed |= set(self.parent[ids[moved]].tolist())

    def take_changed(self) -> list[int]:
        """The parents whose exits must be re-set, in increasing order; forgets them.

        Sorted so the order never depends on set iteration (the planners' results do not
        depend on it: they only mark the nodes pending, see `PrioritizedSweeping`).
        """
        parents = sorted(self.changed)
        self.changed = set()
        return parents

    def active_ids(self) -> np.ndarray:
        return np.flatnonzero(self.active[: self.n])

    def live_items(self, parent: int) -> np.ndarray:
        """The parent's active items, in the order they were queued."""
        ids = self.by_parent.get(parent)
        if ids is None:
            return np.zeros(0, dtype=np.int64)
        return ids[self.active[ids]]

    def item_ends(self, ids: np.ndarray, edge_dst: np.ndarray) -> np.ndarray:
        """The node each item leads to: an exploration edge's end, -1 for an exploration node.

        `edge_dst` (the graph's edge ends) is read for edge items only: before the first edge
        there is no end to read.
        """
        ends = np.full(len(ids), -1, dtype=np.int64)
        on_edge = self.kind[ids] != NODE
        ends[on_edge] = edge_dst[self.edge[ids[on_edge]]]
        return ends

    def select_targets(self, path_value: np.ndarray, theta_sigma: float,
                       stale_edges: Callable[[np.ndarray], np.ndarray],
                       edge_floor: float = -np.inf) -> None:
        """The targets: active items with σ >= σ_max - θσ (exploration edges also > edge_floor,
        which an addition may raise from the paper's -inf); σ_max is over all active items.

        σ = c(x^S, parent) + exit reward: the path part follows the visited graph as it
        improves; the exit reward (V̂ or V at insertion) stays as it was scored. An
        exploration edge among the targets that `stale_edges` rejects leaves Q, which can
        lower σ_max, so the selection repeats until no target is stale.
        """
        self.compact()
        n = self.n
        path_value = np.asarray(path_value, dtype=float)
        while True:
            # σ of the active items and σ_max, then the targets and the parents whose
            # targets changed, each one compiled pass (the same floats as numpy's)
            best, valid = _sigma_max(self.active, self.parent, self.exit_value, self.sigma,
                                     path_value, n)
            changed, edge_targets = _apply_targets(self.active, self.kind, self.sigma,
                                                   self.in_targets, self.parent, n,
                                                   best - float(theta_sigma),
                                                   float(edge_floor), valid)
            # a parent whose target flipped back in a later round is re-set for nothing
            self.changed.update(changed.tolist())
            if not len(edge_targets):
                break  # no exploration edge among the targets: none can be stale
            stale = stale_edges(edge_targets)
            if not len(stale):
                break
            self.deactivate(stale)

    def node_items_near(self, x: np.ndarray, radius: float) -> np.ndarray:
        ids = self.active_ids()
        ids = ids[self.kind[ids] == NODE]
        d2 = np.sum((self.pos[ids] - x) ** 2, axis=1)
        return ids[d2 <= radius * radius]

    def planner_exits(self, parent: int) -> tuple[float | None, float | None]:
        """The parent's best exit values for the planners: among its exploration nodes (V)
        and among its θσ targets (V^exp); None where it has none. The same values as
        `best_exits(parent, (kind == NODE, in_targets))`, in one compiled pass."""
        ids = self.by_parent.get(parent)
        if ids is None:
            return None, None
        live, node_exit, has_node, target_exit, has_target = _planner_exits(
            ids, self.active, self.kind, self.in_targets, self.exit_value)
        self.by_parent[parent] = live  # prune consumed items as we go
        return (float(node_exit) if has_node else None,
                float(target_exit) if has_target else None)

    def best_exit(self, parent: int, mask: np.ndarray | None = None) -> float | None:
        """Best exit value among the parent's active items (optionally within `mask`)."""
        return self.best_exits(parent, (mask,))[0]

    def best_exits(self, parent: int,
                   masks: tuple[np.ndarray | None, ...]) -> list[float | None]:
        """`best_exit` for each mask, from one read of the parent's items."""
        items = self.live_items(parent)
        if parent in self.by_parent:
            self.by_parent[parent] = items  # prune consumed items as we go
        best: list[float | None] = []
        for mask in masks:
            sel = items if mask is None or not len(items) else items[mask[items]]
            best.append(float(self.exit_value[sel[np.argmax(self.exit_value[sel])]])
                        if len(sel) else None)
        return best


@njit(cache=True)
def _sigma_max(active, parent, exit_value, sigma, path_value, n: int):
    """σ = c(x^S, parent) + exit value of every active item (written to ``sigma``) and
    σ_max, with whether there are targets at all: not if nothing is active, nor if any σ
    is NaN (numpy's max would be NaN then, and no σ >= NaN)."""
    best = -np.inf
    n_active = 0
    has_nan = False
    for i in range(n):
        if active[i]:
            v = path_value[parent[i]] + exit_value[i]
            sigma[i] = v
            n_active += 1
            if v != v:
                has_nan = True
            elif v > best:
                best = v
    return best, n_active > 0 and not has_nan


@njit(cache=True)
def _apply_targets(active, kind, sigma, in_targets, parent, n: int, bound: float,
                   edge_floor: float, valid: bool):
    """in_targets[:n] = the active items with σ >= bound (an exploration edge also needs
    σ > edge_floor; none unless ``valid``). Returns the parents of the items that flipped
    (whose V^exp exits may move) and the exploration edges among the targets (ascending)."""
    changed = np.empty(n, dtype=np.int64)
    edges = np.empty(n, dtype=np.int64)
    m = 0
    e = 0
    for i in range(n):
        t = (valid and active[i] and sigma[i] >= bound
             and (kind[i] != EDGE or sigma[i] > edge_floor))
        if t != in_targets[i]:
            changed[m] = parent[i]
            m += 1
            in_targets[i] = t
        if t and kind[i] == EDGE:
            edges[e] = i
            e += 1
    return changed[:m], edges[:e]


@njit(cache=True)
def _planner_exits(ids, active, kind, in_targets, exit_value):
    """The active ones of ``ids`` and the largest exit value among those that are
    exploration nodes and among those that are targets (a NaN wins, as in numpy's argmax:
    the first NaN is the maximum), with whether each set is non-empty."""
    live = np.empty(len(ids), dtype=np.int64)
    m = 0
    best_node, best_target = -np.inf, -np.inf
    has_node, has_target = False, False
    for j in range(len(ids)):
        i = ids[j]
        if not active[i]:
            continue
        live[m] = i
        m += 1
        v = exit_value[i]
        if kind[i] == NODE and not (has_node and (best_node != best_node or v <= best_node)):
            best_node, has_node = v, True
        if in_targets[i] and not (has_target and (best_target != best_target
                                                 or v <= best_target)):
            best_target, has_target = v, True
    return live[:m], best_node, has_node, best_target, has_target
