"""Cleanup World: state lines, dynamics, propositional functions, rendering."""

from __future__ import annotations

import json
import random

import pytest

from mlnplan.errors import DataError
from mlnplan.logic import GroundAtom
from mlnplan.rewards.planner import ReachableGraph
from mlnplan.rewards.render import render_png, text_map
from mlnplan.rewards.world import (
    OLD_COLOURS, Agent, Batch, Block, Door, Room, State, atom_truth, computable, format_state, parse_state,
    replay, state_atoms, step, true_atoms,
)
from mlnplan.errors import UndeclaredPredicateError
from mlnplan.rewards.kb import load_task_model, state_predicates

PREDICATES = state_predicates(load_task_model("cleanup.mln"))

# Two rooms side by side sharing the wall x = 4, a door in it at (4, 2).
TWO_ROOMS = "room,3,0,4,4,0 room,0,4,4,8,0 door,4,2,4,2"
AMT_LAYOUT = ("room,1,0,10,6,4 room,3,6,10,10,4 room,0,0,4,10,0 door,3,4,3,3 door,8,4,8,3 "
              "door,5,6,6,6")


def s(objs: str) -> State:
    return parse_state(f"{TWO_ROOMS} {objs}")


# -- state lines ----------------------------------------------------------------------------

def test_parse_fields_and_names():
    st = parse_state("room,1,0,10,6,4 door,3,4,3,3 block,4,2,5,6 agent,8,6")
    assert st.rooms == (Room(colour="green", left=0, top=10, right=6, bottom=4),)
    assert st.doors == (Door(left=3, top=4, right=3, bottom=3),)
    assert st.blocks == (Block(colour="yellow", shape="backpack", x=5, y=6),)
    assert st.agent == Agent(8, 6)
    assert st.objects() == {"agent": ("agent0",), "block": ("block0",), "room": ("room0",),
                            "door": ("door0",)}


def test_old_colour_list_and_round_trip():
    line = "room,5,0,10,6,4 room,10,6,10,10,4 room,1,0,4,10,0 block,12,0,2,2 agent,8,6"
    old = parse_state(line, colours="old")
    assert [r.colour for r in old.rooms] == ["green", "red", "blue"]
    assert old.blocks[0].colour == "yellow" and old.blocks[0].shape == "chair"
    assert format_state(old, colours="old") == line
    # the same state in the new list, as the AMT cache writes it
    assert format_state(old) == "room,1,0,10,6,4 room,3,6,10,10,4 room,0,0,4,10,0 block,4,0,2,2 agent,8,6"
    assert len(OLD_COLOURS) == 13


def test_colour_outside_the_new_list_cannot_be_written():
    st = parse_state("room,8,0,4,4,0 agent,2,2", colours="old")   # orange
    with pytest.raises(DataError, match="orange"):
        format_state(st)


@pytest.mark.parametrize("line, message", [
    ("room,1,0,4,4,0", "exactly one agent"),
    ("room,9,0,4,4,0 agent,1,1", "colour index 9"),
    ("room,1,0,4,4 agent,1,1", "needs 5 fields"),
    ("robot,1,1", "unknown object class"),
    ("agent,1,1 room,1,0,4,4,0", "out of order"),
    ("room,1,0,x,4,0 agent,1,1", "non-integer"),
    ("block,1,7,2,2 agent,1,1", "shape index 7"),
])
def test_bad_state_lines(line, message):
    with pytest.raises(DataError, match=message):
        parse_state(line)


def test_unknown_colour_list():
    with pytest.raises(ValueError):
        parse_state("agent,1,1", colours="newest")


# -- dynamics -------------------------------------------------------------------------------

def test_free_move_and_wall():
    st = s("agent,1,1")
    assert step(st, "north").agent == Agent(1, 2)
    assert step(st, "west") == st                      # x = 0 is a wall
    assert step(st, "south") == st                     # y = 0 is a wall


