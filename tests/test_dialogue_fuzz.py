"""Bad input never crashes the dialogue: 1,000+ generated lines (gibberish, unknown words,
non-ASCII text, long lines, broken commands, templates filled with junk, answers that do not
parse), each answered with a non-empty reply, and the session goes on. Needs WordNet."""

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from conftest import ROOT

BATCH = 40
BATCHES = 26          # 1,040 lines

_junk = st.text(alphabet=st.characters(blacklist_categories=("Cs",)), max_size=60)
_word = st.text(alphabet="qxzjkvwbfy", min_size=3, max_size=9)       # no English word
_known = st.sampled_from(["milk", "cup", "fridge", "table", "box", "apple", "glass", "basket"])
_templates = st.sampled_from([
    "where is the {}?", "the {} is empty", "the {} is not in the {}", "there is no {}",
    "there is a {} on the {}", "I want {} and {}", "{} and {}", "what is a {}?",
    "the {} is kept in the {}", "is there a {}?", ":world add {} {}", ":world remove {}",
    ":kb {}", ":{}", "how do I {} the {}?", "{} the {}", "the {} on the {} is {}",
    "I want a {} of {}", "a {} of {} and a {}", "where is the {} of {}?", "the {} of {} is empty",
])


@st.composite
def _line(draw):
    kind = draw(st.integers(0, 9))
    if kind <= 3:
        return draw(_junk)
    if kind == 4:
        return draw(st.sampled_from(["", "   ", "\t", "?", "...", ":", "::", "#", "é" * 300,
                                     "x " * 5000, "牛奶在哪里？", "où est le lait ?",
                                     "the the the the", "is is is", "not", "I want",
                                     ":world load /nonexistent.json", ":undo", ":why"]))
    template = draw(_templates)
    fill = [draw(st.one_of(_word, _known, _junk.map(lambda s: s[:12])))
            for _ in range(template.count("{}"))]
    return template.format(*fill)


@pytest.fixture(scope="module")
def dialogue(wordnet):
    from mlnplan.dialogue.manager import Dialogue
    from mlnplan.plans import load_world

    return Dialogue(load_world(ROOT / "examples" / "dialogue" / "clear_table.json"))


@settings(max_examples=BATCHES, deadline=None, derandomize=True,
          suppress_health_check=list(HealthCheck))
@given(lines=st.lists(_line(), min_size=BATCH, max_size=BATCH))
def test_generated_lines_get_replies(dialogue, lines):
    for line in lines:
        reply = dialogue.turn(line)
        assert reply.text.strip() or reply.request is not None, repr(line)
        assert reply.kind in ("plan", "question", "learned", "fact", "answer", "command",
                              "help", "not_understood")
    # the session goes on: a sensible turn still gets its real answer
    assert "look in:" in dialogue.turn("where is the milk?").text or \
        dialogue.state.world.has("milk")


def test_a_pending_question_survives_bad_answers(wordnet):
    from mlnplan.dialogue.manager import Dialogue

    d = Dialogue()
    d.turn("prepare breakfast")
    for bad in ["", "qzx vvv", "牛奶", "x" * 10_000, "I want qzxv", ":kb", "where is the zzq?"]:
        r = d.turn(bad)
        assert r.text and d.state.pending is not None
    assert d.turn("I want cereal and a fruit").kind == "learned"
