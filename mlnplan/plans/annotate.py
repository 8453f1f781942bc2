"""Turning plain sentences into a sheet: what the dialogue does with the answer to "How do I …?".

Each sentence is parsed; each of its actions gets its action core and the senses of its verb
and objects from part A of the plan model (:func:`mlnplan.plans.planner.infer_frame`), then
the role each object fills from part E (:func:`mlnplan.plans.roles.infer_roles`): both are
marginals of :func:`mlnplan.infer` on the ground plan model. An object the engine labels
``NoRole`` is left out of the frame.

Example
-------
>>> s = annotate_sheet("Make tea.", ["Boil water.", "Add the tea bags."])   # doctest: +SKIP
>>> [f.core for f in s.frames]                                               # doctest: +SKIP
['Boiling', 'Adding']
"""

from __future__ import annotations

from mlnplan.plans.sheets import Frame, RoleFiller, Sheet, Step


def frame_of(task, roles, kb) -> Frame:
    """The frame of an action from its part-A ``task`` frame and part-E ``roles``."""
    core = kb.cores.get(task.core)
    out: list[tuple[str, RoleFiller]] = []
    if task.verb_sense and core is not None and "action_verb" in core.roles:
        out.append(("action_verb", RoleFiller(task.verb_sense)))
    if core is None:
        return Frame(task.core, tuple(out))
    labelled = {roles[c][0]: s for c, s, _ in task.objects if c in roles}
    out.extend((r, RoleFiller(labelled[r])) for r in core.roles if r in labelled)
    return Frame(task.core, tuple(out))


def annotate_sentence(sentence: str, session) -> tuple[Frame, ...]:
    from mlnplan.errors import MLNSyntaxError
    from mlnplan.language.instructions import parse_instruction
    from mlnplan.plans.evidence import UNKNOWN_CORE
    from mlnplan.plans.planner import infer_frame
    from mlnplan.plans.roles import infer_roles

    try:
        parsed = parse_instruction(sentence)
    except MLNSyntaxError:
        return ()
    out = []
    for action in parsed.actions:
        task = infer_frame(session, parsed, action)
        if task.core != UNKNOWN_CORE:
            senses = {c: s for c, s, _ in task.objects}
            roles = infer_roles(session, task.core, parsed, action, senses)
            out.append(frame_of(task, roles, session.kb))
    return tuple(out)


def annotate_sheet(title: str, sentences, *, kb=None, sim=None, mln=None,
                   source: str = "taught in dialogue") -> Sheet:
    """A :class:`Sheet` for ``title`` with one step per sentence, frames inferred by the model.

    Raises
    ------
    SheetFormatError
        When the title has no action the model recognises.
    """
    from mlnplan.errors import SheetFormatError
    from mlnplan.plans.planner import _defaults, _Session

    world, kb, sim, mln = _defaults(None, kb, sim, mln)
    session = _Session(kb, world, sim, mln)
    head = annotate_sentence(title, session)
    if not head:
        raise SheetFormatError(f"no known action in the title {title!r}")
    steps = []
    for s in sentences:
        s = " ".join(str(s).split())
        if s:
            steps.append(Step(s, annotate_sentence(s, session)))
    return Sheet(" ".join(title.split()), head[0], tuple(steps), source)
