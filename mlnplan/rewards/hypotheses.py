"""Task hypotheses m = (lifted task, grounded task, binding constraint) and the network the
engine infers P(m | ...) on.

The hypotheses of a state are the permissible groundings of the knowledge base's lifted tasks
(:func:`mlnplan.rewards.tasks.ground_tasks`), each with every one of its binding constraints
(:func:`mlnplan.rewards.tasks.binding_constraints`). :func:`hypothesis_space` builds, once per
state, a ground network from the knowledge base (:mod:`mlnplan.rewards.kb`): one constant
``h0, h1, ...`` of type ``hyp`` per hypothesis, the mutex block ``asks(hyp!)``, the state
predicates and the ``goal<P>(h, ...)`` atoms as evidence, and the knowledge base's preference
formulas grounded over them. :meth:`HypothesisSpace.posterior` adds one weighted ground formula
``w_k asks(h_k)`` per hypothesis (:func:`mlnplan.grounding.add_ground_formulas`) and asks
:func:`mlnplan.infer` (exact) for the block's distribution and for the probability of each
reward function, the ground formula ``asks(h_i) v asks(h_j) v ...`` over its hypotheses. The
weights are

* the prior of the original generative model, in logs: the lifted task's weight in the file,
  minus log of its number of permissible groundings (a grounded task uniformly among them) and
  minus log of the grounded task's number of constraints (a constraint uniformly) — the engine
  normalises over the lifted tasks, so P(lifted) ∝ exp(weight);
* plus whatever evidence a caller brings: the language model's log P(e | m), the behaviour
  model's log P(b | t). A hypothesis of probability 0 (weight -inf) enters as the hard evidence
  ``!asks(h_k)``.

The machine-language string a language model translates from is the lifted task followed by the
constraint, each atom written as its predicate name and its argument *types*
(``blockInRoom block room blockIsYellow block roomIsRed room``), exactly as the original
``MTWeaklySupervisedModel.getMachineLanguageString`` builds it. It names no object: two
hypotheses that differ only in which room they bind share a machine string.

A *reward function* is identified by its set of goal atoms (``grouping="reward"``: a two-part
task with its parts swapped is the same reward function) or, as the released code compares
them, by its label string (``grouping="label"``).

Example
-------
>>> from mlnplan.rewards.world import parse_state
>>> s = parse_state("room,1,0,10,6,4 room,3,6,10,10,4 room,0,0,4,10,0 door,3,4,3,3 "
...                 "door,8,4,8,3 door,5,6,6,6 agent,4,2")
>>> hyps = enumerate_hypotheses(s)
>>> len(hyps), round(sum(p for _, p in hyps), 12)
(8, 1.0)
>>> h, p = hyps[1]
>>> h.goal, h.constraints, " ".join(h.machine), round(p, 12)
('agentInRoom(agent0, room0)', ('roomIsGreen(room0)',), 'agentInRoom agent room roomIsGreen room', 0.125)
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field

import numpy as np

from mlnplan.errors import DataError, HardConstraintViolation
from mlnplan.logic import Atom, Constant, Database, GroundAtom, Or
from mlnplan.rewards.evaluate import format_atom
from mlnplan.rewards.kb import (ASKS, DEFAULT_KB, HYPOTHESIS_TYPE, goal_predicate_for, load_task_model,
                                preference_formulas, resolve_kb, state_predicates)
from mlnplan.rewards.tasks import (DEFAULT_MACHINE_ORDER, binding_constraints, ground_tasks, lifted_tasks,
                                   machine_tokens)
from mlnplan.rewards.world import OBJECT_TYPES, State, state_atoms

#: How hypotheses are gathered into reward functions: per (lifted task, grounding) as they are
#: generated, by label string (the released code), or by set of goal atoms (one per reward).
GROUPINGS: tuple[str, ...] = ("grounded", "label", "reward")


@dataclass(frozen=True)
class TaskHypothesis:
    """One hypothesis m about what a command asks for.

    Attributes
    ----------
    lifted : str
        The lifted task's name in the knowledge base, e.g. ``"agentInRoom(a, r)"``.
    goal : str
        The grounded task in the data set's label form, e.g. ``"agentInRoom(agent0, room1)"``
        (two-part: ``"agentInRoom(agent0, room1) blockInRoom(block0, room2)"``).
    constraints : tuple of str
        The grounded binding constraints, e.g. ``("roomIsRed(room1)",)``; empty for none.
    machine : tuple of str
        The machine-language token sequence (see the module docstring).
    reward : frozenset of str
        The goal atoms: hypotheses with the same set denote the same reward function.
    """

    lifted: str
    goal: str
    constraints: tuple[str, ...]
    machine: tuple[str, ...]
    reward: frozenset = field(default=frozenset(), compare=False)


@dataclass(frozen=True)
class GroundedPrior:
    """A grounded task with its prior P(lifted) P(grounded | lifted) and its hypotheses."""

    lifted: str
    goal: str
    prior: float
    hypotheses: tuple[TaskHypothesis, ...]


@dataclass(frozen=True)
class Posterior:
    """What the engine answered: P(m | ...) per hypothesis and P(reward function | ...).

    Attributes
    ----------
    hypotheses : ndarray, shape (n_hypotheses,)
        The marginal of ``asks(h_k)``, in the order of :attr:`HypothesisSpace.hypotheses`.
    tasks : dict of str to float
        Each reward function (its first label) to the probability of its query formula, in
        the order the reward functions are first generated.
    values : ndarray
        The same probabilities in that order (one per group, even where two groups share a
        label, as two identical lifted tasks do under ``grouping="grounded"``).
    """

    hypotheses: np.ndarray
    tasks: dict
    values: np.ndarray = field(default=None, repr=False)


@dataclass(frozen=True, eq=False)
class HypothesisSpace:
    """The hypotheses of one state and the ground network over them (see the module docstring).

    Attributes
    ----------
    state : State
    kb : Path
        The knowledge base the network was built from.
    hypotheses : tuple of TaskHypothesis
        In generation order (lifted tasks in file order, groundings in product order,
        constraints in the original's order); hypothesis ``k`` is the constant ``h<k>``.
    prior_weights : ndarray, shape (n_hypotheses,)
        The log prior weights (module docstring), already factors of :attr:`network`.
    grounded : tuple of GroundedPrior
        The grounded tasks (prior filled in by :func:`grounded_priors`).
    network : GroundNetwork
        The evidence, the preference formulas and the prior's factors.
    """

    state: State
    kb: object
    hypotheses: tuple[TaskHypothesis, ...]
    prior_weights: np.ndarray = field(repr=False)
    grounded_slices: tuple[tuple[str, str, int, int], ...] = field(repr=False)
    network: object = field(repr=False)
    goal_atoms: tuple = field(default=(), repr=False)  # the goal atoms of each hypothesis

    def groups(self, grouping: str = "label") -> dict[str, np.ndarray]:
        """Reward functions (first label seen) to the indices of their hypotheses."""
        return dict(self.group_list(grouping))

    def group_list(self, grouping: str = "label") -> tuple[tuple[str, np.ndarray], ...]:
        """``(label, indices of its hypotheses)`` per reward function, in generation order."""
        if grouping not in GROUPINGS:
            raise ValueError(f"grouping must be one of {', '.join(GROUPINGS)}, not {grouping!r}")
        return _groups(self, grouping)

    def with_command(self, evidence, *, formulas=None) -> "HypothesisSpace":
        """The same hypotheses, with the network grounded again with a command's evidence (the
        true atoms of the knowledge base's command predicates, :func:`mlnplan.rewards.mentions.command_evidence`;
        closed world) and, if given, ``formulas`` as the preferences instead of the knowledge
        base's (the same formulas with learned weights)."""
        return _with_command(self, tuple(evidence), None if formulas is None else tuple(formulas))

    def posterior(self, weights=None, *, grouping: str = "label", hypotheses: bool = True) -> Posterior:
        """P(m | evidence) and P(reward function | evidence), by exact inference.

        Parameters
        ----------
        weights : array of float, shape (n_hypotheses,), optional
            Log-evidence added to each hypothesis' prior weight (a language model's
            log P(e | m), a behaviour model's log P(b | t)); -inf rules a hypothesis out.
        grouping : {"label", "reward", "grounded"}
            Which hypotheses make one reward function (module docstring).
        hypotheses : bool
            Also ask for the marginal of every ``asks(h_k)`` (else :attr:`Posterior.hypotheses`
            is empty).

        Raises
        ------
        DataError
            When the evidence rules out every hypothesis.
        """
        from mlnplan.grounding import add_atom_weights
        from mlnplan.inference import infer

        net = self.network
        if weights is not None:
            weights = np.asarray(weights, dtype=float)
            if weights.shape != self.prior_weights.shape:
                raise ValueError(f"{weights.shape[0]} weights for {self.prior_weights.shape[0]} hypotheses")
        groups = self.group_list(grouping)
        queries = _queries(self, grouping)
        try:
            # The prior's factors are in the network already; the evidence adds its own ground
            # formulas w_k asks(h_k) (-inf: the hard !asks(h_k); one weight shared by many
            # hypotheses, as one machine string's, makes one group).
            if weights is not None:
                net = add_atom_weights(net, _asks_ids(self.network, len(self.hypotheses)), weights)
            result = infer(net, method="exact", queries=[ASKS, *queries] if hypotheses else queries)
        except HardConstraintViolation:
            raise DataError("the evidence rules out every task hypothesis of this state") from None
        marg = result.marginals
        hyp = np.array([marg[GroundAtom(ASKS, (f"h{k}",))] for k in range(len(self.hypotheses))]) if hypotheses \
            else np.zeros(0)
        values = np.array([marg[q.atom if q.kind == "atom" else q.text] for q in queries])
        return Posterior(hypotheses=hyp, tasks={t: float(v) for (t, _), v in zip(groups, values)}, values=values)


