"""The paper's three evaluation scenarios, built from the sheets (Nyga et al., CoRL 2018, Table 1).

Each case is a howto sheet's title as the instruction and a workspace holding the objects the
sheet needs plus :data:`DISTRACTORS` objects other sheets need.

**What is held out.** The weights that answer a case are learned (:mod:`.training`) without
the case's sheet, without every other sheet of its *fold* (the sheets are split into
``folds`` groups by a hash of their source; ``folds=0`` is leave one sheet out), and without
the sheets the scenario deletes (for *partial* the storage facts of the object in question, for
*missing* every sheet with the same title frame). The knowledge the planner reads at answer
time is the whole knowledge base minus the deleted sheets (the case's own sheet stays for
*context* and *partial*: the task must be known to be planned). So a sheet used to build a
case never influences the weights that answer it. Folds cost ``folds`` learnings per scenario
instead of one per distinct held-out sheet (about 25 s of CPU each); parts whose training
databases a deletion leaves unchanged are not relearned (:func:`learn_plan_model`'s cache).

* ``context``: one needed object's type is replaced by a hyponym; correct when the plan binds
  the role to that object. Baseline: the workspace object most similar to the concept (nltk's
  Wu–Palmer similarity, in place of the paper's word embeddings, none being installable here).
* ``partial``: one needed object (one with a storage fact) is removed and the place where it is
  kept put in the workspace; correct when the plan says it is not in view and names that place
  first. Baseline: the place with the highest average (nltk Wu–Palmer) similarity of the object
  to the things stored there in training.
* ``missing``: the task's sheets are deleted; correct when the system asks, and, told the
  deleted sheet's step sentences as the answer (annotated by part A of the model, see
  :func:`mlnplan.plans.annotate.annotate_sheet`), plans with the new sheet and reproduces the
  original steps' action cores and object senses. No baseline (the paper has none).
"""

from __future__ import annotations

import random
import time
from dataclasses import dataclass, field

from mlnplan.plans import evidence as ev
from mlnplan.plans.world import DEFAULT_ABSTRACTIONS, World, WorldObject

DISTRACTORS = 4
SCENARIOS = ("context", "partial", "missing")
PAPER = {"context": (0.96, 0.62), "partial": (0.70, 0.42), "missing": (0.48, None)}


@dataclass(frozen=True)
class Case:
    sheet: int
    concept: str | None
    world: World
    expected: str | None
    note: str = ""


@dataclass(frozen=True)
class ScenarioReport:
    scenario: str
    n: int
    correct: int
    baseline_correct: int | None
    seconds: float
    failures: tuple[str, ...] = field(default=())
    folds: int = 5

    @property
    def accuracy(self) -> float:
        return self.correct / self.n if self.n else 0.0

    @property
    def baseline_accuracy(self) -> float | None:
        return None if self.baseline_correct is None else self.baseline_correct / self.n

    def to_json(self) -> dict:
        return {"scenario": self.scenario, "accuracy": round(self.accuracy, 4),
                "baseline_accuracy": None if self.baseline_accuracy is None
                else round(self.baseline_accuracy, 4), "n": self.n,
                "seconds": round(self.seconds, 2), "folds": self.folds,
                "failures": list(self.failures)}

    def table(self) -> str:
        ours, base = PAPER.get(self.scenario, (None, None))
        b = "-" if self.baseline_accuracy is None else f"{100 * self.baseline_accuracy:.0f} %"
        pb = "-" if base is None else f"{100 * base:.0f} %"
        po = "-" if ours is None else f"{100 * ours:.0f} %"
        lines = ["| scenario | ours | baseline | paper | paper baseline | n | seconds |",
                 "|---|---:|---:|---:|---:|---:|---:|",
                 f"| {self.scenario} | {100 * self.accuracy:.0f} % ({self.correct}/{self.n}) | {b} "
                 f"| {po} | {pb} | {self.n} | {self.seconds:.0f} |"]
        if self.failures:
            lines.append("")
            lines.append("failing cases:")
            lines.extend(f"  {f}" for f in self.failures)
        return "\n".join(lines)


def _abstract(sim, concept) -> bool:
    return any(sim.is_a(concept, a) for a in DEFAULT_ABSTRACTIONS)


def _test_sheets(kb):
    return [i for i, s in enumerate(kb.sheets) if s.steps and s.source.startswith("corl18")]


