"""The reward application normalises no probability itself (issue 10): no softmax, no
log-sum-exp of its own in ``mlnplan/rewards/`` (the engine's :mod:`mlnplan.inference.numeric`
and :func:`mlnplan.infer` are the only roads), checked on the source."""

import ast
from pathlib import Path

import pytest

import mlnplan.rewards

PACKAGE = Path(mlnplan.rewards.__file__).parent


def normalisations(source: str) -> list[str]:
    """Where ``source`` defines or writes a softmax / log-sum-exp: a function named so, a call
    of ``logaddexp``, or ``exp(x - ...)`` (the stable-softmax shape)."""
    out = []
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, (ast.FunctionDef, ast.Lambda)) and any(
                w in getattr(node, "name", "").lower() for w in ("logsumexp", "softmax", "normalis")):
            out.append(f"line {node.lineno}: def {node.name}")
        if isinstance(node, ast.Call):
            f = node.func
            name = f.attr if isinstance(f, ast.Attribute) else getattr(f, "id", "")
            if name in ("logaddexp", "logaddexp2"):
                out.append(f"line {node.lineno}: {name}")
            if name == "exp" and node.args and isinstance(node.args[0], ast.BinOp) \
                    and isinstance(node.args[0].op, ast.Sub):
                out.append(f"line {node.lineno}: exp(a - b)")
    return out


@pytest.mark.parametrize("source, found", [
    ("def _logsumexp(x):\n    m = x.max()\n    return m + np.log(np.exp(x - m).sum())\n", 2),
    ("p = np.exp(q - lse[:, None])\n", 1),
    ("z = np.logaddexp(a, b)\n", 1),
    ("from mlnplan.inference.numeric import softmax\np = softmax(q, axis=1)\n", 0),
])
def test_the_check_finds_each_form(source, found):
    assert len(normalisations(source)) == found


def test_the_reward_application_normalises_nothing_itself():
    found = {p.name: normalisations(p.read_text()) for p in sorted(PACKAGE.glob("*.py"))}
    assert {k: v for k, v in found.items() if v} == {}