def _asks(k: int) -> Atom:
    return Atom(ASKS, (Constant(f"h{k}"),))


@functools.lru_cache(maxsize=256)
def _asks_ids(net, n: int) -> np.ndarray:
    """Atom ids of ``asks(h0) ... asks(h<n-1>)`` in ``net``."""
    return np.array([net.atom_id(GroundAtom(ASKS, (f"h{k}",))) for k in range(n)], dtype=np.int64)


@functools.lru_cache(maxsize=256)
def _queries(space: HypothesisSpace, grouping: str) -> tuple:
    """The query of each reward function, parsed once: ``asks(h_i) v asks(h_j) v ...``."""
    from mlnplan.grounding.queries import parse_query

    mln = space.network.mln
    return tuple(parse_query(_asks(int(ix[0])) if len(ix) == 1 else Or(tuple(_asks(int(i)) for i in ix)), mln)
                 for _, ix in _groups(space, grouping))


@functools.lru_cache(maxsize=256)
def _groups(space: HypothesisSpace, grouping: str) -> tuple[tuple[str, np.ndarray], ...]:
    if grouping == "grounded":
        return tuple((goal, np.arange(a, b)) for _, goal, a, b in space.grounded_slices)
    keys: dict = {}
    for k, h in enumerate(space.hypotheses):
        key = h.reward if grouping == "reward" else h.goal
        keys.setdefault(key, (h.goal, []))[1].append(k)
    return tuple((label, np.array(ix, dtype=np.int64)) for label, ix in keys.values())


