"""Commands from another study: WordNet relatedness in the lexical backoff, command evidence
(what a command's words name), command-feature preferences learned by the engine."""

from __future__ import annotations

import math

import numpy as np
import pytest

from mlnplan.errors import GroundingError
from mlnplan.language.models import WeightedCommand, make_model, model_from_dict
from mlnplan.logic import GroundAtom
from mlnplan.rewards.hypotheses import hypothesis_space
from mlnplan.rewards.kb import command_predicates, load_task_model, preference_formulas, state_predicates
from mlnplan.rewards.mentions import command_evidence
from mlnplan.rewards.world import parse_state

# AMT layout: room0 green (shown tan), room1 red (orange), room2 blue (teal); star in room0
AMT = ("room,5,0,10,6,4 room,10,6,10,10,4 room,1,0,4,10,0 door,3,4,3,3 door,8,4,8,3 door,5,6,6,6 "
       "block,12,0,2,6 agent,8,6")
SHOWN = (("roomIsRed", "roomIsOrange"), ("roomIsGreen", "roomIsTan"), ("roomIsBlue", "roomIsTeal"),
         ("shapeChair", "shapeStar"))


def _room_data():
    return [WeightedCommand.make(["go", "to", "red", "room"], [(["agentInRoom", "agent", "room", "roomIsRed", "room"], 1.0)]),
            WeightedCommand.make(["go", "to", "blue", "room"], [(["agentInRoom", "agent", "room", "roomIsBlue", "room"], 1.0)])]


@pytest.mark.parametrize("name", ["bow", "ibm2"])
def test_named_relatedness_is_the_default_and_round_trips(name):
    m = make_model(name, lexical=0.5).fit(_room_data())
    assert m.options()["relatedness"] == "named"
    w = make_model(name, lexical=0.5, relatedness="wordnet").fit(_room_data())
    assert model_from_dict(w.to_dict()).relatedness == "wordnet"
    with pytest.raises(ValueError, match="relatedness"):
        make_model(name, relatedness="cosine")


def test_wordnet_relatedness_ranks_colour_words(wordnet):
    from mlnplan.taxonomy.relatedness import word_relatedness as rel

    assert rel("tan", "tan") == 1.0
    assert rel("beige", "tan") > rel("beige", "teal") and rel("beige", "tan") > rel("beige", "orange")
    assert rel("green", "teal") == 1.0 > rel("green", "orange")       # teal is a kind of green
    assert rel("blue", "teal") == 1.0                                    # a lemma of teal: blue_green
    assert rel("red", "orange") > rel("red", "teal")                     # orange: "between red and yellow"
    # a gloss mention is below the word itself: "blue" is defined by "green"
    assert rel("blue", "green") < rel("blue", "blue")
    assert rel("to", "orange") == 0.0


@pytest.mark.parametrize("name", ["bow", "ibm2"])
def test_wordnet_backoff_prefers_the_room_a_new_word_is_most_related_to(name, wordnet):
    """Trained on red and blue rooms; tested where the rooms are teal, orange and tan: "green"
    names no machine word, so the named backoff ties the rooms and the WordNet one picks teal;
    "blue" among blue and green rooms goes with the blue one only."""
    machines = {c: ["agentInRoom", "agent", "room", f"roomIs{c}", "room"] for c in ("Teal", "Orange", "Tan")}
    named = make_model(name, lexical=0.5).fit(_room_data())
    wn = make_model(name, lexical=0.5, relatedness="wordnet").fit(_room_data())
    cmd = ["go", "to", "green", "room"]
    a = named.log_probabilities(cmd, list(machines.values()))
    assert a[0] == pytest.approx(a[1]) == pytest.approx(a[2])
    b = dict(zip(machines, wn.log_probabilities(cmd, list(machines.values()))))
    assert b["Teal"] > b["Orange"] + 0.4 and b["Orange"] == pytest.approx(b["Tan"])
    two = [["agentInRoom", "agent", "room", "roomIsBlue", "room"], ["agentInRoom", "agent", "room", "roomIsGreen", "room"]]
    seen = make_model(name, lexical=0.5, relatedness="wordnet").fit(
        [WeightedCommand.make(["go", "to", "teal", "room"], [(["agentInRoom", "agent", "room", "roomIsTeal", "room"], 1.0)])])
    blue, green = seen.log_probabilities(["go", "to", "blue", "room"], two)
    assert blue > green + 0.4


