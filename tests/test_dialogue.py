"""The dialogue manager (no I/O): reading turns, the breakfast question and its answer,
facts, questions, storage knowledge, undo, and what :why shows. Needs WordNet."""

import pytest

from conftest import ROOT

EX = ROOT / "examples"


@pytest.fixture(scope="module")
def _wn(wordnet):
    return wordnet


def _dialogue(world="plans/breakfast.json", learned=()):
    from mlnplan.dialogue.manager import Dialogue
    from mlnplan.plans import load_world

    return Dialogue(load_world(EX / world), learned=learned)


def _binding(plan, concept):
    return next(b for s in plan.steps for b in s.bindings
                if b.concept == concept and not b.abstract)


@pytest.mark.parametrize("line, kind", [
    ("where is the milk?", "Question"), ("what can you do?", "Question"),
    ("how do I make tea?", "Question"), ("the box on the left is empty", "Fact"),
    ("the milk isn't in the fridge", "Fact"), ("there is no glass", "Fact"),
    ("the jam is kept in the fridge", "Fact"), ("I want cereal and a fruit", "Want"),
    ("I'd like a milkshake", "Want"), ("prepare breakfast", "Instruction"),
    ("clear the table.", "Instruction"), (":world add apple", "Command"), ("   ", "Empty"),
    ("x" * 10_000, "Unreadable"),
])
def test_turns_are_classified(_wn, line, kind):
    from mlnplan.dialogue.utterance import read_utterance

    assert type(read_utterance(line)).__name__ == kind


def test_reading_keeps_the_parts(_wn):
    from mlnplan.dialogue.utterance import read_utterance

    f = read_utterance("the box on the left is empty")
    assert (f.kind, f.subject.head, f.subject.place.phrase.head, f.properties) == \
        ("property", "box", "left", ("empty",))
    f = read_utterance("the milk is not in the fridge")
    assert (f.kind, f.negated, f.place.preposition, f.place.phrase.head) == \
        ("location", True, "in", "fridge")
    w = read_utterance("I want cereal and a fruit")
    assert [p.text for p in w.items] == ["cereal", "a fruit"]
    assert read_utterance("how do I make tea?").rest == "make tea"


def test_breakfast_question_answer_and_plan(_wn):
    d = _dialogue()
    r = d.turn("prepare breakfast")
    assert r.kind == "question" and r.text.endswith("What do you want for breakfast?")
    assert d.state.pending is not None and d.state.learned == ()
    r = d.turn("I want cereal and a fruit")
    assert r.kind == "learned" and r.plan.planned
    [sheet] = d.state.learned
    assert sheet.title == "Prepare breakfast." and [s.sentence for s in sheet.steps] == \
        ["Prepare cereal.", "Prepare a fruit."]
    assert all(s.frames for s in sheet.steps) and d.state.pending is None
    assert _binding(r.plan, "cereal.n.03").object == "cereal"
    assert _binding(r.plan, "edible_fruit.n.01").object == "apple"
    milk = _binding(r.plan, "milk.n.01")
    assert milk.object is None and milk.locations[0].object == "fridge"
    assert "look in: fridge" in r.text
    # a later session that loads what was learned knows how to prepare breakfast
    again = _dialogue(learned=d.state.learned)
    r2 = again.turn("Prepare breakfast.")
    assert r2.kind == "plan" and r2.plan.procedures[0].title == "Prepare breakfast."


def test_steps_as_the_answer_to_how(_wn):
    d = _dialogue("plans/milkshake.json")
    r = d.turn("make a cake")
    assert r.kind == "question" and "How do I make a cake?" in r.text
    r = d.turn("Put the milk into the blender. Start the blender.")
    assert r.kind == "learned"
    [sheet] = d.state.learned
    assert [f.core for s in sheet.steps for f in s.frames] == ["Putting", "Starting"]
    assert d.turn(":undo").text.startswith("Undone (what I learned")
    assert d.state.learned == () and d.state.pending is not None


