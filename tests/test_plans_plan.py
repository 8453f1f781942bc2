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


def test_an_object_kept_in_a_place_in_view_is_findable(kb):
    """Part B's ``findable``: the sheet's objects not in view, each counted by the probability
    (part D) that it is kept in a storage place the workspace shows."""
    from mlnplan.plans import evidence as ev
    from mlnplan.plans.model import plan_model
    from mlnplan.plans.planner import kept_in_view
    from mlnplan.plans.similarity import default_similarity

    sim, mln = default_similarity(), plan_model()
    water = parse_world({"objects": [{"id": "water", "type": "water.n.06"}]})
    assert kept_in_view(["pot.n.01"], water, kb=kb, sim=sim, mln=mln) == {}
    shelf = water.with_object(WorldObject("cabinet", "cabinet.n.01"))
    got = kept_in_view(["pot.n.01", "water.n.06"], shelf, kb=kb, sim=sim, mln=mln)
    where = locate("pot.n.01", shelf, kb=kb)
    assert set(got) == {"pot.n.01"}     # the water is in view: nothing to look for
    assert got["pot.n.01"] == pytest.approx(
        sum(l.probability for l in where.locations if l.object == "cabinet"))
    assert got["pot.n.01"] > 0.5
    told = shelf.with_not_at("pot.n.01", "cabinet.n.01")
    assert kept_in_view(["pot.n.01"], told, kb=kb, sim=sim, mln=mln)["pot.n.01"] < 1e-9
    pot = next((i, s) for i, s in enumerate(kb.sheets) if s.title == "Boil water."
               and any(c == "pot.n.01" for c, _ in ev.needed_concepts(s)))
    atoms = dict(ev.sheet_evidence(["water.n.06"], [pot], shelf, sim, findable=got).atoms)
    h = f"h{pot[0]}"
    assert atoms[ev.GroundAtom("misfit", (h,))] == pytest.approx(0.5)
    assert atoms[ev.GroundAtom("findable", (h,))] == pytest.approx(got["pot.n.01"] / 2)
    # the learned weight rewards it: the pot sheet fits better once the cabinet is in view
    prob = lambda p: next(q.probability for q in p.procedures if q.index == pot[0])
    assert prob(plan("Boil water.", shelf, kb=kb)) > prob(plan("Boil water.", water, kb=kb))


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


def test_frames_without_a_verb_get_the_verb_of_their_sentence(wordnet):
    from mlnplan.plans.sheets import parse_sheets
    from mlnplan.plans.verbs import derive_verbs
    from mlnplan.taxonomy import taxonomy

    raw = load_kb(derive=False)
    # PRAC's data has no action_verb on any Adding frame; the files stay as written
    assert not any(f.role("action_verb") for f in raw.all_frames if f.core == "Adding")
    sheets = parse_sheets(
        "sheet: Keep cheese in the fridge.\n"
        "frame: Storing obj_to_be_stored=cheese.n.01 location=electric_refrigerator.n.01\n"
        "sheet: Prepare a fruit salad.\nframe: Cooking action_verb=cook.v.02 obj_to_be_cooked=salad.n.01\n"
        "step: Slice some fruits and add them.\n"
        "frame: Cutting action_verb=slice.v.03 obj_to_be_cut=edible_fruit.n.01\n"
        "frame: Adding theme=edible_fruit.n.01\n"
        "step: Pour the juice into the bowl.\n"
        "frame: Pouring stuff=juice.n.01 goal=bowl.n.03\n"
        "step: Pour the milk into the bowl.\n"
        "frame: Pouring action_verb=pour.v.01 stuff=milk.n.01 goal=bowl.n.03\n")
    fact, salad = derive_verbs(sheets, taxonomy())
    assert fact.frame.role("action_verb").sense == "keep.v.01"
    cut, add = salad.steps[0].frames
    assert cut == sheets[1].steps[0].frames[0]                 # annotated: kept
    assert add.role("action_verb").sense == "add.v.01"          # the verb slice did not take
    # a verb sense the core has elsewhere in the sheets wins
    assert salad.steps[1].frames[0].role("action_verb").sense == "pour.v.01"


def test_adding_and_storing_are_known_cores(kb):
    assert plan("Add the tea bags.", kb=kb).task.core == "Adding"
    assert plan("Keep the jam in the cupboard.", kb=kb).task.core == "Storing"


def test_a_core_no_sheet_uses_is_known_by_its_name(kb):
    # with "Clear the table." deleted no sheet clears anything, but the core definitions name
    # Clearing: the task is asked for, and the answer is annotated with the core, its lead
    # role taking the direct object
    from mlnplan.plans import annotate_sheet
    from mlnplan.plans.evidence import frame_evidence
    from mlnplan.plans.similarity import default_similarity

    rest = kb.without([i for i, s in enumerate(kb.sheets) if s.frame.core == "Clearing"])
    assert "Clearing" not in rest.known_cores
    e, _ = frame_evidence(("Clear-1", "clear"), [("table-3", "table")], rest,
                          default_similarity())
    assert "Clearing" in dict(e.domains)["core"]
    assert not any(a.predicate == "names" and a.args[1] == "Cutting" for a, _ in e.atoms)
    p = plan("Clear the table.", load_world(EXAMPLES / "clear_table.json"), kb=rest)
    assert p.status == "unknown_task" and p.task.core == "Clearing"
    s = annotate_sheet("Clear the table.", ["Put the fruits in the basket."], kb=rest)
    assert s.frame.core == "Clearing"
    assert s.frame.role("obj_to_be_cleared").sense == "table.n.02"


