"""The learned plan model is what `make kb` writes, and the evaluation holds out what it says.

Relearning takes about a minute of CPU, too slow for the suite; instead the learned file's
header records a digest of every part's training databases, recomputed here from the sheets
(a few seconds). A change to the sheets, the evidence builders or the training cases that is
not followed by `make kb` fails this test.
"""

import re

import pytest

from conftest import ROOT

LEARNED = ROOT / "kb" / "household.learned.mln"


@pytest.fixture(scope="module")
def sim(wordnet):
    from mlnplan.plans.similarity import default_similarity

    return default_similarity()


def test_learned_file_matches_the_training_data(sim):
    from mlnplan.plans.knowledge import load_kb
    from mlnplan.plans.model import plan_model
    from mlnplan.plans.training import header, part_databases

    first_two = "".join(LEARNED.read_text(encoding="utf-8").splitlines(keepends=True)[:2])
    # part B's evidence reads part D's answers: with the file's own part-D weights (which
    # part D's digest vouches for), not relearned here, whose last bits may differ by machine
    parts = part_databases(load_kb(), sim, seed=0, locator=plan_model(LEARNED))
    assert first_two == header(0, parts), "kb/household.learned.mln is stale: run `make kb`"


def test_learned_file_is_the_hand_model_with_learned_weights():
    from mlnplan.plans.model import model_path, plan_model
    from mlnplan.plans.training import PARTS, part_of

    hand, learned = plan_model(learned=False), plan_model(model_path())
    assert [f.formula for f in hand.formulas] == [f.formula for f in learned.formulas]
    assert [p.name for p in hand.predicates] == [p.name for p in learned.predicates]
    soft = [(h, l) for h, l in zip(hand.formulas, learned.formulas) if not h.hard]
    assert all(part_of(h.formula) in PARTS for h, _ in soft)
    # every soft weight was learned (none is left at its starting value)
    assert all(h.weight != l.weight for h, l in soft)


def test_parts_are_separable():
    """Each soft formula mentions exactly one part's query predicates, which is what makes
    learning the parts separately the same optimum as learning them jointly."""
    from mlnplan.plans.model import plan_model
    from mlnplan.plans.training import PARTS

    for wf in plan_model(learned=False).formulas:
        names = {a.predicate for a in wf.formula.atoms()}
        touched = [p for p, qs in PARTS.items() if names & set(qs)]
        assert len(touched) <= 1, wf.formula
        assert touched or wf.hard


def test_a_held_out_sheet_never_reaches_the_weights_that_answer_it(sim, monkeypatch):
    import mlnplan.plans.training as training
    from mlnplan.plans.evaluation import build_cases, folds, held_out_weights
    from mlnplan.plans.knowledge import load_kb

    kb = load_kb()
    seen = []
    # the "model" learned is the knowledge base it was learned from, so the test can look in it
    monkeypatch.setattr(training, "learn_plan_model",
                        lambda kb2, **kw: (seen.append(kb2) or (kb2, 0)))
    fold_of = folds(kb, 5)
    assert set(fold_of.values()) == set(range(5))
    # equal title frames ("Boil water." twice) share a fold: deleting them keeps one model
    boil = [i for i, s in enumerate(kb.sheets) if s.title == "Boil water." and s.steps]
    assert len(boil) == 2 and fold_of[boil[0]] == fold_of[boil[1]]
    models = {}
    for case in build_cases(kb, sim, "context", n=6, seed=1):
        used = held_out_weights(kb, [case.sheet], fold_of, seed=0, sim=sim, models=models,
                                learned={})
        kept = {id(s) for s in used.sheets}
        assert id(kb.sheets[case.sheet]) not in kept
        f = fold_of[case.sheet]
        assert all(fold_of[i] != f for i, s in enumerate(kb.sheets) if id(s) in kept)
        assert len(kept) > len(kb.sheets) // 2
    assert 1 <= len(seen) <= 5        # one learning per fold, whatever the number of cases


def test_leaving_a_sheet_out_changes_only_its_part_c_databases(sim):
    """Distractors are chosen per database, so holding a sheet out keeps the other sheets'
    grounding databases as they were (what lets the evaluation reuse learned parts)."""
    from mlnplan.plans.evidence import needed_concepts
    from mlnplan.plans.knowledge import load_kb
    from mlnplan.plans.training import grounding_databases

    kb = load_kb()

    def others_need(i):
        return {c for j, s in enumerate(kb.sheets) if j != i for c, _ in needed_concepts(s)}

    # a howto all of whose objects other sheets need too: the distractor pool stays the same
    h = next(i for i, s in enumerate(kb.sheets) if s.steps
             and {c for c, _ in needed_concepts(s)} <= others_need(i))
    full = grounding_databases(kb, sim)
    held = grounding_databases(kb.without([h]), sim)
    assert len(held) < len(full)
    assert set(held) <= set(full)
