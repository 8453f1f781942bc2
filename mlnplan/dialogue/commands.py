"""The dialogue's ``:commands``: ``:world``, ``:kb``, ``:why``, ``:undo``, ``:save``, ``:help``,
``:quit``. Those that touch files (``:world load``, ``:save``) and ``:quit`` return a
:class:`~mlnplan.dialogue.manager.Request` for the front end."""

from __future__ import annotations

from dataclasses import replace

from mlnplan.dialogue import render


def _world(dialogue, state, args):
    from mlnplan.dialogue.manager import Reply, Request

    tx = dialogue.tx
    if not args:
        return state, Reply(render.world_text(state.world, tx), "command")
    sub, rest = args[0].lower(), list(args[1:])
    if sub == "load":
        if not rest:
            return state, Reply("Usage: :world load FILE.json", "help")
        return state, Reply("", "command", request=Request("load_world", " ".join(rest)))
    if sub == "remove":
        if len(rest) != 1:
            return state, Reply("Usage: :world remove ID (see :world for the ids)", "help")
        if not state.world.has(rest[0]):
            return state, Reply(f"There is no object {rest[0]!r} (known: "
                                f"{', '.join(o.id for o in state.world.objects) or 'none'}).",
                                "not_understood")
        new = state.world.without_object(rest[0])
        return replace(state, world=new), Reply(f"Removed {rest[0]}.", "command")
    if sub == "add":
        return _add(dialogue, state, rest)
    return state, Reply(f"Unknown :world command {sub!r}; use :world, :world load FILE, "
                        ":world add NAME [TYPE] [on|in ID], :world remove ID.", "help")


def _add(dialogue, state, rest):
    from mlnplan.dialogue.manager import Reply
    from mlnplan.errors import MLNError
    from mlnplan.plans.planner import resolve_thing
    from mlnplan.plans.world import WorldObject

    usage = "Usage: :world add NAME [TYPE] [on|in ID]   (e.g. :world add apple on table)"
    if not rest:
        return state, Reply(usage, "help")
    support = {}
    if len(rest) >= 3 and rest[-2].lower() in ("on", "in"):
        ref = rest[-1]
        if not state.world.has(ref):
            return state, Reply(f"There is no object {ref!r} to put it {rest[-2]}.",
                                "not_understood")
        support = {"on": ref} if rest[-2].lower() == "on" else {"inside": ref}
        rest = rest[:-2]
    if len(rest) > 2:
        return state, Reply(usage, "help")
    name = rest[0]
    kind = rest[1] if len(rest) == 2 else name
    try:
        sense = resolve_thing(kind, state.kb, dialogue.sim)
        obj = WorldObject(name, sense, **support)
        new = state.world.with_object(obj)
    except MLNError as exc:
        return state, Reply(f"I could not add {name!r}: {exc}", "not_understood")
    return replace(state, world=new), Reply(
        f"Added {name} [{sense}: {dialogue.tx.sense(sense).definition}].", "command")


def run_command(dialogue, state, c):
    """The new state and reply for the :class:`~mlnplan.dialogue.utterance_types.Command` ``c``."""
    from mlnplan.dialogue.manager import COMMANDS, HELP, Reply, Request

    name = c.name
    if name in ("q", "exit"):
        name = "quit"
    if name == "world":
        return _world(dialogue, state, c.args)
    if name == "kb":
        what = c.args[0].lower() if c.args else ""
        if what not in ("", "tasks", "sheets", "facts"):
            return state, Reply("Usage: :kb [tasks|sheets|facts]", "help")
        return state, Reply(render.kb_text(state.kb, state.learned, dialogue.store, what),
                            "command")
    if name == "why":
        return state, Reply(dialogue.why(), "command")
    if name == "undo":
        return dialogue._undo(state)
    if name == "save":
        return state, Reply("", "command",
                            request=Request("save", " ".join(c.args) if c.args else None))
    if name == "help":
        return state, Reply(HELP, "help")
    if name == "quit":
        return state, Reply("Bye.", "command", request=Request("quit"))
    return state, Reply(f"Unknown command ':{c.name}'. Commands: "
                        + ", ".join(f":{k}" for k in COMMANDS) + ".", "help")
