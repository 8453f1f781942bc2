"""Evaluation protocols of the RSS 2015 paper: leave-one-out and novel environments.

* **Leave-one-out** (Tables I and II): for every instance, the model is trained on all the other
  instances (their commands weighted by the IRL posterior of their demonstrations) and asked to
  ground the held-out command in the held-out start state. Correct when the most probable
  grounded task, as a string, equals the label (trimmed).
* **Novel environments** (Table I, NE column, data set ``amt-novel``): the held-out (original)
  command is grounded in each of the three novel start states of its command family, 720 tests
  for 240 commands; the model of each fold is trained once.

When several tasks share the top probability exactly (this happens: the machine language names
no objects, so e.g. "agent to room1, block to room2" and "agent to room2, block to room1" can have
identical hypotheses), ``tie_break`` decides: ``"random"`` picks one of them at random (seeded
per test, so runs are reproducible); ``"original"`` picks the one the released Java code would
report, the first of them in the iteration order of its ``HashMap`` of grounded tasks
(:mod:`mlnplan.rewards.java_order`; ``"original-java7"``: the same with Java 7's ``HashMap``). :attr:`EvaluationResult.expected_accuracy` gives the
expectation over uniformly random tie-breaks.

Models: ``bow`` and ``ibm2`` (task grounding through :mod:`mlnplan.rewards.grounding`) and
``action`` (the action-grounding baseline of :mod:`mlnplan.rewards.action_model`).

Example
-------
>>> r = EvaluationResult(dataset="expert", model="ibm2", correct=3, total=4, seconds=0.5, predictions=())
>>> r.to_json()["accuracy"]
0.75
"""

from __future__ import annotations

import random
import time
from dataclasses import dataclass, field
from typing import Callable, Sequence

from mlnplan.errors import DataError, UnknownMethodError
from mlnplan.rewards.action_model import ActionGrounder, candidate_plans
from mlnplan.rewards.dataset import DATASETS, CommandInstance, load_dataset, load_novel_tests
from mlnplan.rewards.grounding import TaskModelCache, ground_task_scores, ground_tokens, training_instances
from mlnplan.rewards.tasks import DEFAULT_MACHINE_ORDER
from mlnplan.rewards.java_order import (burlap_state_description, gmquery_string, hashmap_order,
                                        java_generation_order, java_string_hash, java_task_string)
from mlnplan.language.models import LanguageModel, make_model, model_names

__all__ = ["Prediction", "EvaluationResult", "evaluate_commands", "evaluate_protocols", "leave_one_out",
           "leave_one_out_runs", "transfer",
           "train_on_instances", "EVAL_MODELS", "MACHINE_NAMES", "VARIANTS", "variant_options", "TIE_BREAKS", "PROTOCOLS", "DEFAULT_PROTOCOL", "java_task_order"]

_TIE = 1e-9  # relative difference below which two task probabilities count as tied

#: Model names the evaluation accepts: the language models plus the action baseline.
EVAL_MODELS: tuple[str, ...] = ("bow", "ibm2", "action")

#: How exact ties between the most probable tasks are broken (see the module docstring).
TIE_BREAKS: tuple[str, ...] = ("random", "original", "original-java7")

#: Evaluation protocols: how hypotheses make reward functions, how a prediction is compared with
#: the label, and the tie-break used when none is given. ``paper``: the released code's (a
#: reward function per label string, compared as strings, ties in its HashMap order);
#: ``merged``: one reward function per set of goal atoms, compared as sets, ties at random.
PROTOCOLS: dict[str, tuple[str, str]] = {"paper": ("label", "original"), "merged": ("reward", "random")}
DEFAULT_PROTOCOL = "merged"

