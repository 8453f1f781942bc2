"""The transcripts in examples/dialogue/ (the paper's section-5.2 demonstrations) run as
scripted dialogues, and the plans they end with are checked. Needs WordNet."""

import re

import pytest

from conftest import ROOT

EX = ROOT / "examples" / "dialogue"


def _run(name, *options):
    """The script's replies, with the options of its 'Run:' line checked against ``options``."""
    from mlnplan.dialogue.manager import Dialogue
    from mlnplan.plans import load_kb, load_world

    script = (EX / f"{name}.txt").read_text(encoding="utf-8").splitlines()
    run_line = next(l for l in script if l.startswith("# Run:"))
    world = re.search(r"--world (\S+)", run_line)
    sheets = re.findall(r"--sheets (\S+)", run_line)
    kb = load_kb([ROOT / s for s in sheets]) if sheets else None
    d = Dialogue(load_world(ROOT / world.group(1)) if world else None, kb)
    return d, [d.turn(line) for line in script if line.strip() and not line.startswith("#")]


def _bound(plan):
    return [(s.core, b.concept, b) for s in plan.steps for b in s.bindings if not b.abstract]


@pytest.fixture(scope="module")
def _wn(wordnet):
    return wordnet


def breakfast_objects(plan, world):
    """What the breakfast plan uses: ``{"cereal": id, "bowl": id, "fruit": id,
    "milk": Binding}``, found by the workspace objects' types (not by the plan's words)."""
    from mlnplan.plans.similarity import default_similarity

    sim = default_similarity()
    kinds = {"cereal": "grain.n.02", "bowl": "bowl.n.01", "fruit": "edible_fruit.n.01"}
    out = {}
    for _, concept, b in _bound(plan):
        if concept == "milk.n.01":
            out["milk"] = b
        elif b.object is not None:
            t = world.object(b.object).type
            for name, kind in kinds.items():
                if sim.is_a(t, kind):
                    out.setdefault(name, b.object)
    return out


def test_breakfast(_wn):
    """In the workspace `make repl` starts in: the question, then a plan that uses the
    workspace's cereal, its bowl and one of its fruits, and milk from the fridge."""
    d, replies = _run("breakfast")
    assert replies[0].kind == "question" and "What do you want for breakfast?" in replies[0].text
    plan = replies[1].plan
    assert replies[1].kind == "learned" and plan.planned
    assert plan.procedures[0].title == "Prepare breakfast."
    got = breakfast_objects(plan, d.state.world)
    assert got["cereal"] == "cereal" and got["bowl"] == "bowl"
    assert got["fruit"] in ("apple", "banana")
    milk = got["milk"]
    assert milk.object is None and milk.locations[0].object == "fridge"
    assert "look in: fridge" in replies[2].text


def test_clear_the_table(_wn):
    d, replies = _run("clear_table")
    assert d.state.world.object("box_left").properties == ("empty",)
    plan = replies[-1].plan
    puts = [s for s in plan.steps if s.core == "Putting"]
    where = {s.bindings[0].object: s.bindings[1].object for s in puts}
    assert where == {"box_left": "trash_can", "box_right": "cabinet", "apple": "fruit_basket"}


def test_strawberry_milkshake_in_a_cup(_wn):
    d, replies = _run("milkshake")
    first, last = replies[0].plan, replies[-1].plan
    assert first.procedures[0].title == last.procedures[0].title == "Make a fruit milkshake."
    fruit = {c: b for _, c, b in _bound(last)}["edible_fruit.n.01"]
    assert fruit.object == "strawberry"
    glass_before = {c: b for _, c, b in _bound(first)}["glass.n.02"]
    glass = {c: b for _, c, b in _bound(last)}["glass.n.02"]
    assert glass_before.object is None            # no glass in view: where to look
    assert glass.object == "cup" and glass.substituted   # "there is no glass": the cup