def test_door_passes_and_the_next_rooms_walls_apply():
    st = s("agent,3,2")
    st = step(st, "east")
    assert st.agent == Agent(4, 2)                     # in the door
    st = step(st, "east")
    assert st.agent == Agent(5, 2)
    assert step(s("agent,3,3"), "east").agent == Agent(3, 3)   # wall next to the door


def test_push_moves_block_and_agent():
    st = step(s("block,4,0,2,2 agent,1,2"), "east")
    assert st.agent == Agent(2, 2) and (st.blocks[0].x, st.blocks[0].y) == (3, 2)


def test_push_into_wall_or_block_moves_nothing():
    st = s("block,4,0,3,3 agent,2,3")
    assert step(st, "east") == st                      # (4, 3) is a wall
    st = s("block,4,0,2,2 block,3,0,3,2 agent,1,2")
    assert step(st, "east") == st                      # block behind block


def test_push_through_a_door_uses_the_agents_room():
    # Block in the door, agent west of it: the block's next cell (5, 2) is inside room1, not a
    # wall of room0 (the agent's room), so the push succeeds.
    st = step(s("block,4,0,4,2 agent,3,2"), "east")
    assert st.agent == Agent(4, 2) and st.blocks[0].x == 5
    # Agent on the shared wall/door cell belongs to the FIRST room containing it (room0): a block
    # at (5, 2) pushed east goes to (6, 2), not a wall of room0 -> allowed.
    st = step(s("block,4,0,5,2 agent,4,2"), "east")
    assert st.blocks[0].x == 6


def test_unknown_action():
    with pytest.raises(ValueError, match="unknown action"):
        step(s("agent,1,1"), "up")


def test_graph_moves_equal_step():
    """The planner's coordinate-tuple dynamics agree with world.step on random states."""
    rng = random.Random(3)
    layout = s("block,4,0,2,2 block,1,2,6,3 agent,1,1")
    g = ReachableGraph(layout)
    g.index(layout)
    _, succ = g.arrays()
    assert len(g) > 100
    for i in rng.sample(range(len(g)), 60):
        st = g.state(i)
        for k, a in enumerate(("north", "south", "east", "west")):
            assert g.state(succ[i, k]) == step(st, a)


# -- propositional functions ----------------------------------------------------------------

def test_true_atoms_interior_border_and_doors():
    st = s("block,3,1,4,2 agent,2,2")
    atoms = {str(a) for a in true_atoms(st, PREDICATES)}
    assert "agentInRoom(agent0,room0)" in atoms
    assert not any(a.startswith("blockInRoom") for a in atoms)      # the door cell is a border
    assert "blockInDoor(block0,door0)" in atoms
    assert {"roomIsRed(room0)", "roomIsBlue(room1)", "blockIsRed(block0)", "shapeBag(block0)"} <= atoms
    assert "agentInDoor(agent0,door0)" not in atoms


def test_state_atoms_is_closed_world():
    st = s("block,3,1,6,2 agent,2,2")
    db = state_atoms(st, PREDICATES)
    values = db.as_dict()
    assert set(values.values()) == {0.0, 1.0}
    n_expected = sum(
        len(st.objects()[p.types[0]]) * (len(st.objects()[p.types[1]]) if p.arity > 1 else 1)
        for p in PREDICATES)
    assert len(db) == n_expected
    assert values[GroundAtom("blockInRoom", ("block0", "room1"))] == 1.0
    assert values[GroundAtom("blockInRoom", ("block0", "room0"))] == 0.0
    assert dict(db.domains)["room"] == ("room0", "room1")


def test_truth_is_defined_once_for_the_declared_predicates_only():
    """Every state predicate the knowledge base declares has a truth in the world, with the
    declared arity; a name the world does not define is refused, naming what it defines."""
    st = s("block,3,1,6,2 agent,2,2")
    batch = Batch.of(st)
    objects = st.objects()
    for p in PREDICATES:
        assert computable(p.name)
        args = tuple(objects[t][0] for t in p.types)
        assert atom_truth(p.name, args, batch).shape == (1,)
    assert [p.name for p in PREDICATES if p.name.startswith("agentIn")] == ["agentInRoom", "agentInDoor"]
    with pytest.raises(UndeclaredPredicateError, match="defines no truth for 'near'.*agentInRoom"):
        atom_truth("near", ("agent0", "room0"), batch)
    assert not computable("near")


