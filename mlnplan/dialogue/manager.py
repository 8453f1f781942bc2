"""The dialogue manager: one turn in, one reply out, no I/O.

:class:`Dialogue` keeps the state of a conversation — the workspace, the knowledge base, the
sheets learned so far, the question the robot is waiting to have answered, and the states
before each change (for ``:undo``) — and answers each turn from the plan system:

* an instruction goes to :func:`mlnplan.plans.plan`; a task it has no procedure for yields the
  question to ask ("How do I ...?", or "What do you want for breakfast?" when the task's
  object is a meal, which the person composes);
* the answer to that question (instructions, or what the person wants) becomes a new sheet
  (:func:`mlnplan.plans.annotate_sheet`: frames from the plan model), joins the knowledge base,
  and the pending task is planned again;
* a fact changes the workspace (``World.with_properties`` / ``with_not_at`` / ``with_absent``
  / ``with_object``) or, for where things are kept, the knowledge base (a Storing sheet);
* a question is answered from the workspace, the knowledge base and :func:`~mlnplan.plans.locate`;
* commands (``:world``, ``:kb``, ``:why``, ``:undo``, ``:save``, ``:help``, ``:quit``).

What needs the file system (loading a workspace, saving) is returned as a :class:`Request` for
the front end (:mod:`.console`) to carry out; what was learned is in :attr:`State.learned`,
which the front end writes to the user's knowledge file (:mod:`.store`).

Example
-------
>>> d = Dialogue()                                                  # doctest: +SKIP
>>> d.turn("prepare breakfast").text                                # doctest: +SKIP
'What do you want for breakfast?'
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field, replace

from mlnplan.dialogue import render
from mlnplan.dialogue.resolve import place_sense, resolve, spoken, words_of_id
from mlnplan.dialogue.utterance import listing_text, read_utterance
from mlnplan.dialogue.utterance_types import (Command, Empty, Fact, Instruction, Question,
                                              Unreadable, Want)

#: How many earlier states ``:undo`` can return to.
UNDO_DEPTH = 100
#: A task whose object is a kind of this is answered with what the person wants, not steps.
MEAL = "meal.n.01"

COMMANDS = ("world", "kb", "why", "undo", "save", "help", "quit")
#: Lines said without the colon that mean a command: "help" is :help (not a task "help"),
#: "quit" and the like get how to leave (a piped script must not end by a word).
HELP_WORDS = frozenset({"help", "help me", "?", "help?", "what now?"})
LEAVE_WORDS = frozenset({"quit", "exit", "bye", "goodbye", "bye bye", "stop"})
#: Withdraw the robot's open question (the task is left undone, nothing is learned).
DISMISS_WORDS = frozenset({"never mind", "nevermind", "forget it", "cancel", "skip it",
                           "skip", "no matter"})
#: WordNet senses that tell a bare noun is about things (bring, make) or a greeting.
PHYSICAL = "physical_entity.n.01"
GREETING = "greeting.n.01"
HELP = """\
Tell me what to do ("clear the table", "make a strawberry milkshake"), tell me facts ("the box
on the left is empty", "the milk is not in the fridge", "there is no glass", "the jam is kept
in the fridge"), or ask ("where is the milk?", "what can you do?", "what do you see?",
"how do I make tea?"). When I ask how to do something, answer with the steps ("Boil water.
Put the tea bag into the cup.") or with what you want ("I want cereal and a fruit"), or say
"never mind" to drop the question.
Commands:
  :world                          show the workspace
  :world load FILE.json           use another workspace
  :world add NAME [TYPE] [on|in ID]   add an object (TYPE: a word or a synset, default NAME)
  :world remove ID                remove an object
  :kb [tasks|sheets|facts]        what I know (sheets: what I learned in dialogue)
  :why                            the formulas, evidence and probabilities behind my last answer
  :undo                           take back the last change (learned knowledge included)
  :save [FILE.json]               write what I learned now (and the workspace to FILE.json)
  :help                           this text
  :quit                           leave (Ctrl-D too); Ctrl-C cancels the current turn"""


@dataclass(frozen=True)
class Pending:
    """The robot's open question: the task it could not plan, and how to read the answer."""

    task: str          # the instruction as said ("prepare breakfast")
    question: str      # what was asked
    verb: str          # the instruction's verb as written ("prepare"), for "I want X"
    kind: str          # "how" (steps expected) or "want" (things expected)
    then: str | None = None  # the task this one is a step of, planned once it is learned


@dataclass(frozen=True)
class State:
    """Everything a turn can change; immutable, each change gives a new one."""

    world: object
    kb: object
    learned: tuple = ()
    pending: Pending | None = None
    previous: "State | None" = field(default=None, repr=False)
    depth: int = 0


@dataclass(frozen=True)
class Request:
    """Something for the front end to do: ``load_world`` (``path``), ``save`` (``path``
    optional: also write the workspace there), or ``quit``."""

    action: str
    path: str | None = None


@dataclass(frozen=True)
class Explanation:
    """What ``:why`` shows: the engine calls (``(Evidence, Run)`` pairs) behind an answer, and
    the knowledge base they were made with (to name its sheets and places)."""

    subject: str
    calls: tuple = ()
    kb: object = None
    symbols: tuple = ()   # (concept, object or None) of the plan's symbols x0, x1, ... in order


@dataclass(frozen=True)
class Reply:
    """The robot's answer to one turn.

    ``kind`` says what happened: ``plan``, ``question`` (the robot asks), ``learned``,
    ``fact``, ``answer``, ``command``, ``help`` or ``not_understood``; ``plan`` is the
    :class:`~mlnplan.plans.Plan` when there is one.
    """

    text: str
    kind: str
    plan: object = None
    request: Request | None = None
    learned: object = None


class Dialogue:
    """A conversation with the robot (see the module docstring).

    Parameters
    ----------
    world : mlnplan.plans.World, optional
        The workspace; default :func:`default_world` (the built-in kitchen with breakfast
        things in it).
    kb : mlnplan.plans.KnowledgeBase, optional
        Default: the bundled household knowledge (:func:`mlnplan.plans.default_kb`).
    learned : sequence of Sheet
        Sheets learned in earlier sessions (added to ``kb``).
    store : str
        Where learned knowledge is kept, for the replies that mention it.
    """

    def __init__(self, world=None, kb=None, *, learned=(), store: str = "(not saved)"):
        from mlnplan.plans.knowledge import default_kb
        from mlnplan.plans.similarity import default_similarity

        kb = kb if kb is not None else default_kb()
        learned = tuple(learned)
        self.sim = default_similarity()
        self.tx = self.sim.tx
        self.store = store
        self.state = State(world if world is not None else default_world(),
                           kb.with_sheets(learned), learned)
        self.last: Explanation | None = None

    # -- the entry points ------------------------------------------------------------------
    def turn(self, text: str) -> Reply:
        """Answer one line. Never raises for what a person types; the state changes only
        when the whole turn succeeded (an interrupted turn leaves it as it was)."""
        from mlnplan.errors import MLNError

        said = " ".join(str(text).lower().split()).rstrip(".!")
        if said in HELP_WORDS:
            u = Command("help")
        elif said.strip(" ,") in DISMISS_WORDS:
            pending = self.state.pending
            if pending is None:
                return Reply("I have no open question to drop. Tell me what to do, or :help.",
                             "help")
            self._commit(replace(self.state, pending=None))
            return Reply(f"OK, I won't {_lower(pending.then or pending.task)} for now "
                         "(:undo asks again).", "command")
        elif said in LEAVE_WORDS:
            return Reply("To leave, type :quit or press Ctrl-D (what I learned is kept in "
                         f"{self.store}).", "help")
        else:
            u = read_utterance(text)
        try:
            state, reply = self._dispatch(self.state, u)
        except MLNError as exc:
            state, reply = self.state, Reply(f"I could not do that: {exc}", "not_understood")
        self._commit(state)
        return reply

    def use_world(self, world) -> Reply:
        """Make ``world`` the workspace (after ``:world load``); undoable."""
        self._commit(replace(self.state, world=world))
        return Reply(render.world_text(world, self.tx), "command")

    def warm_up(self) -> None:
        """Load what the answers need, without changing the state (:meth:`warm_up_steps`)."""
        for _ in self.warm_up_steps():
            pass

    def warm_up_steps(self):
        """The warm-up in small pieces, a generator: WordNet's index and the grammars, the
        plan model, then the sheets' parses that role labelling counts when an answer is
        learned (one sheet a step; about 7 s in all on this machine, else paid by the first
        learned answer). The front end runs the steps between turns, one at a time."""
        from mlnplan.plans.planner import plan
        from mlnplan.plans.roles import _sheet_relations  # per sheet; role_relations' cache

        read_utterance("where is the cup?")
        yield
        plan("Put the cup on the table.", self.state.world, kb=self.state.kb, sim=self.sim)
        yield
        for sheet in self.state.kb.sheets:
            _sheet_relations(sheet, self.sim)
            yield

    def names(self) -> tuple[str, ...]:
        """Object ids of the workspace and the commands (for completion)."""
        return tuple(f":{c}" for c in COMMANDS) + tuple(o.id for o in self.state.world.objects)

    # -- state -----------------------------------------------------------------------------
    def _commit(self, state: State) -> None:
        if state is self.state:
            return
        if state is self.state.previous:  # :undo
            self.state = state
            return
        if state.previous is not self.state:  # a change: remember the state before it
            prev = self.state
            if prev.depth >= UNDO_DEPTH:
                prev = _trim(prev, UNDO_DEPTH - 1)
            state = replace(state, previous=prev, depth=prev.depth + 1)
        self.state = state

    def _undo(self, state: State):
        if state.previous is None:
            return state, Reply("Nothing to undo.", "command")
        prev = state.previous
        what = []
        if prev.learned != state.learned:
            what.append("what I learned")
        if prev.world != state.world:
            what.append("the workspace")
        text = f"Undone ({', '.join(what) or 'my question'})."
        if prev.pending is not None and prev.pending != state.pending:
            text += f" My question is open again: {prev.pending.question}"
        elif prev.pending is None and state.pending is not None:
            text += " I no longer wait for an answer."
        return prev, Reply(text, "command")

    # -- dispatch --------------------------------------------------------------------------
    def _dispatch(self, state: State, u):
        if isinstance(u, Empty):
            hint = (f" I am waiting for an answer: {state.pending.question}" if state.pending
                    else "")
            return state, Reply("Say something, or :help for what I understand." + hint, "help")
        if isinstance(u, Command):
            return self._command(state, u)
        if isinstance(u, Unreadable):
            return state, Reply(f"I can't read that: {u.reason}.", "not_understood")
        if isinstance(u, Question):
            return self._question(state, u)
        if isinstance(u, Fact):
            return self._fact(state, u)
        if isinstance(u, Want):
            text = listing_text(u)
            if text is not None and (state.pending is None or state.pending.kind == "how"):
                from mlnplan.language.instructions import parse_instruction
                from mlnplan.errors import MLNSyntaxError

                try:
                    parse_instruction(text)
                    return self._instruction(state, text)
                except MLNSyntaxError:
                    pass
            return self._want(state, u)
        return self._instruction(state, u.text)

    # -- instructions and learning ---------------------------------------------------------
    def _plan(self, state: State, text: str, subject: str | None = None):
        from mlnplan.plans.model import recording
        from mlnplan.plans.planner import plan

        with recording() as calls:
            p = plan(text, state.world, kb=state.kb, sim=self.sim)
        # the planner names the things to ground x0, x1, ... in the order the steps need
        # them (mlnplan.plans.planner._steps); :why checks the order against the marginals
        symbols = {}
        for s in p.steps:
            for b in s.bindings:
                if not b.abstract:
                    symbols.setdefault((b.concept, b.properties), b.object)
        named = [(c + (f"({','.join(props)})" if props else ""), o)
                 for (c, props), o in symbols.items()]
        self.last = Explanation(subject or text, tuple(calls), state.kb, tuple(named))
        return p

    def _instruction(self, state: State, text: str, *, answerable: bool = True):
        if state.pending is not None and answerable:
            if text.rstrip().endswith("?"):
                # a question I could not read is no answer of steps or things: learning it
                # would make "is the milk in the fridge?" a step of the task
                return state, Reply(f"I did not understand the question {text.strip()!r}. I am "
                                    f"still waiting for an answer: {state.pending.question} "
                                    "(or say 'never mind')", "not_understood")
            return self._learn(state, _steps_of(_sentences(text)))
        sentences = _sentences(text)
        if len(sentences) > 1:  # one after the other, as if said in turn
            replies = []
            for s in sentences:
                state, r = self._instruction(state, s, answerable=False)
                replies.append(r)
                if r.kind == "question":
                    break
            return state, Reply("\n".join(r.text for r in replies), replies[-1].kind,
                                plan=replies[-1].plan)
        p = self._plan(state, text)
        from mlnplan.plans.knowledge import STORING

        if p.task is not None and p.task.core == STORING and len(p.task.objects) >= 2:
            thing, place = p.task.objects[0][1], p.task.objects[-1][1]
            return self._remember_storage(state, text, thing, place)
        if p.planned:
            return state, Reply(f"I would {_lower(text)} like this.\n"
                                + render.plan_text(p, self.tx), "plan", plan=p)
        from mlnplan.plans.evidence import UNKNOWN_CORE

        if p.status == "unknown_task" and (p.task is None or p.task.core == UNKNOWN_CORE):
            # no action core fits the verb: a sheet for it could not be learned (its title
            # needs a frame), so asking "How do I ...?" would lead nowhere
            verb = p.task.verb.rsplit("-", 1)[0] if p.task and p.task.verb else text.split()[0]
            return state, Reply(
                f"I don't know {verb!r} as an action: none of my action cores fits it, so I "
                "could not learn it either. Ask 'what can you do?' for the tasks I know; for a "
                "new task with a verb I know ('make tea', 'prepare lunch') I ask how.",
                "not_understood", plan=p)
        if p.status == "unknown_task":
            pending = self._question_for(p, text)
            best = p.procedures[0] if p.procedures else None
            why = (f" (the closest procedure I know, {best.title!r}, has p={best.probability:.2f})"
                   if best and best.probability > 0.01 else "")
            return (replace(state, pending=pending),
                    Reply(f"I don't know how to {_lower(text)}{why}. {pending.question}",
                          "question", plan=p))
        note = p.notes[0] if p.notes else "no action I know"
        note = re.sub(r"^<string>:\d+:\d+: ", "", note)
        first = text.split()[0].strip(",.!?") if text.split() else ""
        if first and any(self.sim.is_a(s.name, GREETING) for s in self.tx.senses(first, pos="n")):
            return state, Reply("Hello. Tell me what to do ('prepare breakfast', 'clear the "
                                "table'), ask 'what can you do?', or type :help.", "help")
        return state, Reply(f"I did not understand {text!r} as an instruction ({note}). "
                            "Try e.g. 'clear the table', or :help.", "not_understood", plan=p)

    def _question_for(self, p, text: str) -> Pending:
        verb = p.task.verb.rsplit("-", 1)[0] if p.task and p.task.verb else text.split()[0]
        for word, sense, _ in (p.task.objects if p.task else ()):
            if self.sim.is_a(sense, MEAL):
                what = word.rsplit("-", 1)[0].replace("_", " ")
                return Pending(text, f"What do you want for {what}?", verb, "want")
        return Pending(text, p.question or f"How do I {_lower(text)}?", verb, "how")

    def _want(self, state: State, u: Want):
        unknown = [w for item in u.items for w in item.unknown]
        if unknown:
            return state, Reply(f"I don't know the word{'s' if len(unknown) > 1 else ''} "
                                + ", ".join(repr(w) for w in unknown) + "."
                                + (f" {state.pending.question}" if state.pending else ""),
                                "not_understood")
        if state.pending is None:
            items = " and ".join(i.text for i in u.items)
            hint = ("Tell me what to do ('prepare breakfast', 'clear the table'), ask 'what "
                    "can you do?', or type :help.")
            words = [w for i in u.items for w in (i.head,) + i.modifiers]
            senses = [s.name for w in words for s in self.tx.senses(w.replace(" ", "_"), pos="n")]
            if any(self.sim.is_a(s, GREETING) for s in senses):
                return state, Reply(f"Hello. {hint}", "help")
            heads = [s.name for i in u.items
                     for s in self.tx.senses(i.head.replace(" ", "_"), pos="n")]
            if heads and not any(self.sim.is_a(s, PHYSICAL) for s in heads):
                gloss = self.tx.sense(heads[0]).definition
                return state, Reply(f"{items!r} is not a thing I can bring or make (WordNet: "
                                    f"{gloss}). {hint}", "not_understood")
            return state, Reply(f"What should I do with {items}? Tell me as an instruction, "
                                f"e.g. 'bring {u.items[0].text}'.", "not_understood")
        verb = state.pending.verb[:1].upper() + state.pending.verb[1:]
        return self._learn(state, [f"{verb} {i.text}." for i in u.items])

    def _learn(self, state: State, sentences):
        from mlnplan.errors import SheetFormatError
        from mlnplan.plans.annotate import annotate_sheet

        pending = state.pending
        title = _title(pending.task)
        if [_title(s) for s in sentences] == [title]:  # the task again, not how to do it
            return state, Reply(f"That is what I am asking about. {pending.question} "
                                "(:undo withdraws my question.)", "question")
        try:
            sheet = annotate_sheet(title, sentences, kb=state.kb, sim=self.sim)
        except SheetFormatError as exc:
            why = str(exc).removeprefix("<string>: ")
            return state, Reply(f"I could not learn that: {why}", "not_understood")
        framed = [s for s in sheet.steps if s.frames]
        if not framed:
            return state, Reply("I found no action I know in that answer "
                                f"({' '.join(sentences)!r}). {pending.question} Tell me the "
                                "steps as instructions, e.g. 'Boil water. Add the tea bags.'",
                                "not_understood")
        skipped = [s.sentence for s in sheet.steps if not s.frames]
        sheet = replace(sheet, steps=tuple(framed))
        new = replace(state, kb=state.kb.with_sheet(sheet), learned=state.learned + (sheet,),
                      pending=None)
        head = (f"Thank you. I now know how to {_lower(pending.task)} "
                f"({len(framed)} step{'s' if len(framed) > 1 else ''}; :kb sheets shows what I "
                "learned, :undo takes it back).")
        if skipped:
            head += " I did not understand: " + "; ".join(repr(s) for s in skipped) + "."
        gap = self._unknown_step(new, sheet)
        if gap is not None:  # a step of the answer is itself a task I have no procedure for
            outer = pending.then or pending.task
            sub = replace(self._question_for(gap, _lower(gap.text)), then=outer)
            return (replace(new, pending=sub),
                    Reply(f"{head}\nTo {_lower(outer)} I need to {_lower(gap.text)}, and I "
                          f"don't know how. {sub.question}", "question", plan=gap, learned=sheet))
        task = pending.then or pending.task
        p = self._plan(new, task)
        if p.planned:
            body = f"I would {_lower(task)} like this.\n" + render.plan_text(p, self.tx)
        else:
            from mlnplan.plans.evidence import available, needed_concepts

            best = p.procedures[0] if p.procedures else None
            lacking = [c for c, _ in needed_concepts(sheet)
                       if not available(c, new.world, self.sim)]
            body = ("In this workspace I still would not use it"
                    + (f" ({best.title!r} has p={best.probability:.2f})" if best else "")
                    + (": I see no " + ", ".join(spoken(c, self.tx) for c in lacking)
                       + " here (:world add NAME, or 'there is NAME on the table')"
                       if lacking else "")
                    + "; :why shows the evidence.")
        return new, Reply(head + "\n" + body, "learned", plan=p, learned=sheet)

    def _unknown_step(self, state: State, sheet):
        """The plan of the first step of a just learned ``sheet`` that names a task with no
        known procedure ("Prepare a steak."), or ``None``. Only steps whose action core is
        not executable and that name a thing to act on count: "Serve." is a step the robot
        takes as it is."""
        from mlnplan.plans.evidence import ABSTRACT_ROLES, UNKNOWN_CORE
        from mlnplan.plans.planner import plan

        for step in sheet.steps:
            cores = [state.kb.cores.get(f.core) for f in step.frames]
            objects = [r for f in step.frames for r, _ in f.objects if r not in ABSTRACT_ROLES]
            if not objects or any(c is None or c.executable for c in cores):
                continue
            p = plan(step.sentence, state.world, kb=state.kb, sim=self.sim)
            if p.status == "unknown_task" and p.task is not None and p.task.core != UNKNOWN_CORE:
                return p
        return None

    def _remember_storage(self, state: State, text: str, thing: str, place: str):
        from mlnplan.plans.knowledge import PLACE_ROLE, STORED_ROLE, STORING
        from mlnplan.plans.sheets import Frame, RoleFiller, Sheet

        frame = Frame(STORING, ((STORED_ROLE, RoleFiller(thing)), (PLACE_ROLE, RoleFiller(place))))
        if any(s.frame == frame for s in state.kb.sheets):
            return state, Reply(f"I know that already: {spoken(thing, self.tx)} is kept in the "
                                f"{spoken(place, self.tx)}.", "fact")
        sheet = Sheet(_title(text), frame, (), "taught in dialogue")
        new = replace(state, kb=state.kb.with_sheet(sheet), learned=state.learned + (sheet,))
        return new, Reply(f"I will remember that {spoken(thing, self.tx)} [{thing}] is kept in "
                          f"the {spoken(place, self.tx)} [{place}].",
                          "learned", learned=sheet)

    # -- facts -----------------------------------------------------------------------------
    def _fact(self, state: State, f: Fact):
        from mlnplan.dialogue.facts import apply_fact

        return apply_fact(self, state, f)

    # -- questions -------------------------------------------------------------------------
    def _question(self, state: State, q: Question):
        w, tx = state.world, self.tx
        if q.kind == "why":
            return state, Reply(self.why(), "answer")
        if q.kind == "abilities":
            return state, Reply(render.kb_text(state.kb, state.learned, self.store, "tasks")
                                + "\nFor a task I don't know I ask how to do it (for a meal: "
                                "what you want), and I keep the answer. I also answer where "
                                "things are, and take facts about the workspace.", "answer")
        if q.kind == "see":
            return state, Reply(render.world_text(w, tx), "answer")
        if q.kind in ("how", "can"):
            return self._instruction(state, q.rest, answerable=False)
        ref = resolve(q.phrase, w, state.kb, self.sim)
        if ref.unknown:
            return state, Reply(_unknown(ref.unknown), "not_understood")
        name = q.phrase.text
        if q.kind == "see_thing":
            if ref.objects:
                return state, Reply(f"Yes: {', '.join(ref.objects)}.", "answer")
            return state, Reply(f"No, I don't see {name} here.", "answer")
        if q.kind == "what":
            sense = w.object(ref.objects[0]).type if ref.objects else ref.sense
            d = tx.sense(sense).definition
            lead = f"{ref.objects[0]} is a {spoken(sense, tx)}" if ref.objects else \
                f"{name[:1].upper() + name[1:]} is {spoken(sense, tx)}"
            return state, Reply(f"{lead} [{sense}]: {d}.", "answer")
        # where
        if ref.objects:
            parts = []
            for oid in ref.objects:
                o = w.object(oid)
                where = (f"on {o.on}" if o.on else f"in {o.inside}" if o.inside else "in view")
                parts.append(f"{oid} is {where}")
            return state, Reply("; ".join(parts) + ".", "answer")
        from mlnplan.plans.model import recording
        from mlnplan.plans.planner import locate

        with recording() as calls:
            dist = locate(ref.sense, w, kb=state.kb, sim=self.sim)
        self.last = Explanation(f"where is {name}", tuple(calls), state.kb)
        return state, Reply(render.location_text(ref.lemma.replace("_", " "), dist, tx),
                            "answer")

    def why(self) -> str:
        from mlnplan.plans.model import plan_model

        return render.why_text(self.last, plan_model())

    # -- commands --------------------------------------------------------------------------
    def _command(self, state: State, c: Command):
        from mlnplan.dialogue.commands import run_command

        return run_command(self, state, c)


#: The dialogue's default workspace, in ``kb/``.
DEFAULT_WORLD = "dialogue_kitchen.json"


def default_world():
    """The workspace ``mlnplan repl`` starts in: ``kb/dialogue_kitchen.json``.

    It is the built-in kitchen of ``mlnplan plan`` (``kb/kitchen.json``: furniture, appliances,
    a bowl and a cup) with what a person asking for breakfast expects in a kitchen: cereal in
    the cupboard, an apple and a banana in the fruit basket. Each object has the sense the
    knowledge base uses for its name (the sense ``:world add NAME`` gives it: cereal is
    ``grain.n.02``, the bowl ``bowl.n.01``), so the procedures that need these things find
    them; the milk is not in view (it is where the storage knowledge says to look).
    """
    from mlnplan.plans.world import load_world
    from mlnplan.resources import kb_path

    return load_world(kb_path(DEFAULT_WORLD))


def _trim(state: State, keep: int) -> State:
    """``state`` with at most ``keep`` earlier states behind it."""
    if keep <= 0 or state.previous is None:
        return replace(state, previous=None, depth=0)
    prev = _trim(state.previous, keep - 1)
    return replace(state, previous=prev, depth=prev.depth + 1)


def _lower(text: str) -> str:
    """A task as the robot says it back: "Please make me tea." -> "make you tea"."""
    from mlnplan.language.phrasing import as_heard

    return as_heard(text)


def _title(text: str) -> str:
    """An instruction as a sheet title: "please prepare breakfast" -> "Prepare breakfast."."""
    from mlnplan.language.phrasing import without_politeness

    body = without_politeness(text)
    return body[:1].upper() + body[1:] + "."


def _sentences(text: str) -> list[str]:
    return [s.strip() for s in re.split(r"(?<=[.;!?])\s+|;", text) if s.strip(" .;!?")]


_CLAUSE = re.compile(r",\s*(?:and\s+)?(?:then\s+)?|\s+then\s+", re.IGNORECASE)


def _steps_of(sentences) -> list[str]:
    """The steps of an answer: its sentences, and a sentence whose comma- or "then"-separated
    parts are each an instruction of their own ("boil water, put a tea bag in the cup, then
    pour the water into it") one step per part. Each part must have an action acting on
    something (an object or a prepositional role): a part without one keeps the sentence
    whole ("After 10 minutes, put a sieve on the bowl"; "Add salt, pepper and oil", where
    "pepper and oil" would parse as two bare verbs), and so does "and" ("Fill the kettle with
    water and start it" is one step, as the sheets have it)."""
    from mlnplan.errors import MLNError
    from mlnplan.language.instructions import parse_instruction

    out = []
    for sentence in sentences:
        parts = [p.strip(" ,") for p in _CLAUSE.split(sentence) if p.strip(" ,.")]
        if len(parts) > 1:
            try:
                if all(_acts_on_something(parse_instruction(p)) for p in parts):
                    out.extend(parts)
                    continue
            except MLNError:
                pass
        out.append(sentence)
    return out


def _acts_on_something(parsed) -> bool:
    return bool(parsed.actions) and all(a.objects or a.roles for a in parsed.actions)


def _unknown(words) -> str:
    return (f"I don't know the word{'s' if len(words) > 1 else ''} "
            + ", ".join(repr(w) for w in words) + " (WordNet has no such noun).")


__all__ = ["Dialogue", "Reply", "Request", "State", "Pending", "Explanation", "HELP",
           "COMMANDS", "default_world", "words_of_id"]