@functools.lru_cache(maxsize=256)
def _space(state: State, path, machine_order: str = DEFAULT_MACHINE_ORDER, machine_names: tuple = ()) -> HypothesisSpace:
    hyps: list[TaskHypothesis] = []
    goals: list[tuple] = []  # the goal atoms of each hypothesis
    weights: list[float] = []
    slices = []
    mln = load_task_model(path)
    for task in lifted_tasks(path):
        grounded = ground_tasks(state, task, kb=path)
        for g in grounded:
            cs = binding_constraints(state, g, kb=path)
            start = len(hyps)
            reward = frozenset(format_atom(a) for a in g.atoms)
            for c in cs:
                hyps.append(TaskHypothesis(lifted=task.name, goal=g.label,
                                           constraints=tuple(format_atom(a) for a in c),
                                           machine=machine_tokens(task, c, mln=mln, goal=g.atoms,
                                                                  order=machine_order, names=machine_names),
                                           reward=reward))
                goals.append(g.atoms)
                # P(lifted) ∝ exp(weight) (normalised by the engine), P(t | lifted) and
                # P(c | t) uniform: counts, not a normalisation.
                weights.append(task.weight - math.log(len(grounded)) - math.log(len(cs)))
            slices.append((task.name, g.label, start, len(hyps)))
    if not hyps:
        raise DataError("no permissible task in this state (every task is already satisfied?)")
    network = _with_prior(_network(state, path, goals), np.array(weights))
    return HypothesisSpace(state=state, kb=path, hypotheses=tuple(hyps), prior_weights=np.array(weights),
                           grounded_slices=tuple(slices), network=network, goal_atoms=tuple(goals))