#: Model variants (``mlnplan eval commands --variant``, the cross-study table of ``make eval``):
#: ``{variant: {model: constructor options}}``. *paper*: the paper's models. *backoff*: the same
#: with backoffs for what a training study never saw (a word or machine word never seen: the word
#: a machine word names, ``lexical``; a command length never seen with a machine length: the
#: smoothed length model). *wordnet*: the backoff with WordNet relatedness instead of the named
#: word alone (:mod:`mlnplan.taxonomy.relatedness`). *features*: *wordnet* plus the command
#: features of ``kb/command_features.mln``, their weights learned on the training commands by the
#: engine (:mod:`mlnplan.rewards.features`; see :data:`FEATURE_VARIANTS`).
VARIANTS: dict[str, dict[str, dict]] = {
    "paper": {},
    "backoff": {"bow": {"lexical": 0.5}, "ibm2": {"lexical": 0.5, "length_estimate": "smoothed"}},
    "wordnet": {"bow": {"lexical": 0.5, "relatedness": "wordnet"},
                "ibm2": {"lexical": 0.5, "length_estimate": "smoothed", "relatedness": "wordnet"}},
}
VARIANTS["features"] = VARIANTS["wordnet"]
#: The variants that add the learned command features.
FEATURE_VARIANTS = frozenset({"features"})


def variant_options(variant: str, model: str) -> tuple[dict | None, bool]:
    """``(model_options, features)`` of a model variant (:data:`VARIANTS`) for ``model``.

    >>> variant_options("backoff", "bow")
    ({'lexical': 0.5}, False)
    >>> variant_options("paper", "action")
    (None, False)
    """
    if variant not in VARIANTS:
        raise UnknownMethodError(f"unknown model variant {variant!r}; known: {', '.join(VARIANTS)}")
    if variant != "paper" and model not in VARIANTS[variant]:
        raise DataError(f"model variant {variant!r} is for the language models "
                        f"({', '.join(VARIANTS[variant])}), not {model!r}")
    options = VARIANTS[variant].get(model)
    return (dict(options) if options else None), variant in FEATURE_VARIANTS


def _reward(label: str, kb) -> frozenset:
    from mlnplan.rewards.evaluate import format_atom, goal_atoms

    return frozenset(format_atom(a) for a in goal_atoms(label, kb=kb))


@dataclass(frozen=True)
class Prediction:
    """One test: a held-out command grounded in one start state."""

    instance: str        # the held-out file stem
    test: str            # the state it was grounded in (the file stem or the NE test name)
    label: str
    predicted: str
    probability: float
    correct: bool
    tied: int = 1        # how many tasks share the top probability (broken by ``tie_break``)
    label_tied: bool = False  # whether the label is among them

    @property
    def expected_correct(self) -> float:
        """Probability that a uniformly random tie-break picks the label."""
        if self.tied > 1:
            return 1.0 / self.tied if self.label_tied else 0.0
        return float(self.correct)


@dataclass(frozen=True)
class EvaluationResult:
    """Accuracy of one (data set, model) cell, with every prediction."""

    dataset: str
    model: str
    correct: int
    total: int
    seconds: float
    predictions: tuple[Prediction, ...] = field(repr=False)

    @property
    def accuracy(self) -> float:
        return self.correct / self.total if self.total else 0.0

    @property
    def expected_accuracy(self) -> float:
        """Accuracy in expectation over the random tie-breaks (a tie of k tasks counts 1/k)."""
        return sum(p.expected_correct for p in self.predictions) / self.total if self.total else 0.0

    @property
    def ties(self) -> int:
        """Number of tests whose top probability was shared by several tasks."""
        return sum(p.tied > 1 for p in self.predictions)

    def to_json(self) -> dict:
        """``{"dataset", "model", "accuracy", "correct", "total", "seconds"}``."""
        return {"dataset": self.dataset, "model": self.model, "accuracy": round(self.accuracy, 6),
                "correct": self.correct, "total": self.total, "seconds": round(self.seconds, 3)}


@dataclass(frozen=True)
class _Test:
    name: str
    state: str
    colours: str
    label: str


def _tests_for(instances: Sequence[CommandInstance], novel) -> list[list[_Test]]:
    if novel is None:
        return [[_Test(inst.name, inst.start, inst.colours, inst.label)] for inst in instances]
    out = []
    for inst in instances:
        tests = novel.get(inst.family)
        if not tests:
            raise DataError(f"no novel-environment state for command family {inst.family!r}")
        out.append([_Test(t.name, t.state, "new", t.goal) for t in tests])
    return out


def train_on_instances(instances: Sequence[CommandInstance], model: str, *, cache: TaskModelCache,
                       model_options: dict | None = None):
    """A model of kind ``model`` trained on ``instances`` (IRL through ``cache``)."""
    if model == "action":
        return ActionGrounder(**(model_options or {})).fit(instances)
    lm = make_model(model, **(model_options or {}))
    return lm.fit(training_instances(instances, cache))


