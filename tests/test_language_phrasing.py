"""The robot's rewording of an instruction when it repeats it back (mlnplan.language.phrasing)."""

import doctest

import pytest

from mlnplan.language import phrasing
from mlnplan.language.phrasing import as_heard, without_politeness


@pytest.mark.parametrize("said, heard", [
    ("Please make me a sandwich.", "make you a sandwich"),
    ("make us some coffee, please", "make you some coffee"),
    ("Could you please bring me my cup?", "bring you your cup"),
    ("Can you set the table for us", "set the table for you"),
    ("Prepare breakfast.", "prepare breakfast"),
    ("Kindly   clear  the table!", "clear the table"),
    ("Put the mug in the dishwasher", "put the mug in the dishwasher"),   # "mug" keeps its "m"
    ("Fill my glass with what I like", "fill your glass with what you like"),
])
def test_as_heard(said, heard):
    assert as_heard(said) == heard


def test_politeness_only_is_stripped_from_the_title():
    assert without_politeness("Please make me a sandwich.") == "make me a sandwich"
    assert without_politeness("Pleased guests") == "Pleased guests"   # a word, not "please"
    assert without_politeness("") == ""


def test_doctests():
    assert doctest.testmod(phrasing).failed == 0
