"""Line 13's choice among the options at a node (graphrl/agents/graph/selection.py)."""

from __future__ import annotations

import numpy as np

from graphrl.agents.graph.selection import Options, _best_moving


def _options(values: list[float]) -> Options:
    n = len(values)
    return Options(np.array(values, dtype=float), np.arange(n, dtype=np.int64),
                   np.full(n, -1, dtype=np.int64))


def test_the_best_option_wins_and_ties_go_to_the_earlier_one():
    o = _options([-2.0, -1.0, -1.5, -1.0])
    assert _best_moving(o, lambda o, i: True) == 1


def test_options_that_do_not_move_or_have_no_finite_value_are_skipped():
    o = _options([np.inf, np.nan, -1.0, -0.5, -3.0, -np.inf])
    tried: list[int] = []

    def moves(o: Options, i: int) -> bool:
        tried.append(i)
        return i != 3  # the best finite option (-0.5) is within δ of the state

    assert _best_moving(o, moves) == 2
    assert tried == [3, 2]  # best first, and no further than the first that moves


def test_nothing_that_moves_gives_none():
    assert _best_moving(_options([-1.0, -2.0]), lambda o, i: False) is None
    assert _best_moving(_options([np.nan, -np.inf]), lambda o, i: True) is None
    assert _best_moving(_options([]), lambda o, i: True) is None


def test_minus_zero_ties_with_zero():
    # a sort on (-value, index) treats -0.0 and 0.0 as equal: the earlier option wins
    assert _best_moving(_options([-0.0, 0.0]), lambda o, i: True) == 0
    assert _best_moving(_options([0.0, -0.0]), lambda o, i: True) == 0


def test_the_compiled_choice_is_the_python_one_with_select_action_s_move_test():
    """`_best_moving_compiled` against `_best_moving` with the distance test of
    `select_action`, on random options: ties, ±0, non-finite values, exploration nodes
    (a position of their own) and targets within δ of the state."""
    from graphrl.agents.graph.selection import _best_moving_compiled
    from graphrl.tasks.base import Prior

    rng = np.random.default_rng(3)
    delta = 0.01
    for _ in range(3000):
        d = int(rng.choice([2, 3]))
        positions, item_pos = rng.uniform(size=(20, d)), rng.uniform(size=(30, d))
        state = positions[int(rng.integers(20))] + rng.choice([0.0, 0.005, 0.5])
        n = int(rng.integers(0, 12))
        value = rng.choice([-1.0, -0.5, -0.0, 0.0, np.inf, -np.inf, np.nan], size=n)
        value = np.where(rng.uniform(size=n) < 0.5, -rng.uniform(size=n), value)
        node = np.where(rng.uniform(size=n) < 0.5, rng.integers(0, 20, n), -1)
        item = np.where(node < 0, rng.integers(0, 30, n), -1)
        o = Options(value, node.astype(np.int64), item.astype(np.int64))

        def moves(o: Options, i: int, item_pos=item_pos, positions=positions,
                  state=state) -> bool:
            t = item_pos[o.item[i]] if o.node[i] < 0 else positions[o.node[i]]
            return (np.isfinite(o.value[i])
                    and float(Prior.distance(t, state)) > delta)

        assert _best_moving_compiled(o, item_pos, positions, state, delta) == \
            _best_moving(o, moves)