@functools.lru_cache(maxsize=512)
def _with_command(space: HypothesisSpace, evidence: tuple, formulas) -> HypothesisSpace:
    if space.state is None:
        raise DataError("a hypothesis space without a state has no command evidence")
    network = _with_prior(_network(space.state, space.kb, space.goal_atoms, extra=evidence, formulas=formulas),
                          space.prior_weights)
    return HypothesisSpace(state=space.state, kb=space.kb, hypotheses=space.hypotheses,
                           prior_weights=space.prior_weights, grounded_slices=space.grounded_slices,
                           network=network, goal_atoms=space.goal_atoms)


def _with_prior(net, weights: np.ndarray):
    """The prior's weights as factors ``w_k asks(h_k)`` (a few distinct values: one group each);
    a hypothesis of prior 0 is the hard evidence ``!asks(h_k)``."""
    from mlnplan.grounding import add_atom_weights

    return add_atom_weights(net, _asks_ids(net, len(weights)), weights)


def _network(state: State, path, goals, *, extra=(), formulas=None):
    """The per-state ground network: evidence for the state and goal predicates (closed world:
    what is not listed is false) and ``extra`` (a command's evidence), the preference formulas
    (``formulas`` if given), the open block ``asks``."""
    from mlnplan.grounding import ground

    mln = load_task_model(path)
    names = tuple(f"h{k}" for k in range(len(goals)))
    prefs = preference_formulas(mln) if formulas is None else tuple(formulas)
    # goal atoms matter only to the formulas that read them
    db = hypothesis_database(state, mln, goals if prefs else [() for _ in goals], names, extra=extra)
    return ground(mln.with_formulas(prefs), db, queries=(ASKS,), closed_world=True)


def hypothesis_database(state: State, mln, goals, names, *, extra=(), asks=()) -> Database:
    """The evidence a task knowledge base ``mln`` is grounded with in ``state``: the state
    predicates' atoms, ``extra`` (a command's evidence), each hypothesis constant of ``names``
    with its goal atoms (``goals``, one tuple per hypothesis) as goal-predicate atoms, and
    ``asks`` (``(name, truth)`` pairs, for training databases); the domains are the state's
    objects and the hypothesis constants."""
    evidence = list(state_atoms(state, state_predicates(mln)).evidence) + list(extra)
    evidence += [(GroundAtom(ASKS, (name,)), truth) for name, truth in asks]
    for name, atoms in zip(names, goals):
        for atom in atoms:
            goal = goal_predicate_for(atom.predicate, mln)
            if goal is not None:
                evidence.append((GroundAtom(goal, (name, *(t.name for t in atom.args))), 1.0))
    domains = tuple((t, state.objects()[t]) for t in OBJECT_TYPES) + ((HYPOTHESIS_TYPE, tuple(names)),)
    return Database(evidence=tuple(evidence), domains=domains)