def test_an_answer_without_known_actions_keeps_the_question(_wn):
    d = _dialogue()
    d.turn("prepare breakfast")
    r = d.turn("asdf qwerty zxcv")
    assert r.kind == "not_understood" and "What do you want for breakfast?" in r.text
    assert d.state.pending is not None and d.state.learned == ()


def test_not_in_the_fridge_recomputes_where_to_look(_wn):
    d = _dialogue()
    before = d.turn("where is the milk?").text
    assert "look in: fridge" in before
    r = d.turn("the milk is not in the fridge")
    assert r.kind == "fact"
    assert ("milk.n.01", "electric_refrigerator.n.01") in d.state.world.not_at
    assert "look in: fridge" not in r.text and "cabinet" in r.text
    d.turn(":undo")
    assert d.state.world.not_at == ()


def test_facts_change_the_workspace(_wn):
    d = _dialogue("dialogue/clear_table.json")
    d.turn("the box on the left is empty")
    assert d.state.world.object("box_left").properties == ("empty",)
    d.turn("the box on the left is full")
    assert d.state.world.object("box_left").properties == ("full",)
    r = d.turn("the box is empty")      # two boxes: which one?
    assert r.kind == "question" and "box_left" in r.text and "box_right" in r.text
    d.turn("there is no apple")
    assert not d.state.world.has("apple") and "apple.n.01" in d.state.world.absent
    d.turn("there is a cup on the table")
    assert d.state.world.object("cup").on == "table"


def test_storage_fact_goes_to_the_knowledge_base(_wn):
    d = _dialogue()
    r = d.turn("the jam is kept in the cupboard")
    assert r.kind == "learned"
    assert ("jam.n.01", "cupboard.n.01") in d.state.kb.storage
    assert d.state.learned[-1].is_fact
    r = d.turn("keep the jam in the cupboard")       # the imperative form: the plan model's Storing
    assert r.kind == "fact" and "already" in r.text


def test_questions(_wn):
    d = _dialogue()
    assert "Prepare cereals." in d.turn("what can you do?").text
    assert "apple" in d.turn("what do you see?").text
    assert d.turn("is there a bowl?").text.startswith("Yes: bowl")
    assert d.turn("do you see a glass?").text.startswith("No")
    assert "on table" in d.turn("where is the apple?").text
    r = d.turn("where is the flurbix?")
    assert r.kind == "not_understood" and "flurbix" in r.text


def test_why_shows_formulas_evidence_and_probabilities(_wn):
    d = _dialogue()
    assert "Nothing to explain" in d.turn(":why").text
    d.turn("prepare cereals")
    why = d.turn(":why").text
    for part in ("A: senses and action core", "B: the procedure", "C: grounding",
                 "D: where to look", "formula", "evidence:", "P(achieved_by(Task,"):
        assert part in why


def test_commands(_wn):
    d = _dialogue()
    assert "Workspace" in d.turn(":world").text
    r = d.turn(":world add mug cup on table")
    assert d.state.world.object("mug").type == "cup.n.01" and "Added mug" in r.text
    d.turn(":world remove mug")
    assert not d.state.world.has("mug")
    assert "no object" in d.turn(":world remove mug").text
    assert d.turn(":world load x.json").request.action == "load_world"
    assert d.turn(":quit").request.action == "quit"
    assert "Unknown command" in d.turn(":frobnicate").text
    assert ":why" in d.turn(":help").text
    assert "procedures" in d.turn(":kb").text
    assert d.turn(":undo").kind == "command"


def test_interrupted_turn_leaves_the_state(_wn, monkeypatch):
    d = _dialogue()
    d.turn("prepare breakfast")
    before = d.state

    def boom(*a, **k):
        raise KeyboardInterrupt

    monkeypatch.setattr("mlnplan.plans.annotate.annotate_sheet", boom)
    with pytest.raises(KeyboardInterrupt):
        d.turn("I want cereal and a fruit")
    assert d.state is before


def test_recording_collects_engine_calls(_wn):
    from mlnplan.plans import plan
    from mlnplan.plans.model import recording

    with recording() as outer:
        with recording() as inner:
            plan("Boil water.")
        plan("Boil water.")
    assert inner and len(outer) == 2 * len(inner)
    assert {q for e, _ in inner for q in e.queries} >= {"action_core", "achieved_by"}


