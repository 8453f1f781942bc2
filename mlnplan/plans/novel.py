"""Evaluation on objects and tasks that no sheet mentions (beside Table 1, issue 11).

* ``objects``: for every storage fact ("Keep the milk in the fridge."), a WordNet hyponym of
  the stored thing (one or two levels down) that no sheet names (``skim_milk.n.01``); with the
  fact deleted, :func:`~mlnplan.plans.planner.locate` must put it first where the fact kept its
  hypernym: it can only get there through the taxonomy and the other facts. Baseline: the
  place whose stored things are on average most similar (Wu–Palmer).
* ``tasks``: for every howto whose title names an object, the title with that object replaced
  by a hyponym no sheet names ("Serve a beverage." -> "Serve a lemonade."); the plan must pick
  that howto (or one with the same title frame). Baseline: the howto of the same action core
  whose title objects are most similar to the new object.

Weights are held out as in :mod:`.evaluation` (the case's sheet, its fold, the deleted facts).

Example
-------
>>> r = evaluate_novel("objects", n=5)        # doctest: +SKIP
>>> r.accuracy                                 # doctest: +SKIP
0.8
"""

from __future__ import annotations

import random
import re
import time

from mlnplan.plans.evaluation import (ScenarioReport, _average_baseline, _storage_indices,
                                      folds, held_out_weights, kb_and_similarity)

NOVEL = ("objects", "tasks")


def _mentioned(kb) -> set[str]:
    out = {t for t, _ in kb.storage} | {p for _, p in kb.storage}
    for f in kb.all_frames:
        out |= {x.sense for _, x in f.roles}
    return out


def _unmentioned_hyponyms(tx, concept, mentioned) -> list[str]:
    one = sorted(tx.hyponyms(concept))
    two = sorted({h for c in one for h in tx.hyponyms(c)} - set(one))
    return [h for h in one + two if h not in mentioned]


def object_cases(kb, sim, *, n, seed):
    """``(fact index list, thing, hyponym, place)`` cases, at most one per storage fact."""
    rng = random.Random(seed)
    mentioned = _mentioned(kb)
    out = []
    for thing, place in kb.storage:
        hyp = _unmentioned_hyponyms(sim.tx, thing, mentioned)
        if hyp:
            out.append((_storage_indices(kb, thing), thing, rng.choice(hyp), place))
    rng.shuffle(out)
    return out[:n]


def _word_for(tx, synset) -> str | None:
    """A lemma of ``synset`` whose first noun sense is the synset (so the text means it)."""
    for lemma in tx.sense(synset).lemmas:
        senses = tx.senses(lemma, pos="n")
        if senses and senses[0].name == synset:
            return lemma.replace("_", " ")
    return None


def task_cases(kb, sim, *, n, seed):
    """``(sheet index, new instruction, old sense, new sense)`` cases."""
    rng = random.Random(seed)
    tx = sim.tx
    mentioned = _mentioned(kb)
    out, seen = [], set()
    for i, sh in enumerate(kb.sheets):
        if not sh.steps or sh.frame in seen or not sh.source.startswith("corl18"):
            continue
        seen.add(sh.frame)
        objs = [f.sense for _, f in sh.frame.objects]
        if len(objs) != 1:
            continue
        old = objs[0]
        words = re.findall(r"[A-Za-z]+", sh.title)
        hit = next((w for w in words if any(s.name == old or sim.is_a(old, s.name)
                                            for s in tx.senses(w, pos="n"))), None)
        if hit is None:
            continue
        cands = []
        for h in _unmentioned_hyponyms(tx, old, mentioned):
            word = _word_for(tx, h)
            if word:
                cands.append((h, word))
        if not cands:
            continue
        h, word = rng.choice(cands)
        text = re.sub(rf"\b{re.escape(hit)}\b", word, sh.title, count=1)
        out.append((i, text, old, h))
    rng.shuffle(out)
    return out[:n]


def evaluate_novel(kind: str, *, n: int = 50, seed: int = 0, kb=None, sim=None,
                   n_folds: int = 5, caches=None) -> ScenarioReport:
    """Accuracy (and baseline) on objects or tasks no sheet mentions (module notes)."""
    from mlnplan.errors import InvalidOptionError
    from mlnplan.plans.planner import locate, plan
    from mlnplan.plans.world import World, kitchen_world

    if kind not in NOVEL:
        raise InvalidOptionError(f"unknown kind {kind!r}; known: {', '.join(NOVEL)}")
    kb, sim = kb_and_similarity(kb, sim)
    t0 = time.perf_counter()
    caches = {} if caches is None else caches
    models = caches.setdefault(("models", n_folds, seed), {})
    learned = caches.setdefault(("parts", seed), {})
    fold_of = folds(kb, n_folds)
    correct = base = 0
    failures = []
    if kind == "objects":
        cases = object_cases(kb, sim, n=n, seed=seed)
        for facts, thing, hyp, place in cases:
            mln = held_out_weights(kb, facts, fold_of, seed=seed, sim=sim, models=models,
                                   learned=learned)
            answer_kb = kb.without(facts)
            d = locate(hyp, World(), kb=answer_kb, sim=sim, mln=mln)
            got = d.best.place if d.best else None
            correct += got == place
            base += _average_baseline(hyp, answer_kb, sim) == place
            if got != place:
                failures.append(f"{hyp} (a kind of {thing}): got {got}, expected {place}")
    else:
        cases = task_cases(kb, sim, n=n, seed=seed)
        world = kitchen_world()
        for i, text, old, new in cases:
            mln = held_out_weights(kb, [i], fold_of, seed=seed, sim=sim, models=models,
                                   learned=learned)
            p = plan(text, world, kb=kb, sim=sim, mln=mln)
            frame = kb.sheets[i].frame
            ok = p.planned and bool(p.procedures) and kb.sheets[p.procedures[0].index].frame == frame
            correct += ok
            cands = [s for s in kb.howtos if s.frame.core == frame.core and s.frame.objects]
            best = max(cands, key=lambda s: (max(sim.tx.similarity(new, f.sense)
                                                 for _, f in s.frame.objects), s.title))
            base += best.frame == frame
            if not ok:
                got = p.procedures[0].title if p.planned and p.procedures else p.status
                failures.append(f"{text} ({new} for {old}): got {got}")
    return ScenarioReport(f"novel {kind}", len(cases), correct, base,
                          time.perf_counter() - t0, tuple(failures), n_folds)