# -- rendering ------------------------------------------------------------------------------

def test_text_map():
    lines = text_map(s("block,4,0,6,3 agent,2,2")).splitlines()
    assert len(lines) == 5 and lines[0] == "#########"
    assert lines[2] == "#rAr" + "D" + "bbb#"
    assert lines[1] == "#rrr#bBb#"


def test_png(tmp_path):
    pytest.importorskip("matplotlib")
    out = render_png(s("block,4,0,6,3 agent,2,2"), tmp_path / "s.png", title="two rooms")
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


# -- the data set ---------------------------------------------------------------------------

IMPOSSIBLE = {"agentToLeft_13.txt", "block1ToBottom_3.txt", "block1ToBottom_4.txt",
              "block1ToBottom_8.txt", "block1ToBottom_14.txt", "block1ToBottom_17.txt"}


def _instances(folder):
    for f in sorted(folder.glob("*.txt")):
        lines = f.read_text().splitlines()
        yield f.name, lines[1].split(","), [l for l in lines[2:] if l.strip()]


@pytest.mark.parametrize("folder, colours", [
    ("allTurkTrain", "old"), ("allTurkTrainLimitedCommand", "old"), ("jerryNormalNoNoise", "new"),
])
def test_every_demonstration_replays(shared_data, folder, colours):
    root = shared_data / "commandsToTasks" / folder
    failing = set()
    n = 0
    for name, actions, lines in _instances(root):
        states = [parse_state(l, colours=colours) for l in lines]
        assert [format_state(x, colours=colours) for x in states] == [l.strip() for l in lines]
        if replay(states[0], actions) != states:
            failing.add(name)
        n += 1
    assert n in (240, 153)
    assert failing == (IMPOSSIBLE if folder == "jerryNormalNoNoise" else set())


def test_text_map_matches_the_novel_environment_maps(shared_data):
    data = json.loads((shared_data / "commandsToTasks" / "novel_environments.json").read_text())
    assert len(data["tests"]) == 18
    for t in data["tests"]:
        expected = "\n".join(l.rstrip() for l in t["derived"]["ascii_map"])
        assert text_map(parse_state(t["state"])) == expected, t["name"]


def test_amt_layout_walls():
    st = parse_state(AMT_LAYOUT + " agent,8,6")
    # door1 is the column x = 8 at y = 3..4 between the red (top right) and blue (bottom) rooms
    assert step(step(st, "south"), "south").agent == Agent(8, 4)
    assert st.is_wall(1, 7, 4) and not st.is_wall(1, 8, 4)


@pytest.mark.parametrize("module", ["world", "kb", "grounding", "evaluate", "planner", "behaviour", "tasks",
                                    "hypotheses", "irl", "render", "partial_vi", "mentions", "features"])
def test_docstring_examples(module):
    import doctest
    import importlib

    mod = importlib.import_module(f"mlnplan.rewards.{module}")
    result = doctest.testmod(mod, optionflags=doctest.NORMALIZE_WHITESPACE)
    assert result.attempted > 0 and result.failed == 0


def test_large_state_space_is_explored_quickly():
    """Two blocks in a 16 x 12 layout: about 0.7 million reachable states."""
    import time

    from mlnplan.rewards.planner import clear_cache, plan

    st = parse_state("room,0,8,6,15,0 room,3,0,6,8,0 room,1,8,11,15,6 door,8,2,8,2 door,10,6,10,6 "
                     "block,4,0,12,4 block,3,1,2,2 agent,4,3")
    t0 = time.process_time()
    actions = plan(st, "blockInRoom(block1, room2)")
    assert time.process_time() - t0 < 20
    final = replay(st, actions)[-1]
    assert st.rooms[2].contains(final.blocks[1].x, final.blocks[1].y, border=False)
    clear_cache()