def test_importing_the_dialogue_is_cheap():
    import subprocess
    import sys

    code = ("import sys, mlnplan, mlnplan.dialogue, mlnplan.dialogue.manager, mlnplan.cli.repl; "
            "print(sorted(m for m in ('prompt_toolkit', 'lark', 'nltk') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         cwd=ROOT, timeout=120)
    assert out.returncode == 0 and out.stdout.strip() == "[]", out.stderr


def test_a_new_users_first_lines(_wn):
    """Greetings, "help", "exit", a verb no action core fits, and what is not a thing get a
    reply that says what to do, and open no question that could not be learned from."""
    d = _dialogue()
    assert d.turn("hello").text.startswith("Hello.")
    assert ":why" in d.turn("help").text                     # the :help text
    r = d.turn("exit")
    assert r.request is None and ":quit" in r.text and "Ctrl-D" in r.text
    r = d.turn("thanks")
    assert r.kind == "not_understood" and "not a thing" in r.text
    r = d.turn("frolic")                                      # a verb, but no action core
    assert r.kind == "not_understood" and "action" in r.text
    assert d.state.pending is None


def test_undo_reopens_the_question_and_the_task_is_no_answer(_wn):
    d = _dialogue()
    d.turn("prepare breakfast")
    d.turn("I want cereal and a fruit")
    r = d.turn(":undo")
    assert "open again: What do you want for breakfast?" in r.text and d.state.pending
    r = d.turn("prepare breakfast")                            # the task, not an answer
    assert r.kind == "question" and d.state.learned == ()
    assert "I no longer wait" in d.turn(":undo").text and d.state.pending is None


def test_why_names_the_sheets_and_places(_wn):
    d = _dialogue()
    d.turn("prepare cereals")
    why = d.turn(":why").text
    assert "'Prepare cereals.'" in why.split("B: the procedure", 1)[1]
    grounding = why.split("C: grounding", 1)[1].split("D: where", 1)[0]
    assert "x0 = " in grounding and "milk.n.01" in grounding   # what x0, x1 ... stand for
    d.turn("where is the milk?")
    assert "p0 = " in d.turn(":why").text


def test_one_sentence_two_frames_is_one_step(_wn):
    from mlnplan.dialogue.manager import Dialogue

    d = Dialogue()                                          # make repl's workspace
    text = d.turn("prepare cereal").text
    [line] = [l for l in text.splitlines() if "Slice some fruits and add them." in l]
    assert "[Cutting:" in line and "[Adding:" in line


def test_world_calls_objects_by_their_ids_word(_wn):
    from mlnplan.dialogue.manager import Dialogue

    text = Dialogue().turn(":world").text
    assert "cereal: cereal [grain.n.02] (in cupboard)" in text   # not "grain"
    assert "counter: countertop [countertop.n.01]" in text        # the id is no lemma


def test_a_learned_step_whose_thing_is_not_in_view_is_planned_with_where_to_look(_wn):
    from mlnplan.dialogue.manager import Dialogue

    d = Dialogue()                                       # no bread in make repl's kitchen
    d.turn("prepare breakfast")
    r = d.turn("toast")
    assert r.kind == "learned" and r.plan.planned        # toast is made from bread ...
    assert "Put the bread into the toaster." in r.text
    assert "bread: not in view, look in: breadbasket" in r.text  # ... which is looked for


def test_a_learned_step_with_no_known_procedure_is_asked_about_then_the_task_planned(_wn):
    from mlnplan.dialogue.manager import Dialogue

    d = Dialogue()
    d.turn("prepare breakfast")
    r = d.turn("a steak")                                # no sheet says how to prepare a steak
    assert r.kind == "question" and r.learned is not None
    assert r.text.endswith("How do I prepare a steak?")
    assert d.state.pending.then == "prepare breakfast"
    r = d.turn("Put the steak into the pan.")
    assert r.kind == "learned" and r.plan.planned and d.state.pending is None
    assert "I would prepare breakfast like this." in r.text  # the outer task, planned again
    assert "1. Prepare a steak." in r.text and "2. Put the steak into the pan." in r.text
    assert [s.title for s in d.state.learned] == ["Prepare breakfast.", "Prepare a steak."]
    d.turn(":undo")
    assert d.state.pending.question == "How do I prepare a steak?"


def test_phrases_with_of_are_read_not_crashed_on(_wn):
    """"a cup of milk": "of" was a dropped terminal, so the phrase's preposition had no word
    and reading it raised IndexError (the REPL ended with a traceback)."""
    from mlnplan.dialogue.manager import Dialogue
    from mlnplan.dialogue.utterance import Want, read_utterance

    u = read_utterance("I want a cup of milk")
    assert isinstance(u, Want) and u.items[0].text == "a cup of milk"
    assert u.items[0].place.preposition == "of" and u.items[0].place.phrase.head == "milk"
    d = Dialogue()
    d.turn("prepare breakfast")
    r = d.turn("a bowl of cereal and a piece of fruit")
    assert r.kind == "learned" and r.plan.planned
    assert "Fill a bowl with cereal." in r.text
    assert d.turn("where is the bag of flour?").text


def test_never_mind_withdraws_the_open_question(_wn):
    from mlnplan.dialogue.manager import Dialogue

    d = Dialogue()
    assert "no open question" in d.turn("never mind").text
    d.turn("prepare breakfast")
    assert d.state.pending is not None
    r = d.turn("Never mind.")
    assert r.text.startswith("OK, I won't prepare breakfast") and d.state.pending is None
    assert d.state.learned == ()
    r = d.turn("clear the table")           # an instruction again, not an answer
    assert r.kind != "learned" and d.state.learned == ()
    assert "My question is open again" in d.turn(":undo").text  # a plan changes no state
    assert d.state.pending.question == "What do you want for breakfast?"


def test_a_question_it_cannot_read_is_not_learned_as_an_answer(_wn):
    from mlnplan.dialogue.manager import Dialogue

    d = Dialogue()
    d.turn("make a sandwich")
    assert d.state.pending is not None
    r = d.turn("is the milk in the fridge?")
    assert r.kind == "not_understood" and "still waiting for an answer" in r.text
    assert d.state.learned == () and d.state.pending is not None
    assert "look in:" in d.turn("where is the milk?").text   # questions it reads: answered
    assert d.state.pending is not None


def test_the_robot_says_the_task_back_in_its_own_words(_wn):
    # "please make me a sandwich" is asked about as "make you a sandwich" (not "How do I please
    # make me ..."), and learned under the title without the politeness
    d = _dialogue("plans/milkshake.json")
    r = d.turn("Please make me a sandwich.")
    assert r.kind == "question" and "How do I make you a sandwich?" in r.text
    assert "please" not in r.text.lower()
    r = d.turn("Put the bread on the plate. Put the cheese on the bread.")
    assert r.kind == "learned" and "I now know how to make you a sandwich" in r.text
    [sheet] = d.state.learned
    assert sheet.title == "Make me a sandwich."


def test_an_answer_in_one_line_is_split_into_the_steps_it_lists(_wn):
    # "boil water, put a tea bag in the cup and pour the water into the cup" was one step of
    # three frames, shown twice around the refinement of its first; each comma- or
    # "then"-separated instruction is now its own step ("and" keeps one step, as in the sheets)
    d = _dialogue("plans/milkshake.json")
    assert d.turn("make tea").kind == "question"
    r = d.turn("boil water, put a tea bag in the cup and pour the water into the cup")
    assert r.kind == "learned" and "(2 steps;" in r.text
    [sheet] = d.state.learned
    assert [s.sentence for s in sheet.steps] == [
        "boil water", "put a tea bag in the cup and pour the water into the cup"]
    assert [[f.core for f in s.frames] for s in sheet.steps] == [["Boiling"], ["Putting", "Pouring"]]
    d = _dialogue("plans/milkshake.json")
    d.turn("make a salad")
    d.turn("Add salt, pepper and oil.")                    # a list of things, not of steps
    [sheet] = d.state.learned
    assert [s.sentence for s in sheet.steps] == ["Add salt, pepper and oil."]