def _distractors(kb, sim, rng, concept, taken):
    pool = sorted({c for s in kb.howtos for c, _ in ev.needed_concepts(s)
                   if not _abstract(sim, c)})
    pool = [c for c in pool if c not in taken and not sim.is_a(c, concept)
            and not sim.is_a(concept, c)]
    return [WorldObject(f"d{k}", c) for k, c in enumerate(rng.sample(pool, min(DISTRACTORS, len(pool))))]


def build_cases(kb, sim, scenario: str, *, n: int, seed: int) -> list[Case]:
    """``n`` seeded test cases of ``scenario`` from ``kb``'s sheets."""
    rng = random.Random(seed)
    tx = sim.tx
    sheets = _test_sheets(kb)
    out: list[Case] = []
    tries = 0
    stored = dict(kb.storage)
    while len(out) < n and tries < 100 * n:
        tries += 1
        h = rng.choice(sheets)
        sheet = kb.sheets[h]
        needs = [(c, p) for c, p in ev.needed_concepts(sheet) if not _abstract(sim, c)]
        if scenario == "missing":
            out.append(Case(h, None, World(tuple(WorldObject(f"o{k}", c, p)
                                                 for k, (c, p) in enumerate(needs))), None))
            continue
        if not needs:
            continue
        c, props = rng.choice(needs)
        others = [WorldObject(f"o{k}", c2, p2) for k, (c2, p2) in enumerate(needs) if c2 != c]
        if scenario == "context":
            hypos = sorted(tx.hyponyms(c))
            if not hypos:
                continue
            target = WorldObject("target", rng.choice(hypos), props)
            objs = others + [target]
            expected = "target"
        else:
            if c not in stored:
                continue
            place = stored[c]
            objs = [o for o in others if not sim.is_a(o.type, place)] + [WorldObject("target_place", place)]
            expected = place
        objs += _distractors(kb, sim, rng, c, {o.type for o in objs})
        out.append(Case(h, c, World(tuple(objs)), expected))
    return out


def folds(kb, k: int) -> dict[int, int]:
    """``{sheet index: fold}``: sheets (howtos with equal title frames together) sorted by a
    hash of (source, title) and dealt round robin into ``k`` folds (``k=0``: one fold per
    sheet, leave one sheet out)."""
    import hashlib

    # howtos with the same title frame ("Boil water." twice) form one unit: the *missing*
    # scenario deletes them together, so they fall into one fold and share its model
    units: dict = {}
    for i, sh in enumerate(kb.sheets):
        units.setdefault(sh.frame if sh.steps else ("fact", i), []).append(i)
    if k <= 0:
        return {i: n for n, members in enumerate(units.values()) for i in members}
    order = sorted(units.values(), key=lambda m: hashlib.sha256(
        f"{kb.sheets[m[0]].source}\0{kb.sheets[m[0]].title}\0{m[0]}".encode()).hexdigest())
    return {i: n % k for n, members in enumerate(order) for i in members}


def held_out_weights(kb, held, fold_of, *, deleted=(), seed, sim, models, learned):
    """The plan model learned without the sheets ``held`` and their folds, and without the
    sheets ``deleted`` (cached in ``models`` by what was left out)."""
    from mlnplan.plans.training import learn_plan_model

    fs = {fold_of[i] for i in held}
    skip = tuple(sorted(set(held) | set(deleted) | {i for i, f in fold_of.items() if f in fs}))
    if skip not in models:
        models[skip] = learn_plan_model(kb.without(skip), seed=seed, sim=sim, cache=learned)[0]
    return models[skip]


def _storage_indices(kb, thing):
    return [i for i, s in enumerate(kb.sheets) if s.is_fact and s.frame.core == "Storing"
            and s.frame.role("obj_to_be_stored") and s.frame.role("obj_to_be_stored").sense == thing]


def kb_and_similarity(kb=None, sim=None):
    """``kb`` and ``sim``, the bundled sheets and the default similarity where ``None``."""
    if kb is None:
        from mlnplan.plans.knowledge import default_kb

        kb = default_kb()
    if sim is None:
        from mlnplan.plans.similarity import default_similarity

        sim = default_similarity()
    return kb, sim


