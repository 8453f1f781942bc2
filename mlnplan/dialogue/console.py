"""The dialogue's loop: read a line, answer it, keep what was learned.

On a terminal the lines come from prompt_toolkit (history in the user's data folder, completion
of the commands and of the workspace's object names); otherwise plain lines are read from the
input, and each is echoed after ``you>`` so that ``mlnplan repl < script.txt`` prints a
transcript. Ctrl-C cancels the current turn (the state stays as it was before it), Ctrl-D (or
the end of the input, or ``:quit``) leaves. Whatever was learned is written to the knowledge
file (:class:`~mlnplan.dialogue.store.KnowledgeStore`) right after the turn that learned it; a
save that failed or was interrupted is tried again after the next turn and at the end.

The model and WordNet are loaded by a background thread while the first line is typed, so the
first answer does not pay for them; the thread works in small steps
(:meth:`~mlnplan.dialogue.manager.Dialogue.warm_up_steps`) under the same lock as the turns, so
a turn never runs beside it and waits at most for the step under way.
"""

from __future__ import annotations

import sys
import threading

PROMPT = "you> "
ROBOT = "robot: "


class Console:
    """One session: a :class:`~mlnplan.dialogue.manager.Dialogue` and its knowledge file."""

    def __init__(self, dialogue, store, *, out=None, err=None):
        self.dialogue = dialogue
        self.store = store
        self.out = out or sys.stdout
        self.err = err or sys.stderr
        self.saved = dialogue.state.learned
        self._lock = threading.Lock()      # a turn or one warm-up step at a time
        # set while a turn waits for the lock: a Lock is not fair, and the warm-up thread,
        # taking it again at once after each step, kept a piped first line waiting for the
        # whole warm-up (4.4 s)
        self._turn_waiting = threading.Event()
        self._stop = threading.Event()
        self._warm = threading.Thread(target=self._warm_up, daemon=True)
        self._warm_error: BaseException | None = None

    # -- plumbing --------------------------------------------------------------------------
    def _warm_up(self) -> None:
        steps, done = self.dialogue.warm_up_steps(), object()
        try:
            while not self._stop.is_set():
                while self._turn_waiting.is_set() and not self._stop.is_set():
                    self._stop.wait(0.01)
                with self._lock:
                    if next(steps, done) is done:
                        return
        except BaseException as exc:  # noqa: BLE001 - a turn that needs it meets it again
            self._warm_error = exc

    def say(self, text: str) -> None:
        if text:
            self.out.write(ROBOT + text.replace("\n", "\n       ") + "\n")
            self.out.flush()

    def _save(self) -> None:
        learned = self.dialogue.state.learned
        if learned == self.saved:
            return
        try:
            self.store.save(learned)
        except OSError as exc:
            self.say(f"(could not write {self.store.path}: {_reason(exc)}; I will try again)")
            return
        self.saved = learned

    def _request(self, reply) -> bool:
        """Carry out a reply's request; False to leave."""
        from mlnplan.errors import MLNError

        req = reply.request
        if req is None:
            return True
        if req.action == "quit":
            return False
        if req.action == "load_world":
            from mlnplan.plans.world import check_types, load_world

            try:
                world = load_world(req.path)
                check_types(world, self.dialogue.tx)
            except MLNError as exc:
                self.say(f"I could not load that workspace: {exc}")
                return True
            except OSError as exc:
                self.say(f"I could not load that workspace: {req.path}: {_reason(exc)}")
                return True
            self.say(self.dialogue.use_world(world).text)
        elif req.action == "save":
            self.saved = None  # force a write
            self._save()
            if self.saved is not None:
                self.say(f"Saved {len(self.saved)} learned sheets to {self.store.path}.")
            if req.path:
                import json

                from mlnplan.fileio import write_text_atomically

                try:
                    write_text_atomically(req.path, json.dumps(
                        self.dialogue.state.world.to_json(), indent=1) + "\n")
                    self.say(f"Saved the workspace to {req.path}.")
                except OSError as exc:
                    self.say(f"I could not write {req.path}: {_reason(exc)}")
        return True

    def handle(self, line: str) -> bool:
        """One turn; False when the session should end."""
        self._turn_waiting.set()
        try:
            with self._lock:
                self._turn_waiting.clear()
                reply = self.dialogue.turn(line)
        finally:
            self._turn_waiting.clear()
        self.say(reply.text)
        self._save()
        return self._request(reply)

    # -- the loops -------------------------------------------------------------------------
    def run(self, lines=None, *, interactive: bool = False) -> int:
        """Read turns until the end; returns the exit status (0)."""
        self._warm.start()
        try:
            if interactive:
                self._run_terminal()
            else:
                self._run_lines(lines if lines is not None else sys.stdin)
        finally:
            self._stop.set()
            if self._warm.is_alive():
                self._warm.join()
            self._save()
        return 0

    def _run_lines(self, lines) -> None:
        it = iter(lines)
        while True:
            try:
                line = next(it)
            except StopIteration:
                return
            except KeyboardInterrupt:
                self.say("(cancelled)")
                continue
            line = line.rstrip("\r\n")
            if line.lstrip().startswith("#"):  # a script's comment: shown, not said
                self.out.write(line + "\n")
                continue
            self.out.write(PROMPT + line + "\n")
            try:
                if not self.handle(line):
                    return
            except KeyboardInterrupt:
                self.say("(cancelled)")

    def _run_terminal(self) -> None:
        from prompt_toolkit import PromptSession
        from prompt_toolkit.completion import WordCompleter
        from prompt_toolkit.history import FileHistory, InMemoryHistory

        history = InMemoryHistory()
        try:
            folder = self.store.path.parent
            folder.mkdir(parents=True, exist_ok=True)
            history = FileHistory(str(folder / "repl_history"))
        except OSError:
            pass
        completer = WordCompleter(lambda: list(self.dialogue.names()), WORD=True)
        session = PromptSession(history=history, completer=completer,
                                complete_while_typing=False)
        self.say("Hello. Tell me what to do, tell me facts, or ask (:help; Ctrl-D leaves).")
        while True:
            try:
                line = session.prompt(PROMPT)
            except KeyboardInterrupt:
                continue
            except EOFError:
                self.say("Bye.")
                return
            try:
                if not self.handle(line):
                    return
            except KeyboardInterrupt:
                self.say("(cancelled)")


def _reason(exc: OSError) -> str:
    """What went wrong, without the temporary file's name an atomic write failed on."""
    return exc.strerror or str(exc)