def space_of(hypotheses, priors) -> HypothesisSpace:
    """A hypothesis space over given hypotheses (anything with ``goal``, ``lifted``, ``machine``
    and, for ``grouping="reward"``, ``reward``) with their prior probabilities, and no state:
    the network is the block ``asks`` alone. For task models that are not a knowledge base
    (tests, other applications).

    Example
    -------
    >>> from types import SimpleNamespace as H
    >>> sp = space_of([H(lifted="go", goal="a", machine=("x",)), H(lifted="go", goal="b", machine=("y",))],
    ...               [0.25, 0.75])
    >>> {t: round(p, 6) for t, p in sp.posterior(np.log([3.0, 1.0])).tasks.items()}
    {'a': 0.5, 'b': 0.5}
    """
    from mlnplan.grounding import ground
    from mlnplan.logic import MLN, Argument, Predicate

    hypotheses = tuple(hypotheses)
    if not hypotheses:
        raise DataError("no task hypothesis")
    names = tuple(f"h{k}" for k in range(len(hypotheses)))
    mln = MLN(predicates=(Predicate(ASKS, (Argument(HYPOTHESIS_TYPE, "!"),)),), domains=((HYPOTHESIS_TYPE, names),))
    with np.errstate(divide="ignore"):
        weights = np.log(np.asarray(priors, dtype=float))
    slices, start = [], 0
    for k in range(1, len(hypotheses) + 1):
        if k == len(hypotheses) or (hypotheses[k].lifted, hypotheses[k].goal) != \
                (hypotheses[start].lifted, hypotheses[start].goal):
            slices.append((hypotheses[start].lifted, hypotheses[start].goal, start, k))
            start = k
    net = _with_prior(ground(mln, Database(), queries=(ASKS,), closed_world=True), weights)
    return HypothesisSpace(state=None, kb=None, hypotheses=hypotheses, prior_weights=weights,
                           grounded_slices=tuple(slices), network=net)


def hypothesis_space(state: State, *, kb=DEFAULT_KB, machine_order: str = DEFAULT_MACHINE_ORDER,
                     machine_names: tuple = ()) -> HypothesisSpace:
    """The hypotheses of ``state`` and their network (cached per state and knowledge base).
    ``machine_order``: how machine strings list the constraints
    (:data:`mlnplan.rewards.tasks.MACHINE_ORDERS`); ``machine_names``: the predicates' names in
    the machine strings, ``(predicate, shown name)`` pairs (:data:`mlnplan.rewards.dataset.SHOWN_NAMES`).

    Raises
    ------
    DataError
        When no task is permissible in ``state``.
    """
    return _space(state, resolve_kb(kb).resolve(), machine_order, tuple(tuple(p) for p in machine_names))


@functools.lru_cache(maxsize=256)
def _prior(space: HypothesisSpace) -> Posterior:
    return space.posterior(grouping="grounded")


def grounded_priors(state: State, *, kb=DEFAULT_KB) -> list[GroundedPrior]:
    """Every permissible grounded task of ``state`` with P(lifted) P(grounded | lifted), by
    inference on the prior network."""
    try:
        space = hypothesis_space(state, kb=kb)
    except DataError:
        return []
    post = _prior(space)
    return [GroundedPrior(lifted=lifted, goal=goal, prior=float(post.hypotheses[a:b].sum()),
                          hypotheses=space.hypotheses[a:b]) for lifted, goal, a, b in space.grounded_slices]


def enumerate_hypotheses(state: State, *, kb=DEFAULT_KB) -> list[tuple[TaskHypothesis, float]]:
    """All hypotheses in a start state with their prior P(m | s) (sums to 1).

    Parameters
    ----------
    state : State
        The start state.
    kb : str or Path
        The task knowledge base: ``"cleanup.mln"`` (AMT study: go to a room, take a block to a
        room) or ``"cleanup_expert.mln"`` (expert study: adds the two-part task), or a path.
    """
    try:
        space = hypothesis_space(state, kb=kb)
    except DataError:
        return []
    return list(zip(space.hypotheses, _prior(space).hypotheses.tolist()))


def clear_cache() -> None:
    """Forget the cached hypothesis spaces."""
    _space.cache_clear()
    _prior.cache_clear()
    _groups.cache_clear()
    _queries.cache_clear()
    _with_command.cache_clear()


__all__ = ["GROUPINGS", "hypothesis_database", "TaskHypothesis", "GroundedPrior", "Posterior", "HypothesisSpace", "hypothesis_space", "space_of",
           "grounded_priors", "enumerate_hypotheses", "clear_cache"]