def test_command_evidence_names_the_last_room_and_the_blocks():
    st = parse_state(AMT, colours="old")
    ev = dict(command_evidence("go into tan room and push star into orange room".split(), st, names=SHOWN,
                               relatedness="named"))
    assert ev == {GroundAtom("lastMentioned", ("room1",)): 1.0, GroundAtom("mentions", ("block0",)): 1.0}
    assert command_evidence("go through the door".split(), st, names=SHOWN, relatedness="named") == ()
    # without the shown names the rooms are green, red and blue
    ev = dict(command_evidence("go to the red room".split(), st, relatedness="named"))
    assert ev == {GroundAtom("lastMentioned", ("room1",)): 1.0}


def test_command_evidence_with_wordnet(wordnet):
    st = parse_state(AMT, colours="old")
    ev = dict(command_evidence("from beige room push star to green room".split(), st, names=SHOWN))
    assert GroundAtom("lastMentioned", ("room2",)) in ev          # green names teal
    ev = dict(command_evidence("walk to the cream room".split(), st, names=SHOWN))
    assert not any(a.predicate == "lastMentioned" for a in ev)    # WordNet has no colour "cream"


def test_the_features_kb_declares_command_predicates_apart_from_state_predicates(tmp_path):
    mln = load_task_model("cleanup_mentions.mln")
    assert command_predicates(mln) == ("lastMentioned", "mentions")
    assert not {"lastMentioned", "mentions"} & {p.name for p in state_predicates(mln)}
    assert len(preference_formulas(mln)) == 3
    assert all(wf.weight == 0 for wf in preference_formulas(mln))
    bad = tmp_path / "bad.mln"
    bad.write_text(_kb("cleanup.mln").read_text(encoding="utf-8") + "\nmentions(room)\n", encoding="utf-8")
    with pytest.raises(GroundingError, match="mentions"):
        load_task_model(bad)


def _kb(name):
    from mlnplan.resources import kb_path

    return kb_path(name)


def test_a_command_preference_moves_the_posterior_as_it_says():
    """With the kb's weight 0 the command evidence changes nothing; with a positive weight on
    "the room named last is the block's goal" the block task to that room gains."""
    st = parse_state(AMT, colours="old")
    space = hypothesis_space(st, kb="cleanup_mentions.mln", machine_names=SHOWN)
    plain = hypothesis_space(st, kb="cleanup.mln", machine_names=SHOWN)
    ev = command_evidence("push star into orange room".split(), st, names=SHOWN, relatedness="named")
    zero = space.with_command(ev).posterior(grouping="reward", hypotheses=False).tasks
    base = plain.posterior(grouping="reward", hypotheses=False).tasks
    assert zero == pytest.approx(base)
    prefs = preference_formulas(load_task_model("cleanup_mentions.mln"))
    w = 2.0
    moved = space.with_command(ev, formulas=(prefs[0], prefs[1].with_weight(w), prefs[2])).posterior(
        grouping="reward", hypotheses=False).tasks
    goal = "blockInRoom(block0, room1)"
    odds = lambda p: p[goal] / (1.0 - p[goal])  # noqa: E731
    # the formula holds for that task only, so its odds against the rest grow by exp(w)
    assert math.log(odds(moved)) == pytest.approx(math.log(odds(base)) + w, abs=1e-6)
    assert np.isclose(sum(moved.values()), 1.0)


def test_learned_preferences_on_expert_md_are_positive(shared_data, wordnet):
    """Learned by the engine (cll) from the expert study's commands labelled by IRL: naming the
    goal room last and naming the block both make a block task more probable."""
    from mlnplan.rewards.dataset import load_dataset
    from mlnplan.rewards.features import learn_preferences
    from mlnplan.rewards.grounding import TaskModelCache

    inst = load_dataset(shared_data, "expert-md")
    learned = learn_preferences(inst, TaskModelCache(kb="cleanup_expert_mentions.mln"))
    assert [wf.formula for wf in learned] == [wf.formula for wf in preference_formulas(
        load_task_model("cleanup_expert_mentions.mln"))]
    assert all(wf.weight > 0.5 for wf in learned)