def test_an_executable_instruction_is_labelled_and_needs_its_lead_role(kb):
    rest = kb.without([i for i, s in enumerate(kb.sheets) if s.frame.core == "Putting"])
    p = plan("Put the cup on the table.", kitchen_world(), kb=rest)
    assert p.status == "planned" and len(p.steps) == 1
    roles = {b.role: b.concept for b in p.steps[0].bindings}
    assert roles == {"obj_to_be_put": "cup.n.01", "location": "table.n.02"}
    # "switch off" is no Cutting although switch_off.v.01 has the lemma "cut"
    assert plan("Switch off the oven.", kitchen_world(), kb=kb).procedures[0].title == \
        "Switch off the oven."


def test_a_procedure_whose_title_does_not_cover_the_direct_object_is_not_taken(kb):
    # "Set the table." (Putting, location = table) used to be the procedure of "Put the apple
    # on the table." (p 0.93: cutlery, plates and cups): its title leaves out what the
    # instruction acts on. The sheets' own Putting steps are training instructions that no
    # sheet refines, so part B learns that against the title's other fits.
    from mlnplan.plans import evidence as ev
    from mlnplan.plans.knowledge import default_kb
    from mlnplan.plans.similarity import default_similarity

    for thing in ("apple", "cup"):
        p = plan(f"Put the {thing} on the table.", kitchen_world(), kb=kb)
        assert p.status == "planned" and len(p.steps) == 1 and not p.procedures, thing
        assert {b.role for b in p.steps[0].bindings} == {"obj_to_be_put", "location"}
    assert plan("Set the table.", kitchen_world(), kb=kb).procedures[0].title == "Set the table."
    full = default_kb()
    sheet = next(s for s in full.sheets if s.title == "Set the table.")
    sim = default_similarity()
    atoms = dict(ev.sheet_evidence(("apple.n.01", "table.n.02"), [(0, sheet)], None, sim,
                                   lead="apple.n.01").atoms)
    assert any(a.predicate == "lead_unmatched" for a in atoms)
    atoms = dict(ev.sheet_evidence(("table.n.02",), [(0, sheet)], None, sim, lead="table.n.02").atoms)
    assert not any(a.predicate == "lead_unmatched" for a in atoms)


def test_a_verb_never_evokes_the_core_of_its_antonym(wordnet):
    # without its own sheet, "Switch on the mixer" came out as "Turn off the mixer." (switch on
    # and switch off are siblings in WordNet): the opposite action. Now the robot asks.
    from mlnplan.plans import plan
    from mlnplan.plans.knowledge import default_kb

    kb = default_kb()
    kb = kb.without([i for i, s in enumerate(kb.sheets) if s.title.startswith("Switch on the mixer")])
    p = plan("Switch on the mixer", kb=kb)
    assert p.status == "unknown_task" and p.question
    assert all(x.title != "Turn off the mixer." for x in p.procedures if x.probability > 0.5)
    q = plan("Switch on the mixer")                      # with its sheet: planned as before
    assert q.planned and q.task.core == "Starting"


def test_kept_in_view_asks_part_d_once_per_object_in_a_plan(wordnet, monkeypatch):
    # a plan ranks the sheets of several (sub-)tasks; each missing object's storage answer is
    # computed once ("Make an Italian dinner." took 2.5 s asking part D 105 times)
    from mlnplan.plans import planner

    calls = []
    real = planner.locate
    monkeypatch.setattr(planner, "locate", lambda thing, *a, **k: calls.append(thing) or real(thing, *a, **k))
    p = planner.plan("Make an Italian dinner.")
    assert p.planned and calls
    assert len(calls) == len(set(calls))


def test_plans_in_one_workspace_share_part_ds_answers(wordnet, monkeypatch):
    # a dialogue turn plans several times with the same knowledge and workspace: part D is
    # asked once per object over all of them, and a new workspace asks again
    from conftest import ROOT
    from mlnplan.plans import load_world, planner

    world = load_world(ROOT / "kb" / "dialogue_kitchen.json")
    calls = []
    real = planner.locate
    monkeypatch.setattr(planner, "locate", lambda thing, *a, **k: calls.append(thing) or real(thing, *a, **k))
    planner.plan("Prepare cereal.", world)
    first = len(calls)
    planner.plan("Prepare cereal.", world)
    assert first > 0 and len(calls) == first
    planner.plan("Prepare cereal.", load_world(ROOT / "kb" / "dialogue_kitchen.json"))
    assert len(calls) == 2 * first          # another workspace object: asked again


def test_a_compound_of_the_sentence_names_its_own_filler(kb):
    # "Make iced tea." names ice_tea.n.01 by two words (iced_tea is one of its lemmas): the
    # sheets do not thereby teach that "tea" alone can mean iced tea, so "Make tea." is a task
    # the robot asks about instead of planning iced tea (baking soda, the fridge)
    from mlnplan.plans.similarity import default_similarity

    senses = kb.word_senses(default_similarity())
    assert "ice_tea.n.01" not in senses.get("tea", ())
    assert "edible_fruit.n.01" in senses.get("fruit", ())   # a word that is the filler's kind still counts
    p = plan("Make tea.", kitchen_world(), kb=kb)
    assert p.status == "unknown_task" and p.question == "How do I make tea?"
    q = plan("Make iced tea.", kitchen_world(), kb=kb)
    assert q.planned and q.procedures[0].title == "Make iced tea."
