"""Learning the weights of command-feature preferences with the engine's learner.

A knowledge base with command predicates (``kb/cleanup_mentions.mln``: the task knowledge base
plus ``kb/command_features.mln``) has preference formulas such as
``w asks(h) ^ goalBlockInRoom(h, b, r) ^ mentions(b)``. :func:`learn_preferences` fits their
weights by :func:`mlnplan.learning.learn` (discriminative, ``cll``, query ``asks``) on training
commands: one database per command, with the start state, one hypothesis constant per permissible
grounded task (its goal atoms as evidence), the command's evidence
(:func:`mlnplan.rewards.mentions.command_evidence`) and ``asks`` true for the task the
demonstration's IRL posterior makes most probable — the commands' labels are never read. The
learned formulas then ground with each test command's evidence next to the language model's
weights (:meth:`mlnplan.rewards.hypotheses.HypothesisSpace.with_command`): a product of the
language model and a discriminative model of the task given what the command names.

Example
-------
>>> from mlnplan.rewards.kb import load_task_model, preference_formulas
>>> len(preference_formulas(load_task_model("cleanup_mentions.mln")))
3
"""

from __future__ import annotations

from typing import Sequence

from mlnplan.errors import DataError, ModelFileError
from mlnplan.logic import Database
from mlnplan.rewards.hypotheses import hypothesis_database
from mlnplan.rewards.kb import ASKS, command_predicates, load_task_model, preference_formulas
from mlnplan.rewards.mentions import command_evidence

__all__ = ["features_kb", "check_features_kb", "learn_preferences", "training_database", "training_databases",
           "with_command_features", "preferences_to_json", "preferences_from_json"]


def features_kb(kb: str) -> str:
    """The bundled knowledge base with the command features of a bundled task knowledge base
    (``"cleanup.mln"`` -> ``"cleanup_mentions.mln"``)."""
    return kb[: -len(".mln")] + "_mentions.mln" if kb.endswith(".mln") else kb + "_mentions"


def check_features_kb(kb) -> None:
    """Raise :class:`~mlnplan.errors.DataError` unless ``kb`` declares command predicates and has
    preference formulas (what a command-features model needs; ``kb/command_features.mln`` shows
    both)."""
    mln = load_task_model(kb)
    if not command_predicates(mln):
        raise DataError(f"{kb}: declares no command predicates (lastMentioned(room), mentions(block)); "
                        "a command-features model needs them: #include \"command_features.mln\"")
    if not preference_formulas(mln):
        raise DataError(f"{kb}: has no preference formulas over asks(h) for the command features to weigh")


def with_command_features(space, tokens: Sequence[str], formulas, *, names=(), relatedness: str = "wordnet"):
    """``space`` (a :class:`~mlnplan.rewards.hypotheses.HypothesisSpace` of a features knowledge
    base) grounded again with the command evidence of ``tokens`` and the learned preference
    ``formulas``."""
    evidence = command_evidence(tokens, space.state, names=names, relatedness=relatedness,
                                predicates=command_predicates(load_task_model(space.kb)))
    return space.with_command(evidence, formulas=formulas)


def preferences_to_json(formulas, *, relatedness: str) -> dict:
    """The learned preferences as JSON (a trained model's metadata): each formula's text and weight."""
    return {"relatedness": relatedness,
            "preferences": [{"formula": str(wf.formula), "weight": float(wf.weight)} for wf in formulas]}


def preferences_from_json(data: dict, kb) -> tuple[tuple, str]:
    """``(formulas, relatedness)`` from :func:`preferences_to_json` output: the preference formulas
    of ``kb`` with the saved weights. Raises :class:`~mlnplan.errors.ModelFileError` when the
    knowledge base's preferences are not the ones the weights were learned for."""
    prefs = preference_formulas(load_task_model(kb))
    saved = list((data or {}).get("preferences") or [])
    texts = [str(wf.formula) for wf in prefs]
    if [d.get("formula") for d in saved] != texts:
        raise ModelFileError(f"the model's learned command features ({len(saved)} formulas) are not the "
                             f"preference formulas of {kb} ({len(texts)}); train again with this knowledge base")
    return tuple(wf.with_weight(float(d["weight"])) for wf, d in zip(prefs, saved)), data.get("relatedness", "wordnet")


def training_database(space, tokens: Sequence[str], posterior, *, names=(), relatedness: str = "wordnet") -> Database:
    """The training database of one command (module docstring): ``space`` the start state's
    hypotheses, ``posterior`` the IRL posterior ``[(hypothesis, P(m | s, b))]``."""
    mln = load_task_model(space.kb)
    by_goal: dict[str, float] = {}
    for h, w in posterior:
        by_goal[h.goal] = by_goal.get(h.goal, 0.0) + w
    goals: dict[str, tuple] = {}
    for h, atoms in zip(space.hypotheses, space.goal_atoms):
        goals.setdefault(h.goal, atoms)
    best = max(goals, key=lambda g: (by_goal.get(g, 0.0), g))
    names_h = tuple(f"t{k}" for k in range(len(goals)))
    command = command_evidence(tokens, space.state, names=names, relatedness=relatedness,
                               predicates=command_predicates(mln))
    return hypothesis_database(space.state, mln, list(goals.values()), names_h, extra=command,
                               asks=[(n, 1.0 if g == best else 0.0) for n, g in zip(names_h, goals)])


def training_databases(instances, cache, *, relatedness: str = "wordnet") -> list[Database]:
    """One training database per instance (:func:`training_database`, IRL through ``cache``)."""
    return [training_database(cache.space(inst.start, inst.colours), inst.tokens,
                              cache.posterior(inst.states, inst.actions, inst.colours),
                              names=cache.machine_names, relatedness=relatedness) for inst in instances]


def learn_preferences(instances, cache, *, relatedness: str = "wordnet", prior_stdev: float = 2.0,
                      databases=None):
    """The preference formulas of ``cache.kb`` with weights learned on ``instances``
    (:class:`~mlnplan.rewards.dataset.CommandInstance`; module docstring). ``prior_stdev``: the
    Gaussian prior of the learner on each weight; ``databases``: the instances' training
    databases, if already built (:func:`training_databases`; leave-one-out reuses them)."""
    from mlnplan.learning import learn

    mln = load_task_model(cache.kb)
    prefs = preference_formulas(mln)
    dbs = training_databases(instances, cache, relatedness=relatedness) if databases is None else list(databases)
    learned = learn(mln.with_formulas(prefs), dbs, method="cll", queries=(ASKS,), prior_stdev=prior_stdev)
    return tuple(learned.formulas)
