"""Role labelling (part E of kb/household.mln): the engine labels each object with a role of
the inferred action core, from the sense's closeness to the sheets' fillers and the parse's
relation (object of the verb, of "into", "with", "on" ...)."""

import pytest


@pytest.fixture(scope="module")
def kb(wordnet):
    from mlnplan.plans.knowledge import default_kb

    return default_kb()


def _roles(frame):
    return {r: f.sense for r, f in frame.roles if r != "action_verb"}


def test_taught_sentences_get_roles_from_the_engine(kb):
    from mlnplan.plans import annotate_sheet

    s = annotate_sheet("Make tea.", ["Put the pot on the stove.", "Fill the kettle with water.",
                                     "Pour the milk into the glass."], kb=kb)
    put, fill, pour = (st.frames[0] for st in s.steps)
    assert put.core == "Putting" and _roles(put) == {"obj_to_be_put": "pot.n.01",
                                                     "location": "stove.n.01"}
    # the same two nouns in the other order of the sentence keep their roles
    assert fill.core == "Filling" and _roles(fill) == {"goal": "kettle.n.01",
                                                       "stuff": "water.n.06"}
    assert pour.core == "Pouring" and _roles(pour) == {"stuff": "milk.n.01",
                                                       "goal": "glass.n.02"}


def test_role_evidence_reads_the_relations_of_the_sheets(kb, wordnet):
    from mlnplan.plans.evidence import NO_ROLE, role_evidence
    from mlnplan.plans.roles import role_relations
    from mlnplan.plans.similarity import default_similarity

    sim = default_similarity()
    rel = role_relations(kb, sim)
    assert rel[("Putting", "location")].get("on", 0) > 0
    assert rel[("Putting", "obj_to_be_put")].get("dobj", 0) > rel[("Putting", "location")].get("dobj", 0)
    e = role_evidence("Putting", [("pot-2", "pot.n.01", "dobj"), ("stove-5", "stove.n.01", "on")],
                      kb, sim, rel)
    atoms = {(a.predicate, a.args): v for a, v in e.atoms}
    assert atoms[("rel_first", ("pot-2", "obj_to_be_put"))] == 1.0
    assert atoms[("rel_first", ("stove-5", "location"))] == 1.0
    assert ("rel_first", ("stove-5", "obj_to_be_put")) not in atoms
    assert dict(e.domains)["role"][-1] == NO_ROLE and e.queries == ("action_role",)
