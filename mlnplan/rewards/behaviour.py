"""The behaviour model: Pr(b | t), the probability of a demonstration under a grounded task.

The agent follows a Boltzmann (softmax) policy over the four moves plus a virtual
*terminate* action, on the optimal action values of the task's reward: reward 1 for
terminating in a state where the task formula holds, 0 for everything else, discount γ.
Terminating ends the episode. With d(s) the number of moves from s to a goal state, the
values are V(s) = γ^d(s) (0 when the goal is unreachable), Q(s, terminate) = [goal(s)] and
Q(s, move) = γ V(s'). A demonstration's probability is the product of π(a_t | s_t) over its
moves times π(terminate | s_T) at its last state:

    π(a | s) = exp(Q(s, a) / τ) / Σ_a' exp(Q(s, a') / τ),   τ = 0.005, γ = 0.99.

The policy is planning (value iteration), not MLN inference, so it stays in Python; its
softmax is the engine's shared one (:mod:`mlnplan.inference.numeric`). This reproduces the
trajectory caches of the original implementation
(``tests/test_rewards_behaviour.py``).

Example
-------
>>> from mlnplan.rewards.world import parse_state, replay
>>> s = parse_state("room,1,0,10,6,4 room,3,6,10,10,4 room,0,0,4,10,0 door,3,4,3,3 "
...                 "door,8,4,8,3 door,5,6,6,6 agent,8,6")
>>> states = replay(s, ["west", "west", "west"])
>>> round(trajectory_likelihood(states, ["west"] * 3, "agentInRoom(agent0, room0)"), 12)
0.480463386055
"""

from __future__ import annotations

import math

import numpy as np

from mlnplan.errors import DataError
from mlnplan.inference.numeric import logsumexp, softmax
from mlnplan.rewards.planner import graph_for
from mlnplan.rewards.world import ACTIONS

TAU = 0.005
GAMMA = 0.99
TERMINATE = "terminate"


VALUES = ("exact", "original")


def action_values(states, goal, *, gamma: float = GAMMA, values: str = "exact") -> np.ndarray:
    """Q values of (north, south, east, west, terminate) in each of ``states`` for ``goal``.

    Parameters
    ----------
    states : sequence of State
    goal : str or Formula
    gamma : float
    values : {"exact", "original"}
        ``"exact"``: optimal values V = γ^d. ``"original"``: the values the original
        implementation computes when it plans from these states (a demonstration, in order)
        and their neighbours (:mod:`mlnplan.rewards.partial_vi`).

    Returns
    -------
    ndarray, shape (len(states), 5)
    """
    states = list(states)
    if not states:
        raise DataError("no states given")
    if values not in VALUES:
        raise ValueError(f"values must be one of {', '.join(VALUES)}, not {values!r}")
    g = graph_for(states[0])
    idx = np.array([g.index(s) for s in states])
    _, succ = g.arrays()
    goal_m, dist = g.goal_and_distances(goal)
    if values == "original":
        from mlnplan.rewards.partial_vi import original_action_values

        return original_action_values(g, goal_m, idx, gamma=gamma)
    value = np.where(dist >= 0, gamma ** np.maximum(dist, 0).astype(float), 0.0)
    q = np.empty((len(idx), 5))
    q[:, :4] = gamma * value[succ[idx]]
    q[:, 4] = goal_m[idx].astype(float)
    return q


def policy(states, goal, *, tau: float = TAU, gamma: float = GAMMA, values: str = "exact") -> np.ndarray:
    """Boltzmann action probabilities (north, south, east, west, terminate) per state."""
    q = action_values(states, goal, gamma=gamma, values=values) / tau
    return softmax(q, axis=1)


def trajectory_log_likelihood(states, actions, goal, *, tau: float = TAU, gamma: float = GAMMA,
                              terminate: bool = True, values: str = "exact") -> float:
    """Natural log of :func:`trajectory_likelihood`."""
    states = list(states)
    actions = list(actions)
    if len(states) != len(actions) + 1:
        raise DataError(f"a demonstration of {len(actions)} actions needs {len(actions) + 1} states, "
                        f"got {len(states)}")
    cols = []
    for a in actions:
        if a not in ACTIONS:
            raise DataError(f"unknown action {a!r} in a demonstration; known: {', '.join(ACTIONS)}")
        cols.append(ACTIONS.index(a))
    if terminate:
        cols.append(4)
    if not cols:
        return 0.0
    q = action_values(states, goal, gamma=gamma, values=values)[:len(cols)] / tau
    logp = q[np.arange(len(cols)), cols] - logsumexp(q, axis=1)
    return float(logp.sum())


def trajectory_likelihood(states, actions, goal, *, tau: float = TAU, gamma: float = GAMMA,
                          terminate: bool = True, values: str = "exact") -> float:
    """Pr(b | t): probability of the demonstration (``states``, ``actions``) under ``goal``.

    Parameters
    ----------
    states : sequence of State
        The recorded states, start first (one more than actions).
    actions : sequence of str
        Moves from {north, south, east, west}.
    goal : str or Formula
        The grounded task (a label such as ``"blockInRoom(block0, room1)"`` or a formula).
    tau, gamma : float
        Boltzmann temperature and discount.
    terminate : bool
        Include the virtual terminate step at the last state (the original model does).
    values : {"exact", "original"}
        Optimal values, or the original implementation's (see :func:`action_values`); they
        differ only for demonstrations that pass through states where the task is unreachable.
    """
    return math.exp(trajectory_log_likelihood(states, actions, goal, tau=tau, gamma=gamma,
                                              terminate=terminate, values=values))


__all__ = [
    "TAU", "GAMMA", "TERMINATE", "VALUES", "action_values", "policy", "trajectory_log_likelihood",
    "trajectory_likelihood",
]