def java_task_order(tasks: Sequence[str], *, state, command: str, java: int = 8) -> list[str]:
    """``tasks`` (in the order the task model generates them) in the order the released code's
    ``getRFDistribution`` lists them: the iteration order of a ``HashMap`` keyed by a ``GMQuery``
    of (grounded task, start state, command), see :mod:`mlnplan.rewards.java_order`.

    Parameters
    ----------
    tasks : sequence of str
        Grounded tasks, as the data set writes them; put in the Java's generation order by
        :func:`~mlnplan.rewards.java_order.java_generation_order` (it matters inside a bucket).
    state : mlnplan.rewards.world.State
        The start state the command is grounded in.
    command : str
        The English command, as the file holds it (first line, trimmed).
    java : {8, 7}
        The ``HashMap`` implementation (see :func:`~mlnplan.rewards.java_order.hashmap_order`).
    """
    desc = burlap_state_description(state)
    tasks = java_generation_order(tasks, state=state, java=java)
    hashes = [java_string_hash(gmquery_string([java_task_string(t), desc, command])) for t in tasks]
    return hashmap_order(tasks, hashes=hashes, java=java)


def _break_tie(top, *, tie_break: str, seed: str, order: Callable[[int], list[str]]):
    if len(top) == 1:
        return top[0]
    if tie_break == "random":
        return random.Random(seed).choice(top)
    rank = {t: k for k, t in enumerate(order(7 if tie_break == "original-java7" else 8))}
    return min(top, key=lambda t: rank.get(t.task, len(rank)))


def _check_runs(model: str, runs) -> list[tuple[str, str]]:
    out = []
    for protocol, tie_break in runs:
        if protocol not in PROTOCOLS:
            raise UnknownMethodError(f"unknown protocol {protocol!r}; known: {', '.join(PROTOCOLS)}")
        tie_break = PROTOCOLS[protocol][1] if tie_break is None else tie_break
        if tie_break not in TIE_BREAKS:
            raise UnknownMethodError(f"unknown tie break {tie_break!r}; known: {', '.join(TIE_BREAKS)}")
        out.append((protocol, tie_break))
    if model not in EVAL_MODELS and model not in model_names():
        raise UnknownMethodError(f"unknown model {model!r}; known: {', '.join(EVAL_MODELS)}")
    return out


def _fit(model: str, train, weighted, model_options):
    if model == "action":
        return ActionGrounder(**(model_options or {})).fit(train)
    fitted: LanguageModel = make_model(model, **(model_options or {}))
    return fitted.fit(weighted)


def _predict(fitted, model: str, held: CommandInstance, test: _Test, cache: TaskModelCache, runs,
             plans: dict, plan_fn, features=None) -> list[Prediction]:
    """One prediction per (protocol, tie-break) run for ``held``'s command in ``test``'s state;
    ``features``: ``(learned preference formulas, relatedness)`` of a command-features model."""
    space = cache.space(test.state, test.colours)
    if features is not None:
        from mlnplan.rewards.features import with_command_features

        formulas, relatedness = features
        space = with_command_features(space, held.tokens, formulas, names=cache.machine_names,
                                      relatedness=relatedness)
    ranked_by: dict[str, list] = {}
    out = []
    for protocol, tie_break in runs:
        grouping = PROTOCOLS[protocol][0]
        if grouping not in ranked_by:
            if model == "action":
                key = (test.state, test.colours)
                if key not in plans:
                    goals = sorted({h.goal for h in space.hypotheses})
                    plans[key] = candidate_plans(cache.state(test.state, test.colours), goals, plan_fn=plan_fn)
                ranked_by[grouping] = ground_task_scores(fitted.scores(held.tokens, plans[key]), space,
                                                         prior=fitted.task_prior, grouping=grouping)
            else:
                ranked_by[grouping] = ground_tokens(fitted, held.tokens, space, grouping=grouping)
        ranked = ranked_by[grouping]
        # In task-string order: which of the tied tasks the engine's sums put first is rounding.
        top = sorted((t for t in ranked if t.probability >= ranked[0].probability * (1.0 - _TIE)),
                     key=lambda t: t.task)
        # Exact ties happen (two groundings whose hypotheses have identical machine strings):
        # break them at random, seeded by the test, or as the released code does; never by
        # the task string, which would favour one label systematically.
        best = _break_tie(top, tie_break=tie_break, seed=f"{held.name}|{test.name}",
                          order=lambda java: java_task_order(
                              list(dict.fromkeys(h.goal for h in space.hypotheses)),
                              state=cache.state(test.state, test.colours), command=held.command,
                              java=java))
        if grouping == "reward":
            label = _reward(test.label, cache.kb)
            same = [_reward(t.task, cache.kb) == label for t in (best, *top)]
        else:
            label = test.label.strip()
            same = [t.task.strip() == label for t in (best, *top)]
        out.append(Prediction(instance=held.name, test=test.name, label=test.label, predicted=best.task,
                              probability=best.probability, correct=same[0],
                              tied=len(top), label_tied=any(same[1:])))
    return out


