"""Plan inference end to end (needs WordNet): procedures, bindings, substitution, locations,
unknown tasks, and the CLI's JSON."""

import json

import pytest

from conftest import ROOT

from mlnplan.plans import kitchen_world, load_kb, load_world, locate, plan
from mlnplan.plans.world import WorldObject, parse_world

EXAMPLES = ROOT / "examples" / "plans"


@pytest.fixture(scope="module")
def kb(wordnet):
    return load_kb()


def _binding(p, concept):
    return next(b for s in p.steps for b in s.bindings if b.concept == concept)


def test_own_or_more_specific_type_is_used(kb):
    w = parse_world({"objects": [{"id": "table", "type": "table.n.02"},
                                 {"id": "apple", "type": "apple.n.01"},
                                 {"id": "cup", "type": "cup.n.01"}]})
    p = plan("Prepare a fruit.", w, kb=kb)
    assert p.status == "planned" and p.procedures[0].title == "Prepare a fruit."
    fruit = _binding(p, "edible_fruit.n.01")
    assert fruit.object == "apple" and not fruit.substituted and fruit.probability > 0.9


def test_substitute_when_the_concept_is_absent(kb):
    w = parse_world({"objects": [{"id": "table", "type": "table.n.02"},
                                 {"id": "cup", "type": "cup.n.01"},
                                 {"id": "cupboard", "type": "cupboard.n.01"}],
                     "absent": ["glass.n.02"]})
    p = plan("Serve a beverage.", w, kb=kb)
    glass = _binding(p, "glass.n.02")
    assert glass.object == "cup" and glass.substituted
    assert 0.5 < glass.probability < 1.0
    # with a glass in view, the glass itself is used
    p2 = plan("Serve a beverage.", w.with_object(WorldObject("glass", "glass.n.02")), kb=kb)
    assert _binding(p2, "glass.n.02").object == "glass"


def test_unseen_object_gets_places_to_look(kb):
    p = plan("Prepare cereals.", load_world(EXAMPLES / "breakfast.json"), kb=kb)
    milk = _binding(p, "milk.n.01")
    assert milk.object is None and milk.locations[0].object == "fridge"
    assert abs(sum(l.probability for l in milk.locations) - 1.0) < 1e-6
    assert _binding(p, "cereal.n.03").object == "cereal"


def test_unknown_task_gives_the_question(kb):
    p = plan("Prepare breakfast.", kitchen_world(), kb=kb)
    assert p.status == "unknown_task"
    assert p.question == "How do I prepare breakfast?"
    assert not p.steps


def test_procedures_ranked_by_workspace_fit(kb):
    stove = parse_world({"objects": [{"id": "pot", "type": "pot.n.01"},
                                     {"id": "stove", "type": "stove.n.01"}]})
    kettle = parse_world({"objects": [{"id": "kettle", "type": "kettle.n.01"}]})
    by_pot = plan("Boil water.", stove, kb=kb)
    by_kettle = plan("Boil water.", kettle, kb=kb)
    first = lambda p: [f.role("goal").sense for f in kb.sheets[p.procedures[0].index].frames
                       if f.core == "Filling"][0]
    assert first(by_pot) == "pot.n.01" and first(by_kettle) == "kettle.n.01"
    assert by_pot.procedures[0].probability > by_pot.procedures[1].probability


def test_locate_any_noun_and_exclusion(kb):
    d = locate("milk", kitchen_world(), kb=kb)
    assert d.thing == "milk.n.01"
    assert d.best.place == "electric_refrigerator.n.01" and d.best.object == "fridge"
    assert abs(sum(l.probability for l in d.locations) - 1.0) < 1e-6
    d2 = locate("milk", kitchen_world(), kb=kb, not_in=("fridge",))
    assert dict((l.place, l.probability) for l in d2.locations)["electric_refrigerator.n.01"] < 1e-9
    assert d2.best.place != "electric_refrigerator.n.01"
    # no sheet mentions ketchup: its closest stored relatives decide
    d3 = locate("ketchup", kb=kb)
    assert d3.thing == "catsup.n.01" and d3.relatives and d3.best.probability > 0.3


def test_context_is_reduced(kb):
    p = plan("Boil water.", kitchen_world(), kb=kb)
    c = p.context
    assert 0 < c.synset_fraction < 0.02
    assert 0 < c.sheets_grounded < c.sheets_total


def test_cli_plan_and_locate_json(kb, capsys):
    from mlnplan.cli import main

    assert main(["plan", "Clear the table.", "--world", str(EXAMPLES / "clear_table.json"),
                 "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["status"] == "planned" and out["procedures"][0]["title"] == "Clear the table."
    assert main(["locate", "milk", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["object"] == "milk.n.01"
    assert max(out["locations"], key=out["locations"].get) == "electric_refrigerator.n.01"


def test_title_noun_sense_is_chosen_against_the_known_procedures(kb):
    # "pasta" is pasta.n.01 (the dough) first in WordNet, pasta.n.02 (the dish) in the title of
    # "Boil pasta."; the sense is inferred jointly with the core, knowing which senses the
    # core's procedures are about (titled), so the task is known in the built-in kitchen
    for text, sense in (("Boil pasta.", "pasta.n.02"), ("Make an oatmeal.", "oatmeal.n.02")):
        p = plan(text, kb=kb)
        assert p.task.objects[0][1] == sense, (text, p.task)
        assert p.status == "planned" and p.procedures[0].title == text
    # a task no sheet is about stays unknown
    assert plan("Prepare breakfast.", kb=kb).status == "unknown_task"
