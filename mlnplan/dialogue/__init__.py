"""Layer 5: the dialogue (``mlnplan repl``): a manager with no I/O, rendering, persistence.

* :mod:`.utterance` reads a turn (question, fact, want, command or instruction);
* :mod:`.manager` answers it from the plan system (:mod:`mlnplan.plans`) and keeps the state
  (workspace, knowledge base, what was learned, the pending question, undo);
* :mod:`.render` phrases the typed results as text;
* :mod:`.store` keeps what the dialogue learned in a sheet file, written atomically;
* :mod:`.console` is the loop: prompt_toolkit on a terminal, plain lines otherwise.

Importing this package imports neither nltk, lark nor prompt_toolkit.
"""

_EXPORTS = {
    "Dialogue": "mlnplan.dialogue.manager", "Reply": "mlnplan.dialogue.manager",
    "read_utterance": "mlnplan.dialogue.utterance",
    "KnowledgeStore": "mlnplan.dialogue.store", "default_store_path": "mlnplan.dialogue.store",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name):
    if name in _EXPORTS:
        import importlib

        return getattr(importlib.import_module(_EXPORTS[name]), name)
    raise AttributeError(f"module 'mlnplan.dialogue' has no attribute {name!r}")