def leave_one_out_runs(instances: Sequence[CommandInstance], model: str, *, runs,
                       cache: TaskModelCache | None = None, novel=None, model_options: dict | None = None,
                       plan_fn: Callable | None = None,
                       progress: Callable[[int, int], None] | None = None,
                       features: bool = False) -> dict[tuple[str, str], list[Prediction]]:
    """Leave-one-out predictions under several (protocol, tie-break) runs at once: each fold is
    trained once and each test grounded once per distinct grouping. Arguments as
    :func:`leave_one_out`; ``runs`` is a sequence of ``(protocol, tie_break or None)``;
    ``features`` as :func:`transfer` (learned in each fold)."""
    runs = _check_runs(model, runs)
    _check_features(model, features)
    cache = cache or TaskModelCache()
    tests = _tests_for(instances, novel)
    n = len(instances)
    if n < 2:
        raise DataError("leave-one-out needs at least two instances")
    weighted = None if model == "action" else training_instances(instances, cache)
    if features:
        from mlnplan.rewards.features import training_databases

        dbs = training_databases(instances, cache, relatedness=_relatedness(model_options))
    plans: dict = {}
    out: dict[tuple[str, str], list[Prediction]] = {r: [] for r in runs}
    for i, held in enumerate(instances):
        train = [x for k, x in enumerate(instances) if k != i]
        fitted = _fit(model, train, None if weighted is None else [w for k, w in enumerate(weighted) if k != i],
                      model_options)
        learned = _features(train, cache, model_options, [d for k, d in enumerate(dbs) if k != i]) \
            if features else None
        for test in tests[i]:
            for run, pred in zip(runs, _predict(fitted, model, held, test, cache, runs, plans, plan_fn,
                                                features=learned)):
                out[run].append(pred)
        if progress is not None:
            progress(i + 1, n)
    return out


def leave_one_out(instances: Sequence[CommandInstance], model: str, *, cache: TaskModelCache | None = None,
                  novel=None, model_options: dict | None = None, plan_fn: Callable | None = None,
                  progress: Callable[[int, int], None] | None = None,
                  protocol: str = DEFAULT_PROTOCOL, tie_break: str | None = None) -> list[Prediction]:
    """Leave-one-out predictions over ``instances``.

    Parameters
    ----------
    instances : sequence of CommandInstance
        The data set.
    model : {"bow", "ibm2", "action"} or another registered language model
        What to train in each fold.
    cache : TaskModelCache, optional
        Hypotheses and IRL posteriors (a fresh one by default).
    novel : dict of family -> list of NovelTest, optional
        Test each held-out command on these states instead of its own start state.
    model_options : dict, optional
        Keyword arguments of the model's constructor.
    plan_fn : callable, optional
        ``(state, goal) -> actions`` for the action baseline (default: the planner).
    progress : callable, optional
        Called as ``progress(done, total)`` after each fold.
    protocol : {"merged", "paper"}
        Reward functions and label comparison (:data:`PROTOCOLS`).
    tie_break : {"random", "original", "original-java7"}, optional
        How exact ties between the most probable tasks are broken (module docstring); default:
        the protocol's.
    """
    runs = leave_one_out_runs(instances, model, runs=[(protocol, tie_break)], cache=cache, novel=novel,
                              model_options=model_options, plan_fn=plan_fn, progress=progress)
    return next(iter(runs.values()))


def _check_features(model: str, features: bool) -> None:
    if features and model == "action":
        raise DataError("command features combine with a language model (bow, ibm2), not the action baseline")


