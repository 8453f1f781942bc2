"""The instruction-sheet format: reading, writing back, errors with positions, atomic appends."""

import os

import pytest

from conftest import ROOT

from mlnplan.errors import SheetFormatError
from mlnplan.plans.actioncores import load_actioncores, parse_actioncores, roles_of
from mlnplan.plans.knowledge import load_kb
from mlnplan.plans.sheets import (Frame, RoleFiller, Sheet, Step, append_sheet, format_sheets,
                                  load_sheets, parse_frame, parse_sheet_file, parse_sheets,
                                  write_sheets)

CORPUS = ROOT / "corpora" / "howtos"
ROLES = roles_of(load_actioncores())

TEXT = """# my sheets
sheet: Clear the table.
frame: Clearing action_verb=unclutter.v.01 obj_to_be_cleared=table.n.02
  step: Put the full carton into the cabinet.
    frame: Putting obj_to_be_put=carton.n.02(full) location=cabinet.n.01
  step: Fill the kettle with water and start it.
    frame: Filling stuff=water.n.06 goal=kettle.n.01
    frame: Starting obj_to_be_started=kettle.n.01

sheet: Keep cheese in the fridge.
source: corl18
frame: Storing obj_to_be_stored=cheese.n.01 location=electric_refrigerator.n.01
"""


def test_parse_structure():
    clear, keep = parse_sheets(TEXT, roles_of=ROLES)
    assert clear.title == "Clear the table."
    assert clear.frame.core == "Clearing"
    assert [len(s.frames) for s in clear.steps] == [1, 2]
    assert clear.steps[0].frames[0].role("obj_to_be_put") == RoleFiller("carton.n.02", ("full",))
    assert clear.steps[1].frames[1].core == "Starting"
    assert keep.is_fact and keep.source == "corl18"


def test_round_trip_keeps_everything():
    f = parse_sheet_file(TEXT)
    again = parse_sheet_file(format_sheets(f.sheets, header=f.header))
    assert again == f
    assert format_sheets(again.sheets, header=again.header) == format_sheets(f.sheets, header=f.header)


def test_shipped_corpus_is_canonical_and_complete():
    for path in sorted(CORPUS.glob("*.sheets")):
        text = path.read_text(encoding="utf-8")
        f = parse_sheet_file(text, file=str(path), roles_of=ROLES)
        assert format_sheets(f.sheets, header=f.header) == text, path
    corl = load_sheets(CORPUS / "corl18.sheets", roles_of=ROLES)
    # the CoRL 2018 knowledge base: 37 sheets, 137 step frames
    assert len(corl) == 37
    assert sum(len(s.frames) for s in corl) == 137
    assert (CORPUS / "LICENSE").read_text().startswith("Copyright (c) 2015, Daniel Nyga")


@pytest.mark.parametrize("text, line, message", [
    ("frame: Putting obj_to_be_put=pot.n.01\n", 1, "before the first 'sheet:'"),
    ("sheet: A.\nframe: Putting obj_to_be_put=pot\n", 2, "not a WordNet synset name"),
    ("sheet: A.\nframe: Puting obj_to_be_put=pot.n.01\n", 2, "unknown action core 'Puting'"),
    ("sheet: A.\nframe: Putting stuff=pot.n.01\n", 2, "Putting has no role 'stuff'"),
    ("sheet: A.\nstep: Do it.\n", 2, "before the sheet's own frame"),
    ("sheet: A.\n", 1, "has no frame"),
    ("sheet: A.\nframe: Putting\nwhat: ever\n", 3, "expected a line starting with"),
    ("sheet: A.\nframe: Putting location=a.n.01 location=b.n.01\n", 2, "given twice"),
])
def test_errors_say_where(text, line, message):
    with pytest.raises(SheetFormatError) as info:
        parse_sheets(text, file="my.sheets", roles_of=ROLES)
    assert info.value.line == line
    assert message in str(info.value)
    assert str(info.value).startswith(f"my.sheets:{line}")


def test_frame_column_points_at_the_bad_pair():
    with pytest.raises(SheetFormatError) as info:
        parse_frame("Putting obj_to_be_put=pot.n.01 location", roles_of=ROLES)
    assert info.value.column == len("Putting obj_to_be_put=pot.n.01 ") + 1


def test_append_is_atomic(tmp_path, monkeypatch):
    path = tmp_path / "user.sheets"
    first = Sheet("Make tea.", Frame("Cooking", (("obj_to_be_cooked", RoleFiller("tea.n.01")),)),
                  (Step("Boil water.", (Frame("Boiling", (("theme", RoleFiller("water.n.06")),)),)),))
    append_sheet(path, first, header="learned in dialogue")
    second = Sheet("Keep tea in a cabinet.", Frame("Storing", (
        ("obj_to_be_stored", RoleFiller("tea.n.01")), ("location", RoleFiller("cabinet.n.01")))))
    assert append_sheet(path, second) == (first, second)
    before = path.read_bytes()

    def boom(src, dst):
        raise OSError("disk full")

    monkeypatch.setattr(os, "replace", boom)
    with pytest.raises(OSError):
        append_sheet(path, first)
    assert path.read_bytes() == before                      # the old file is whole
    assert [p.name for p in tmp_path.iterdir()] == ["user.sheets"]   # no temporary left
    monkeypatch.undo()
    assert load_sheets(path) == (first, second)
    assert path.read_text().startswith("# learned in dialogue")


def test_write_refuses_what_it_could_not_read(tmp_path):
    bad = Sheet("two\nlines", Frame("Cooking"))
    with pytest.raises(SheetFormatError):
        write_sheets(tmp_path / "x.sheets", [bad])
    assert not (tmp_path / "x.sheets").exists()


def test_actioncores_file():
    cores = load_actioncores()
    assert len(cores) == 44
    assert cores["Putting"].executable and not cores["Cooking"].executable
    assert set(cores["Filling"].roles) == {"stuff", "goal", "action_verb"}
    with pytest.raises(SheetFormatError, match="required roles"):
        parse_actioncores("core: X\nroles: a\nrequired: b\n")


def test_cores_named_by_a_verb():
    from mlnplan.plans.actioncores import cores_named, gerunds

    cores = load_actioncores()
    assert "flipping" in gerunds("flip") and "clearing" in gerunds("clear")
    assert "serving" in gerunds("serve") and "putting" in gerunds("put")
    assert gerunds("switch_off") == frozenset()
    assert cores_named(("flip",), cores) == ("Flipping",)
    assert cores_named(("clear", "unclutter"), cores) == ("Clearing",)
    assert cores_named(("switch_off",), cores) == ()
    assert cores_named(("make",), cores) == ()


def test_knowledge_base_views_and_additions():
    kb = load_kb()
    assert ("cheese.n.01", "electric_refrigerator.n.01") in kb.storage
    assert "Boil water." in kb.tasks()
    assert {s.title for s in kb.sheets_for("Boiling")} == {"Boil pasta.", "Boil water.", "Boil eggs."}
    assert "put.v.01" in kb.verb_senses["Putting"]
    new = Sheet("Keep the ketchup in the fridge.", Frame("Storing", (
        ("obj_to_be_stored", RoleFiller("catsup.n.01")),
        ("location", RoleFiller("electric_refrigerator.n.01")))))
    kb2 = kb.with_sheet(new)
    assert ("catsup.n.01", "electric_refrigerator.n.01") in kb2.storage
    assert ("catsup.n.01", "electric_refrigerator.n.01") not in kb.storage
    assert len(kb2.without([len(kb2.sheets) - 1]).sheets) == len(kb.sheets)
