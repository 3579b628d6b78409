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
