"""The plan model (``kb/household.mln``, learned weights in ``kb/household.learned.mln``) and
the one road from evidence to probabilities: ground it, then :func:`mlnplan.infer`.

Example
-------
>>> mln = plan_model()                                          # doctest: +SKIP
>>> r = run(mln, evidence)                                      # doctest: +SKIP
>>> r.marginals[GroundAtom("located_in", ("Sought", "p0"))]      # doctest: +SKIP
0.61
"""

from __future__ import annotations

import threading
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path

MODEL_FILE = "household.mln"
LEARNED_FILE = "household.learned.mln"

_LOCK = threading.Lock()
_CACHE: dict[str, object] = {}
_RECORDING = threading.local()


def model_path(*, learned: bool = True) -> Path:
    """The learned model when it exists (``make kb`` writes it), else the hand-weighted one."""
    from mlnplan.resources import kb_path

    p = kb_path(LEARNED_FILE)
    return p if learned and p.is_file() else kb_path(MODEL_FILE)


def plan_model(path=None, *, learned: bool = True):
    """The parsed plan model (cached per path in the process, and on disk: see
    :func:`cached_parse`)."""
    path = Path(path) if path is not None else model_path(learned=learned)
    key = str(path)
    with _LOCK:
        if key not in _CACHE:
            _CACHE[key] = cached_parse(path)
        return _CACHE[key]


def cached_parse(path):
    """``parse_mln(path)``, kept on disk whatever its time (:mod:`mlnplan.syntax.parse_cache`):
    a fresh ``mlnplan plan`` reads the parsed model back instead of parsing it, about 0.2 s
    of a plan's CPU. An unreadable or unwritable cache falls back to parsing."""
    from mlnplan.syntax.parse_cache import parse_file

    return parse_file(Path(path), min_seconds=0.0)


@dataclass(frozen=True)
class Run:
    """An engine result with the sizes the context report needs."""

    marginals: dict = field(repr=False)
    n_ground_atoms: int
    n_ground_factors: int
    seconds: float

    def p(self, predicate: str, *args) -> float:
        from mlnplan.logic import GroundAtom

        return float(self.marginals.get(GroundAtom(predicate, tuple(args)), 0.0))

    def block(self, predicate: str, first: str) -> dict[str, float]:
        """``{second argument: marginal}`` of the atoms ``predicate(first, *)``."""
        return {a.args[1]: float(v) for a, v in self.marginals.items()
                if a.predicate == predicate and a.args[0] == first}


def run(mln, evidence, *, method: str = "exact") -> Run:
    """Ground ``mln`` with ``evidence`` (:class:`~mlnplan.plans.evidence.Evidence`) and infer.

    Every predicate but the queries is closed-world: a fuzzy degree the evidence does not
    give is 0.
    """
    import time

    from mlnplan.api import ground, infer
    from mlnplan.grounding.queries import Query

    t0 = time.perf_counter()
    # Whole-predicate queries as Query records: a query text would build the .mln grammar's
    # Lark parser (seconds) only to read a bare predicate name.
    known = {p.name for p in mln.predicates}
    for q in evidence.queries:
        if q not in known:
            raise KeyError(f"the plan model has no predicate {q!r}")
    queries = tuple(Query("predicate", q, q) for q in evidence.queries)
    net = ground(mln, evidence.database(), queries=queries, closed_world=True)
    result = infer(net, method=method)
    out = Run(dict(result.marginals), result.n_ground_atoms, result.n_ground_factors,
              time.perf_counter() - t0)
    for calls in getattr(_RECORDING, "stack", ()):
        calls.append((evidence, out))
    return out


@contextmanager
def recording():
    """Collect every :func:`run` of this thread inside the block as ``(Evidence, Run)`` pairs.

    What a plan or a location was inferred from, for explanations (the dialogue's ``:why``)::

        with recording() as calls:
            p = plan("Boil water.")
        [e.queries for e, _ in calls]      # [('action_core', 'has_sense', ...), ...]
    """
    calls: list = []
    stack = getattr(_RECORDING, "stack", None)
    if stack is None:
        stack = _RECORDING.stack = []
    stack.append(calls)
    try:
        yield calls
    finally:
        for k in range(len(stack) - 1, -1, -1):  # by identity: equal lists are not the same
            if stack[k] is calls:
                del stack[k]
                break
