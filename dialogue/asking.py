"""What the dialogue asks when a phrase is not understood as it stands, and what a "yes" then does.

A part of `DialogueManager` (a mixin: the manager's state is its own): a
reading outside the grammar is read back and done only on "yes"; a near
miss is asked about ("Did you mean ...?"), and so is a spoken input heard
without confidence ("Did you say ...?"); two meanings are put to the
person; anything else is refused with suggestions of what could be said.
"""

from __future__ import annotations

from .language.intents import Intent, is_answer
from .language.understanding import Understood
from .turns import Said, Turn

__all__ = ["Asking"]


class Asking:
    """Read-backs, questions and suggestions, for `DialogueManager`."""

    def handle_heard(self, heard) -> Turn:
        """One spoken input (a `listening.Heard`): act, confirm or ask again, as its decision says."""
        if heard.decision == "apply":
            return self._input(Turn(heard.text, heard=heard.heard))
        self.turns += 1
        turn = Turn(heard.heard or "(nothing heard)")
        turn.heard = heard.heard
        self.observer.heard(turn.said)
        self._close_question()  # a new question, or none: what was asked before is dropped
        if heard.decision == "confirm":
            text = heard.text
            self._ask(f"Did you say '{text}'?", lambda t: self._act_on_text(text, t, Said(text, heard.heard)), turn)
        else:
            turn.replies.append("Sorry, I did not catch that. Could you say it again?")
        self.observer.replied(turn.replies)
        return turn

    def _not_understood(self, parsed: Understood, turn: Turn) -> None:
        words = Said(turn.said, turn.heard)
        if parsed.pending:  # a reading outside the grammar: read back, done only on "yes"
            pending = tuple(i for i in parsed.pending if not is_answer(i))  # "no, step 4": the corrected edit
            label = parsed.text if parsed.text and parsed.text != turn.said else None  # "Did you mean X?": X is the change
            self._ask(parsed.question or "Shall I?", lambda t: self._act_pending(pending, t, words, label), turn, pending)
        elif parsed.question and not parsed.text.strip() or (parsed.question and not parsed.suggestions and not parsed.corrections
                                                            and parsed.confidence == 0):
            turn.replies.append(parsed.question)  # two meanings ("reset"): the person says which
        elif parsed.question:
            suggestion = parsed.text
            self._ask(parsed.question, lambda t: self._act_on_text(suggestion, t, words), turn)
        elif parsed.problem:
            turn.replies.append(parsed.problem)
        else:
            tries = " or ".join(f"'{s}'" for s in parsed.suggestions[:3])
            turn.replies.append(f"Sorry, I did not understand that. You could say {tries}. Say 'help' for more.")

    def _act_pending(self, intents: tuple[Intent, ...], turn: Turn, said: Said, label: str | None = None) -> None:
        """Do what a confirmed read-back proposed; `said` is what the person said to get there."""
        turn.intents = list(intents)
        self._act(list(intents), turn, said, label)

    def _act_on_text(self, text: str, turn: Turn, words: Said) -> None:
        """Act on `text` (a reading confirmed by "yes"); `words` are what was said to get there."""
        parsed = self.understanding.parse(text, self.tree)
        turn.intents = parsed.intents
        self._act(parsed.intents, turn, words, text)