def _features(train, cache: TaskModelCache, model_options, databases=None) -> tuple:
    """The command-feature preferences of ``cache.kb`` learned on ``train`` (their training
    databases if built), with the relatedness that decides what a word names (the language
    model's)."""
    from mlnplan.rewards.features import learn_preferences

    relatedness = _relatedness(model_options)
    return learn_preferences(train, cache, relatedness=relatedness, databases=databases), relatedness


def _relatedness(model_options) -> str:
    return (model_options or {}).get("relatedness", "named")


def transfer(train: Sequence[CommandInstance], test: Sequence[CommandInstance], model: str, *, runs,
             train_cache: TaskModelCache, test_cache: TaskModelCache, model_options: dict | None = None,
             plan_fn: Callable | None = None, features: bool = False) -> dict[tuple[str, str], list[Prediction]]:
    """Cross-study predictions: one model trained on ``train`` (its IRL from ``train_cache``)
    grounds every command of ``test`` in its own start state (hypotheses from ``test_cache``).
    ``features``: also learn the command-feature preferences of ``train_cache.kb`` on ``train``
    (:mod:`mlnplan.rewards.features`) and ground each test command with them."""
    runs = _check_runs(model, runs)
    _check_features(model, features)
    weighted = None if model == "action" else training_instances(train, train_cache)
    fitted = _fit(model, list(train), weighted, model_options)
    learned = _features(list(train), train_cache, model_options) if features else None
    plans: dict = {}
    out: dict[tuple[str, str], list[Prediction]] = {r: [] for r in runs}
    for held, tests in zip(test, _tests_for(test, None)):
        for t in tests:
            for run, pred in zip(runs, _predict(fitted, model, held, t, test_cache, runs, plans, plan_fn,
                                                features=learned)):
                out[run].append(pred)
    return out


def evaluate_commands(data, dataset: str, model: str, *, model_options: dict | None = None,
                      cache: TaskModelCache | None = None, weighting: str = "posterior",
                      plan_fn: Callable | None = None,
                      progress: Callable[[int, int], None] | None = None,
                      limit: int | None = None, protocol: str = DEFAULT_PROTOCOL,
                      tie_break: str | None = None, kb=None, machine_order: str = DEFAULT_MACHINE_ORDER,
                      machine_names: str = "shown") -> EvaluationResult:
    """Leave-one-out accuracy of ``model`` on ``dataset`` (Tables I and II of the paper).

    Parameters
    ----------
    data : path
        The ``commandsToTasks`` folder or the folder holding it.
    dataset : {"amt-simplified", "amt-original", "amt-novel", "expert", "expert-md"}
    model : {"bow", "ibm2", "action"}
    model_options : dict, optional
        Keyword arguments of the model's constructor.
    cache : TaskModelCache, optional
        Task model access (default: the data set's knowledge base with ``weighting``).
    weighting : {"posterior", "original"}
        Training weights of the machine strings (see :data:`~mlnplan.rewards.grounding.WEIGHTINGS`).
    plan_fn : callable, optional
        Single-plan planner for the action baseline (default: every shortest plan).
    progress : callable, optional
        ``progress(done, total)`` after each fold.
    limit : int, optional
        Use only ``limit`` evenly spaced instances (a quick, smaller run).
    protocol : {"merged", "paper"}
        See :data:`PROTOCOLS`.
    tie_break : {"random", "original", "original-java7"}, optional
        How exact ties between the most probable tasks are broken (default: the protocol's).
    kb : str or Path, optional
        The task knowledge base (default: the data set's, ``kb/cleanup.mln`` or
        ``kb/cleanup_expert.mln``); ignored when ``cache`` is given.
    machine_order : {"parts", "original", "task"}
        How machine strings list the binding constraints
        (:data:`mlnplan.rewards.tasks.MACHINE_ORDERS`); ignored when ``cache`` is given.
    machine_names : {"shown", "internal"}
        Machine strings name the colours and shapes the study's participants saw (the
        data set's :attr:`~mlnplan.rewards.dataset.DatasetSpec.shown`), or the knowledge base's
        internal names; ignored when ``cache`` is given.
    """
    if dataset not in DATASETS:
        raise DataError(f"unknown data set {dataset!r}; known: {', '.join(DATASETS)}")
    spec = DATASETS[dataset]
    start = time.perf_counter()
    instances = _instances(data, dataset, limit)
    novel = load_novel_tests(data) if spec.novel else None
    if cache is None:
        cache = TaskModelCache(kb=spec.kb if kb is None else kb, weighting=weighting,
                               machine_order=machine_order, machine_names=_names(spec, machine_names))
    preds = leave_one_out(instances, model, cache=cache, novel=novel, model_options=model_options,
                          plan_fn=plan_fn, progress=progress, protocol=protocol, tie_break=tie_break)
    return _result(dataset, model, preds, time.perf_counter() - start)


