"""The task knowledge base (``kb/cleanup.mln``): reading it and naming its parts.

The file is an MLN read by the engine's parser. Its declarations are the one place where the
predicates' signatures live; its formulas are of two kinds:

* **lifted tasks**: formulas over the *state predicates* only (every argument of type
  ``agent``, ``block``, ``room`` or ``door``), e.g. ``0 agentInRoom(a, r)``; their weight is the
  lifted task's log prior weight (:mod:`mlnplan.rewards.tasks`);
* **preferences**: formulas that mention the *hypothesis predicates* (an argument of type
  ``hyp``): ``asks(hyp!)``, the mutex block of the command's hypotheses, and
  ``goal<Predicate>(hyp, ...)``, true when the hypothesis' goal contains that atom, e.g.
  ``-1 asks(h) ^ goalBlockInRoom(h, b, r) ^ agentInRoom(a, r)``. They are grounded with the
  state and the hypotheses as evidence and change the prior (:mod:`mlnplan.rewards.hypotheses`).

A knowledge base may also declare *command predicates* (``lastMentioned(room)``,
``mentions(block)``, :mod:`mlnplan.rewards.mentions`): over the state's objects, but true or
false by what the command's words name; a preference over them is grounded with the command's
evidence (:meth:`~mlnplan.rewards.hypotheses.HypothesisSpace.with_command`).

Example
-------
>>> mln = load_task_model("cleanup.mln")
>>> [p.name for p in state_predicates(mln)][:4]
['agentInRoom', 'blockInRoom', 'agentInDoor', 'blockInDoor']
>>> goal_predicate_for("agentInRoom", mln)
'goalAgentInRoom'
"""

from __future__ import annotations

import functools
from pathlib import Path

from mlnplan.errors import GroundingError
from mlnplan.logic import MLN, Predicate, WeightedFormula
from mlnplan.rewards.mentions import COMMAND_PREDICATES
from mlnplan.rewards.world import OBJECT_TYPES, computable

#: The type of the hypothesis constants, and the predicate whose block is the posterior.
HYPOTHESIS_TYPE = "hyp"
ASKS = "asks"
#: The bundled knowledge base of the AMT study (the expert study's is ``cleanup_expert.mln``).
DEFAULT_KB = "cleanup.mln"


def resolve_kb(kb) -> Path:
    """The path of a task knowledge base: a file path, or a name under the bundled ``kb/``."""
    if isinstance(kb, Path):
        return kb
    p = Path(kb)
    if p.is_file():
        return p
    from mlnplan.resources import kb_path

    return kb_path(kb)


@functools.lru_cache(maxsize=16)
def _load(path: Path) -> MLN:
    from mlnplan.syntax import parse_mln

    mln = parse_mln(path, grammar="alchemy")
    _check(mln, path)
    return mln


def load_task_model(kb=DEFAULT_KB) -> MLN:
    """The MLN of a task knowledge base (a bundled name such as ``"cleanup_expert.mln"``, or a
    path), parsed once per file.

    Raises
    ------
    MLNSyntaxError and the other parse errors
        From the engine's parser, with file, line and column.
    GroundingError
        A state predicate the Cleanup World does not define, or a hypothesis predicate of the
        wrong shape.
    """
    return _load(resolve_kb(kb).resolve())


def is_hypothesis_predicate(p: Predicate) -> bool:
    return HYPOTHESIS_TYPE in p.types


def is_command_predicate(p: Predicate) -> bool:
    """Whether ``p`` is a command predicate (:data:`mlnplan.rewards.mentions.COMMAND_PREDICATES`):
    over the state's objects, its truth comes from the command."""
    return COMMAND_PREDICATES.get(p.name) == p.types


def state_predicates(mln: MLN) -> tuple[Predicate, ...]:
    """The declared predicates over objects of a state (not the command predicates), in
    declaration order."""
    return tuple(p for p in mln.predicates if all(t in OBJECT_TYPES for t in p.types) and not is_command_predicate(p))


def command_predicates(mln: MLN) -> tuple[str, ...]:
    """The names of the declared command predicates, in declaration order."""
    return tuple(p.name for p in mln.predicates if is_command_predicate(p))


def goal_predicate_for(predicate: str, mln: MLN) -> str | None:
    """The declared ``goal<Predicate>`` of a state predicate, or None."""
    name = "goal" + predicate[:1].upper() + predicate[1:]
    return name if any(p.name == name for p in mln.predicates) else None


def _mentions_hypotheses(mln: MLN, wf: WeightedFormula) -> bool:
    return any(is_hypothesis_predicate(mln.predicate(a.predicate)) for a in wf.formula.atoms())


def lifted_task_formulas(mln: MLN) -> tuple[WeightedFormula, ...]:
    """The formulas that are lifted tasks (no hypothesis predicate), in file order."""
    return tuple(wf for wf in mln.formulas if not _mentions_hypotheses(mln, wf))


def preference_formulas(mln: MLN) -> tuple[WeightedFormula, ...]:
    """The formulas over hypothesis (and state) predicates, in file order."""
    return tuple(wf for wf in mln.formulas if _mentions_hypotheses(mln, wf))


def _check(mln: MLN, path) -> None:
    for p in mln.predicates:
        if is_hypothesis_predicate(p):
            if p.name == ASKS:
                if p.types != (HYPOTHESIS_TYPE,) or p.block_positions != (0,):
                    raise GroundingError(f"{path}: {ASKS} must be declared as {ASKS}({HYPOTHESIS_TYPE}!)")
                continue
            base = p.name[4:5].lower() + p.name[5:]
            if not p.name.startswith("goal") or not p.types or p.types[0] != HYPOTHESIS_TYPE:
                raise GroundingError(f"{path}: hypothesis predicate {p.name} must be {ASKS}({HYPOTHESIS_TYPE}!) "
                                     f"or goal<Predicate>({HYPOTHESIS_TYPE}, ...)")
            target = next((q for q in mln.predicates if q.name == base), None)
            if target is None or target.types != p.types[1:]:
                raise GroundingError(f"{path}: {p.name} needs a state predicate {base} with the "
                                     f"argument types {', '.join(p.types[1:])}")
        elif all(t in OBJECT_TYPES for t in p.types):
            if p.name in COMMAND_PREDICATES and not is_command_predicate(p):
                raise GroundingError(f"{path}: command predicate {p.name} must be declared as {p.name}("
                                     f"{', '.join(COMMAND_PREDICATES[p.name])})")
            if not computable(p.name) and not is_command_predicate(p):
                raise GroundingError(f"{path}: state predicate {p.name} is declared, but the Cleanup "
                                     "World defines no truth for it")
    if preference_formulas(mln) and not any(p.name == ASKS for p in mln.predicates):
        raise GroundingError(f"{path}: a preference formula needs the declaration {ASKS}({HYPOTHESIS_TYPE}!)")


__all__ = ["HYPOTHESIS_TYPE", "ASKS", "DEFAULT_KB", "resolve_kb", "load_task_model", "is_hypothesis_predicate",
           "state_predicates", "command_predicates", "is_command_predicate", "goal_predicate_for", "lifted_task_formulas", "preference_formulas"]
