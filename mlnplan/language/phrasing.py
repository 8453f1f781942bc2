"""Rewording an instruction as the robot repeats it back ("please make me a sandwich" ->
"make you a sandwich"), for the question it asks when it lacks the procedure.

Example
-------
>>> as_heard("Please make me a sandwich.")
'make you a sandwich'
>>> as_heard("Could you bring us our coffee, please?")
'bring you your coffee'
"""

from __future__ import annotations

import re

__all__ = ["as_heard", "without_politeness"]

# Politeness around an imperative: leading "please", "could you (please)", "kindly", ...,
# trailing "please"; none of it is part of the task.
_LEADING = re.compile(r"^(?:(?:please|kindly|could you|can you|would you|will you)\b[\s,]*)+", re.I)
_TRAILING = re.compile(r"[\s,]+please$", re.I)
# The speaker's words, as the robot says them back to the speaker.
_SECOND_PERSON = {"i": "you", "me": "you", "my": "your", "mine": "yours", "myself": "yourself",
                  "we": "you", "us": "you", "our": "your", "ours": "yours", "ourselves": "yourselves"}
_PRONOUN = re.compile(r"\b(" + "|".join(_SECOND_PERSON) + r")\b", re.I)


def without_politeness(text: str) -> str:
    """``text`` without end punctuation and the politeness around the imperative."""
    body = " ".join(text.split()).rstrip(".!?").strip()
    body = _TRAILING.sub("", _LEADING.sub("", body)).strip(" ,")
    return body


def as_heard(text: str) -> str:
    """The instruction as the robot repeats it: politeness dropped, first person turned to
    second, lower-case first letter (it goes after "How do I ...")."""
    body = _PRONOUN.sub(lambda m: _SECOND_PERSON[m.group(1).lower()], without_politeness(text))
    return body[:1].lower() + body[1:]