def evaluate_scenario(scenario: str, *, n: int = 50, seed: int = 0, kb=None, sim=None,
                      progress: bool = False, n_folds: int = 5,
                      caches=None) -> ScenarioReport:
    """Run ``n`` cases of ``scenario`` with weights held out by ``n_folds`` folds (0: leave
    one sheet out); see the module notes. ``caches``: a dict shared between calls (learned
    models and part weights; the same data gives the same weights)."""
    from mlnplan.errors import InvalidOptionError
    from mlnplan.plans.planner import plan

    if scenario not in SCENARIOS:
        raise InvalidOptionError(f"unknown scenario {scenario!r}; known: {', '.join(SCENARIOS)}")
    kb, sim = kb_and_similarity(kb, sim)
    t0 = time.perf_counter()
    cases = build_cases(kb, sim, scenario, n=n, seed=seed)
    fold_of = folds(kb, n_folds)
    caches = {} if caches is None else caches
    models = caches.setdefault(("models", n_folds, seed), {})
    learned = caches.setdefault(("parts", seed), {})  # (part, digest) -> weights
    correct = 0
    base = 0
    failures = []
    for case in cases:
        sheet = kb.sheets[case.sheet]
        deleted: list[int] = []
        if scenario == "partial":
            deleted = _storage_indices(kb, case.concept)
        elif scenario == "missing":
            deleted = [i for i, s in enumerate(kb.sheets) if s.steps and s.frame == sheet.frame]
        answer_kb = kb.without(deleted)
        mln = held_out_weights(kb, [case.sheet], fold_of, deleted=deleted, seed=seed, sim=sim,
                               models=models, learned=learned)
        p = plan(sheet.title, case.world, kb=answer_kb, sim=sim, mln=mln)
        if scenario == "missing":
            ok, why = _missing_case(p, sheet, answer_kb, case.world, sim, mln)
        else:
            b = scored_binding(p, case.concept)
            if scenario == "context":
                ok = b is not None and b.object == case.expected
                got = None if b is None else b.object
                why = f"bound {got}, expected {case.world.object('target').type}"
                best = max(case.world.objects, key=lambda o: (sim.tx.similarity(o.type, case.concept), o.id))
                base += best.id == case.expected
            else:
                ok = (b is not None and b.object is None and b.locations
                      and b.locations[0].place == case.expected)
                got = None if b is None else (b.object or (b.locations[0].place if b.locations else None))
                why = f"got {got}, expected {case.expected}"
                base += _average_baseline(case.concept, answer_kb, sim) == case.expected
        correct += bool(ok)
        if not ok:
            failures.append(f"{sheet.title} [{case.concept}]: {why}")
    return ScenarioReport(scenario, len(cases), correct, None if scenario == "missing" else base,
                          time.perf_counter() - t0, tuple(failures), n_folds)


def scored_binding(p, concept):
    """The binding of ``concept`` that *context* and *partial* score: the first one that is
    not abstract. A step refined into sub-steps ("Serve some wine.") binds its roles
    abstractly (no object); its sub-steps ("Fill the glass with the beverage.") bind the
    concept to the workspace, and that is what the plan does with it."""
    return next((b for s in p.steps for b in s.bindings
                 if b.concept == concept and not b.abstract), None)


def _average_baseline(concept, kb, sim) -> str | None:
    by_place: dict[str, list[float]] = {}
    for thing, place in kb.storage:
        by_place.setdefault(place, []).append(sim.tx.similarity(concept, thing))
    if not by_place:
        return None
    return max(sorted(by_place), key=lambda p: sum(by_place[p]) / len(by_place[p]))


def _missing_case(p, sheet, kb, world, sim, mln):
    from mlnplan.plans.annotate import annotate_sheet
    from mlnplan.plans.planner import plan

    from mlnplan.errors import SheetFormatError

    if p.status != "unknown_task":
        return False, f"did not ask (status {p.status})"
    try:
        new = annotate_sheet(sheet.title, [s.sentence for s in sheet.steps], kb=kb, sim=sim,
                             mln=mln)
    except SheetFormatError:
        # deleting the task's sheets left its action core with no sheet at all: the title's
        # verb is now an unknown action, and a sheet needs a known core for its title
        return False, f"asked, but the title's core {sheet.frame.core} is unknown once deleted"
    kb2 = kb.with_sheet(new)
    p2 = plan(sheet.title, world, kb=kb2, sim=sim, mln=mln)
    if not p2.planned or p2.procedures[0].index != len(kb2.sheets) - 1:
        return False, "asked, but did not plan with the answer"
    want = [(f.core, sorted(x.sense for r, x in f.objects if r not in ev.ABSTRACT_ROLES))
            for f in sheet.frames]
    got = [(f.core, sorted(x.sense for r, x in f.objects if r not in ev.ABSTRACT_ROLES))
           for f in new.frames]
    if [c for c, _ in want] != [c for c, _ in got]:
        return False, f"cores {[c for c, _ in got]} != {[c for c, _ in want]}"
    for (c, w), (_, g) in zip(want, got):
        if not set(w) <= set(g):
            return False, f"{c}: senses {g} lack {sorted(set(w) - set(g))}"
    return True, ""
