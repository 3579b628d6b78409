"""§4.2 exploration_score: σ(x̃) = c(x^S, x̃) + V̂(x̃) and var_σ(x̃) by local GP regression.

The GP's prior mean is the optimistic value V̂ of the prior; its training points are the
nearest nodes with their task values V (§4.4). Its variance measures the sampling density
around x̃, which line 8 of Algorithm 1 compares with θexp_min.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.linalg import _umath_linalg  # np.linalg.solve's gufunc

from graphrl.agents.common.state_graph import StateGraph
from graphrl.agents.graph import gp_kernels
from graphrl.agents.graph.hooks import PAPER, Addition
from graphrl.tasks.base import Prior


@dataclass(frozen=True)
class GPPrediction:
    mean: np.ndarray  # posterior mean of the value, (m,)
    var: np.ndarray   # posterior variance (kernel amplitude 1), (m,)


def se_kernel(sq_dist: np.ndarray, beta: float) -> np.ndarray:
    """k(x, x') = exp(-d(x, x')² / (2β²))."""
    return np.exp(-sq_dist / (2.0 * beta * beta))


def local_gp(query: np.ndarray, train_x: np.ndarray, train_y: np.ndarray,
             prior_query: np.ndarray, prior_train: np.ndarray, beta: float,
             noise: float) -> GPPrediction:
    """GP posterior at m query points, each from its own k training points (batched).

    query (m, d); train_x (m, k, d); train_y, prior_train (m, k); prior_query (m,).
    The prior mean is the optimistic estimate V̂, so far from the training points the
    prediction returns to V̂ and the variance to 1.

    The arithmetic is that of the plain numpy version (`local_gp_reference`). In 2-D and
    3-D compiled kernels do more of it where a probe at first use finds them equal to the
    numpy calls bit for bit (`_compiled_paths`: einsum's order of summation, exp and the
    LAPACK solve depend on how numpy and scipy were built for this machine): one kernel
    for all of it (`fused`), or kernels around numpy's exp and solve (`parts`). Otherwise
    compiled kernels do only the elementwise parts around numpy's einsum, exp and solve.
    """
    train_x = np.ascontiguousarray(train_x, dtype=float)
    path = (_compiled_paths()[0] if train_x.shape[2] in (2, 3) and train_x.shape[1]
            else "split")
    return _PATHS[path](query, train_x, train_y, prior_query, prior_train, beta, noise)


def _local_gp_split(query, train_x, train_y, prior_query, prior_train, beta, noise):
    diff = gp_kernels.pair_differences(train_x)
    sq = np.einsum("mijd,mijd->mij", diff, diff)
    # one exp for the Gram matrices and k*: -d² / (2β²) of both, end to end
    e = np.exp(gp_kernels.exp_arguments(sq, train_x, np.ascontiguousarray(query, dtype=float),
                                        2.0 * beta * beta))
    gram, k_star, rhs = gp_kernels.systems(e, train_y.astype(float, copy=False),
                                           prior_train.astype(float, copy=False), noise,
                                           train_x.shape[0], train_x.shape[1])
    sol = _solve(gram, rhs)  # (m, k, 2)
    mean = prior_query + np.einsum("mk,mk->m", k_star, sol[..., 0])
    var = 1.0 - np.einsum("mk,mk->m", k_star, sol[..., 1])
    return GPPrediction(mean=mean, var=np.maximum(var, 0.0))


def _local_gp_parts(query, train_x, train_y, prior_query, prior_train, beta, noise):
    # the split path with its einsums compiled: numpy's exp and LAPACK solve in between
    e = np.exp(gp_kernels.kernel_arguments(np.ascontiguousarray(query, dtype=float),
                                           train_x, 2.0 * beta * beta))
    gram, k_star, rhs = gp_kernels.systems(e, train_y.astype(float, copy=False),
                                           prior_train.astype(float, copy=False), noise,
                                           train_x.shape[0], train_x.shape[1])
    mean, var = gp_kernels.posterior_sums(np.asarray(prior_query, dtype=float), k_star,
                                          _solve(gram, rhs))
    return GPPrediction(mean=mean, var=var)


def _local_gp_fused(query, train_x, train_y, prior_query, prior_train, beta, noise):
    mean, var = gp_kernels.local_gp_fused(
        np.ascontiguousarray(query, dtype=float), train_x,
        np.ascontiguousarray(train_y, dtype=float), np.asarray(prior_query, dtype=float),
        np.ascontiguousarray(prior_train, dtype=float), 2.0 * beta * beta, float(noise))
    return GPPrediction(mean=mean, var=var)


def gp_path() -> str | None:
    """The path `local_gp` takes in 2-D and 3-D in this process (None: not asked yet)."""
    return _AGREE[0][0] if _AGREE else None


_PATHS = {"fused": _local_gp_fused, "parts": _local_gp_parts, "split": _local_gp_split}
_AGREE: list[tuple[str, ...]] = []  # the probe's verdict, once per process


def _compiled_paths() -> tuple[str, ...]:
    """The paths of `local_gp` that give the split path's floats here, fastest first and
    `split` last: asked once, on fixed random systems like the agent's (2-D and 3-D, 10
    neighbours, near and far). On a machine whose numpy has its own SIMD exp (AVX-512),
    numba's exp differs from it in the last bit on about 5 % of arguments, and scipy's
    LAPACK from numpy's: there only `parts` agrees."""
    if not _AGREE:
        probe = np.random.default_rng(0)  # a fixed probe, not a draw of any run
        same = {"fused": True, "parts": True}
        for d in (2, 3):
            for scale in (1.0, 0.05):
                m, k = 64, 10
                args = (probe.uniform(0, 1, (m, d)) * scale,
                        probe.uniform(0, 1, (m, k, d)) * scale, probe.normal(size=(m, k)),
                        probe.normal(size=m), probe.normal(size=(m, k)), 0.05, 1e-3)
                ref = _local_gp_split(*args)
                for name in same:
                    got = _PATHS[name](*args)
                    same[name] &= (np.array_equal(got.mean, ref.mean, equal_nan=True)
                                   and np.array_equal(got.var, ref.var, equal_nan=True))
        _AGREE.append(tuple(name for name, ok in same.items() if ok) + ("split",))
    return _AGREE[0]