#: Which names machine strings give the predicates (:func:`_names`).
MACHINE_NAMES: tuple[str, ...] = ("shown", "internal")


def _names(spec, machine_names: str) -> tuple:
    """The ``(predicate, name)`` pairs of a data set's machine language."""
    if machine_names not in MACHINE_NAMES:
        raise UnknownMethodError(f"unknown machine names {machine_names!r}; known: {', '.join(MACHINE_NAMES)}")
    return spec.shown if machine_names == "shown" else ()


def _result(dataset: str, model: str, preds, seconds: float) -> EvaluationResult:
    return EvaluationResult(dataset=dataset, model=model, correct=sum(p.correct for p in preds),
                            total=len(preds), seconds=seconds, predictions=tuple(preds))


def _instances(data, dataset: str, limit: int | None):
    instances = load_dataset(data, dataset)
    if limit is not None and 0 < limit < len(instances):
        step = len(instances) / limit
        instances = [instances[int(k * step)] for k in range(limit)]
    return instances


def evaluate_protocols(data, dataset: str, model: str, *, runs=(("paper", None), ("merged", None)),
                       train_dataset: str | None = None, weighting: str = "posterior", kb=None,
                       machine_order: str = DEFAULT_MACHINE_ORDER, machine_names: str = "shown",
                       limit: int | None = None, model_options: dict | None = None,
                       progress: Callable[[int, int], None] | None = None,
                       features: bool = False) -> dict[tuple[str, str], EvaluationResult]:
    """Accuracy of one cell under several (protocol, tie-break) runs from one pass.

    Without ``train_dataset``: leave-one-out on ``dataset`` (Tables I and II). With it:
    cross-study transfer, a model trained on all of ``train_dataset`` (its study's knowledge
    base) grounds every command of ``dataset`` (this study's knowledge base). ``kb`` replaces
    both knowledge bases; ``machine_names`` as :func:`evaluate_commands` (each study its own).
    ``features``: each study's knowledge base with the command features
    (:func:`mlnplan.rewards.features.features_kb`; a ``kb`` given must declare them itself), their
    weights learned on the training commands (each fold's, in leave-one-out). Each result's ``seconds`` is the whole pass's.
    """
    for d in (dataset, train_dataset):
        if d is not None and d not in DATASETS:
            raise DataError(f"unknown data set {d!r}; known: {', '.join(DATASETS)}")
    spec = DATASETS[dataset]
    start = time.perf_counter()
    instances = _instances(data, dataset, limit)

    def study_kb(s):
        if not features:
            return s.kb if kb is None else kb
        from mlnplan.rewards.features import check_features_kb, features_kb

        k = features_kb(s.kb) if kb is None else kb  # a kb given is used as it is
        check_features_kb(k)
        return k

    cache = TaskModelCache(kb=study_kb(spec), weighting=weighting, machine_order=machine_order,
                           machine_names=_names(spec, machine_names))
    if train_dataset is None:
        novel = load_novel_tests(data) if spec.novel else None
        preds = leave_one_out_runs(instances, model, runs=runs, cache=cache, novel=novel,
                                   model_options=model_options, progress=progress, features=features)
    else:
        if spec.novel:
            raise DataError("cross-study transfer tests on a data set's own start states (not amt-novel)")
        train_spec = DATASETS[train_dataset]
        train_cache = TaskModelCache(kb=study_kb(train_spec), weighting=weighting,
                                     machine_order=machine_order, machine_names=_names(train_spec, machine_names))
        preds = transfer(_instances(data, train_dataset, None), instances, model, runs=runs,
                         train_cache=train_cache, test_cache=cache, model_options=model_options,
                         features=features)
    seconds = time.perf_counter() - start
    return {run: _result(dataset, model, p, seconds) for run, p in preds.items()}
