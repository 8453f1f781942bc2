"""Action cores and their roles (``kb/actioncores.txt``): Putting has obj_to_be_put and location,
Filling has stuff and goal, and so on (PRAC's action-core definitions).

The file is blocks of ``key: value`` lines separated by blank lines::

    core: Putting
    roles: obj_to_be_put action_verb location
    plan: (perform (an action (type putting) ...))

``required:`` lists the roles a plan must bind; a core with a ``plan:`` (a CRAM plan template)
is directly executable, the others are achieved through instruction sheets.

Example
-------
>>> cores = parse_actioncores("core: Putting\\nroles: obj_to_be_put action_verb location\\n")
>>> cores["Putting"].roles
('obj_to_be_put', 'action_verb', 'location')
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from mlnplan.errors import SheetFormatError

_KEYS = ("core", "roles", "required", "plan")


@dataclass(frozen=True, slots=True)
class ActionCore:
    """One action core: its roles, the required ones, and a plan template if executable."""

    name: str
    roles: tuple[str, ...]
    required: tuple[str, ...] = ()
    plan: str | None = None

    @property
    def executable(self) -> bool:
        return self.plan is not None


def gerunds(lemma: str) -> frozenset[str]:
    """The -ing forms a one-word verb lemma can take ("flip" -> "flipping", "serve" ->
    "serving", "clear" -> "clearing"); none for a multiword lemma ("switch_off")."""
    lemma = lemma.lower()
    if not lemma.isalpha():
        return frozenset()
    out = {lemma + "ing", lemma + lemma[-1] + "ing"}
    if lemma.endswith("e") and not lemma.endswith("ee"):
        out.add(lemma[:-1] + "ing")
    return frozenset(out)


def cores_named(lemmas, cores) -> tuple[str, ...]:
    """The action cores (names in ``cores``) whose name is the -ing form of one of ``lemmas``
    (an instruction's verb, a verb sense's head word): the core definitions name their action
    ("flip": Flipping), which holds whether or not any sheet uses the core yet.

    Example
    -------
    >>> cores_named(("flip",), ("Putting", "Flipping"))
    ('Flipping',)
    """
    forms = {g for lemma in lemmas for g in gerunds(lemma)}
    return tuple(c for c in cores if c.lower() in forms)


def parse_actioncores(text: str, *, file: str | None = None) -> dict[str, ActionCore]:
    """Read action-core blocks; returns ``{name: ActionCore}`` in file order."""
    out: dict[str, ActionCore] = {}
    block: dict[str, tuple[str, int]] = {}

    def close():
        if not block:
            return
        if "core" not in block:
            n = min(line for _, line in block.values())
            raise SheetFormatError("an action-core block needs a 'core:' line", file=file, line=n)
        name, n = block["core"]
        if name in out:
            raise SheetFormatError(f"action core {name!r} defined twice", file=file, line=n)
        roles = tuple(block.get("roles", ("", n))[0].split())
        required = tuple(block.get("required", ("", n))[0].split())
        bad = [r for r in required if r not in roles]
        if bad:
            raise SheetFormatError(f"{name}: required roles {bad} are not among its roles",
                                   file=file, line=block["required"][1])
        plan = block["plan"][0] if "plan" in block else None
        out[name] = ActionCore(name, roles, required, plan)
        block.clear()

    for n, raw in enumerate(text.splitlines(), start=1):
        line = raw.strip()
        if line.startswith("#"):
            continue
        if not line:
            close()
            continue
        key, colon, value = line.partition(":")
        if not colon or key.strip() not in _KEYS:
            raise SheetFormatError("expected 'core:', 'roles:', 'required:' or 'plan:'",
                                   file=file, line=n, column=1, text=raw,
                                   expected=[k + ":" for k in _KEYS])
        key = key.strip()
        if key in block:
            raise SheetFormatError(f"'{key}:' twice in one block", file=file, line=n, text=raw)
        block[key] = (value.strip(), n)
    close()
    return out


def load_actioncores(path=None) -> dict[str, ActionCore]:
    """Read an action-core file (default: the bundled ``kb/actioncores.txt``)."""
    if path is None:
        from mlnplan.resources import kb_path

        path = kb_path("actioncores.txt")
    path = Path(path)
    return parse_actioncores(path.read_text(encoding="utf-8"), file=str(path))


def roles_of(cores: dict[str, ActionCore]) -> dict[str, tuple[str, ...]]:
    """``{core: roles}``, the form :func:`mlnplan.plans.sheets.parse_sheets` checks against."""
    return {name: c.roles for name, c in cores.items()}