def local_gp_reference(query: np.ndarray, train_x: np.ndarray, train_y: np.ndarray,
                       prior_query: np.ndarray, prior_train: np.ndarray, beta: float,
                       noise: float) -> GPPrediction:
    """`local_gp` in plain numpy: the definition its results are checked against."""
    diff = train_x[:, :, None, :] - train_x[:, None, :, :]
    gram = se_kernel(np.einsum("mijd,mijd->mij", diff, diff), beta)
    gram += noise * np.eye(train_x.shape[1])
    k_star = se_kernel(np.sum((train_x - query[:, None, :]) ** 2, axis=-1), beta)
    rhs = np.stack([train_y - prior_train, k_star], axis=-1)
    sol = np.linalg.solve(gram, rhs)  # (m, k, 2)
    mean = prior_query + np.einsum("mk,mk->m", k_star, sol[..., 0])
    var = 1.0 - np.einsum("mk,mk->m", k_star, sol[..., 1])
    return GPPrediction(mean=mean, var=np.maximum(var, 0.0))


def _solve(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """np.linalg.solve of stacked float64 systems (m, k, k) x (m, k, 2): the same LAPACK
    gufunc and error handling, without the wrapper's type and shape checks."""
    with np.errstate(call=_singular, invalid="call", over="ignore", divide="ignore",
                     under="ignore"):
        return _umath_linalg.solve(a, b, signature="dd->d")


def _singular(err: str, flag: int) -> None:
    raise np.linalg.LinAlgError("Singular matrix")


@dataclass(frozen=True)
class Score:
    """exploration_score of a batch of candidates."""

    sigma: np.ndarray       # σ(x̃) = c(x^S, parent) + exit_value
    var: np.ndarray         # var_σ(x̃)
    exit_value: np.ndarray  # r̂(parent, x̃) + V̂(x̃): the reward of the virtual exit edge

    @classmethod
    def empty(cls) -> Score:
        return cls(np.zeros(0), np.zeros(0), np.zeros(0))


class ExplorationScorer:
    """σ and var_σ of candidates from the local GP over the nodes' task values V."""

    def __init__(self, prior: Prior, graph: StateGraph, beta: float, gp_neighbours: int,
                 gp_noise: float, value: Callable[[np.ndarray], np.ndarray],
                 path_value: Callable[[np.ndarray], np.ndarray],
                 hooks: Addition = PAPER) -> None:
        self.prior, self.graph = prior, graph
        self.controller = prior.controller
        self.beta, self.gp_neighbours, self.gp_noise = beta, gp_neighbours, gp_noise
        self.value, self.path_value = value, path_value  # V(·) and c(x^S, ·)
        self.hooks = hooks  # the additions' say in V̂(x̃) and var_σ(x̃)
        self._node_v_hat = np.zeros(0)  # V̂ at each node, computed once (see add_node)

    def add_node(self, x: np.ndarray) -> None:
        # V̂ at the nodes, once: the GP needs it at every training point of every query
        self._node_v_hat = np.append(self._node_v_hat, self.prior.optimistic_value(x[None]))

    def gp_predict(self, points: np.ndarray,
                   v_hat: np.ndarray | None = None) -> GPPrediction:
        """V̂ posterior from the task values V of the nearest nodes (local GP); `v_hat` is
        the prior's V̂ at the points, if the caller has it already."""
        g = self.graph
        idx = g.k_nearest_ids(points, self.gp_neighbours)
        train_x = g.positions[idx]
        prior_train = self._node_v_hat[idx]
        train_y = self.value(idx)
        # nodes that cannot reach any terminal carry no information beyond the prior
        train_y = np.where(np.isfinite(train_y), train_y, prior_train)
        if v_hat is None:
            v_hat = self.prior.optimistic_value(points)
        return local_gp(points, train_x, train_y, v_hat, prior_train, self.beta,
                        self.gp_noise)

    def gp_variance(self, points: np.ndarray) -> np.ndarray:
        """The GP's posterior variance alone. It does not depend on the prior mean V̂ at the
        points (only the mean does), so V̂ is not computed: on the arm each V̂ is a query of
        the goal's inverse-kinematics sample."""
        return self.gp_predict(points, np.zeros(len(points))).var

    def exploration_score(self, candidates: np.ndarray, parent: int) -> Score:
        """Line 7: σ(x̃) and var_σ(x̃) of candidates created at node `parent`."""
        return self.score(candidates, parent)

    def score(self, candidates: np.ndarray, parents: np.ndarray | int) -> Score:
        """exploration_score of candidates, each with its own parent node (or all with the
        same one: an int broadcasts, with the same floats as an array of it)."""
        if not len(candidates):
            return Score.empty()
        prior_v_hat = self.prior.optimistic_value(candidates)
        pred = self.gp_predict(candidates, prior_v_hat)
        # with an unknown goal only visited states may be tested for membership
        in_goal = (self.prior.in_goal(candidates) if self.prior.goal_known
                   else np.zeros(len(candidates), dtype=bool))
        v_hat = self.hooks.gp_mean(pred.mean, prior_v_hat, in_goal)
        var = self.hooks.variance(candidates, in_goal, pred.var)
        r_hat = -self.controller.planned_duration(self.graph.positions[parents], candidates)
        exit_value = r_hat + v_hat
        sigma = self.path_value(parents) + exit_value
        return Score(sigma=sigma, var=var, exit_value=exit_value)
