"""The everyday ways of saying session commands: run, undo, show, save, reset the scene, yes, no.

Each command is a list of phrases; a clause that holds one is that command,
and what is left of the clause ("take away the box and *try again*") is read
as an edit. Phrases are matched on whole words, longest first.
"""

from __future__ import annotations

from .phrasebook import (ALONE_AGAIN, ASKING, CHANGES, KEYWORDS, LOAD, NAME_LEADS, NEW, NO, PHRASES, SAVE, TAKE_BACK,
                         YES)
from .words import find_phrase, number_at

__all__ = ["SessionPhrases"]


def _phrases(texts: list[str]) -> list[tuple[str, ...]]:
    return sorted((tuple(t.split()) for t in texts), key=len, reverse=True)


class SessionPhrases:
    def __init__(self) -> None:
        self._commands = [(name, _phrases(texts)) for name, texts in PHRASES.items()]
        self._save, self._load, self._new = _phrases(SAVE), _phrases(LOAD), _phrases(NEW)
        self._yes, self._no = _phrases(YES), _phrases(NO)

    def vocabulary(self) -> set[str]:
        words: set[str] = set()
        for texts in (*PHRASES.values(), SAVE, LOAD, NEW, YES, NO):
            for text in texts:
                words.update(text.split())
        return words

    def answer(self, words: list[str], asking: bool) -> tuple[str, list[str]] | None:
        """ "yes please" / "no, the inspect step": the answer and what follows it. Only while asking."""
        while words and words[0] in ("oh", "um", "uh", "er", "erm", "well", "hmm", "ah", "right", "so"):
            words = words[1:]
        if not asking or not words:
            return None
        for lead in (("i", "meant"), ("i", "mean"), ("i", "wanted"), ("actually",), ("rather",), ("meant",)):
            if tuple(words[:len(lead)]) == lead and len(words) > len(lead):
                return "no", words[len(lead):]  # "I meant the reach step": not that, this
        for kind, phrases in (("no", self._no), ("yes", self._yes)):
            for phrase in phrases:
                if tuple(words[:len(phrase)]) == phrase:
                    rest = [w for w in words[len(phrase):] if w not in ("kindly", "please", "then", "now", "just")]
                    if kind == "yes" and rest and rest[0] in ("no", "not"):
                        continue
                    nested = self.answer(rest, True)
                    if nested is not None and nested[1] and nested[0] == kind:
                        rest = nested[1]  # "no, I meant step four"
                    elif nested is not None or find_phrase(rest, self._no + self._yes) == (0, len(rest)) or \
                            (kind == "yes" and rest in (["proceed"], ["go", "ahead"], ["carry", "on"], ["do", "it"], ["continue"],
                                                        ["go", "for", "it"], ["do", "that"], ["go", "on"], ["please", "do"])):
                        rest = []  # "yeh do it", "no, that's not what I meant", "yes, proceed": the answer said twice
                    while rest and rest[0] in ("i", "meant", "mean", "no", "the", "instead", "rather"):
                        rest = rest[1:]
                    return kind, rest
            for phrase in phrases:
                if len(words) <= len(phrase) + 2 and find_phrase(words, [phrase]) and len(phrase) >= 2:
                    return kind, []
        return None

    def command(self, words: list[str], saved: tuple[str, ...], phrases_only: bool = False) -> tuple[list[dict], list[str]] | None:
        """The session command a clause holds, and the clause's other words."""
        readers = (self._named, self._fixed) if phrases_only else (self._named, self._undo_change, self._scene, self._fixed,
                                                                       self._question)
        for reader in readers:
            found = reader(words, saved)
            if found is not None:
                return found
        return None

    def _fixed(self, words: list[str], saved: tuple[str, ...]):
        if tuple(words) in ALONE_AGAIN:
            return [{"intent": "execute"}], []
        best = None
        for name, phrases in self._commands:
            span = find_phrase(words, phrases)
            if span is None:
                continue
            length = span[1] - span[0]
            if best is None or length > best[2] - best[1]:
                best = (name, *span)
        if best is None:
            return None
        name, start, end = best
        rest = words[:start] + words[end:]
        if name == "undo" and set(words[end:]) & {"rest", "resting", "idle", "home", "starting", "position", "pose", "neutral"}:
            return None  # "go back to your rest position" is a step, not an undo
        if name in ("execute", "show") and _verb_like(words[end:end + 1]):
            return None  # "go to the cup", "show me how to grab it": not the command
        if name == "undo" and set(rest) & {"again", "redo"} and words[start - 1:start] in (["you"], ["i"], ["we"]):
            name = "redo"  # "do again the thing you undo": what was undone, done again
        if name == "reset_scene":
            rest = words[:start] + _after_and(words[end:])  # "reset the objects to their starting positions": the scene
        if name in ("undo", "redo"):
            count, rest = _count(rest)
        else:
            count = 1
        # the whole clause is the phrase: done; a phrase among other words is only a guess, and asked
        guess = bool(rest)
        return [{"intent": name, **({"_guess": True} if guess else {})} for _ in range(count)], rest

    @staticmethod
    def _undo_change(words: list[str], saved: tuple[str, ...]):
        """ "remove the last change", "scrap that change", "forget the last two edits": an undo, said of the change."""
        said = set(words)
        if not said & TAKE_BACK or not said & {"change", "changes", "edit", "edits", "modification", "thing", "things"}:
            return None
        if not find_phrase(words, CHANGES):
            return None
        count, _ = _count([w for w in words if w not in ("last", "the", "that", "my", "previous", "latest")])
        return [{"intent": "undo", "_guess": True} for _ in range(count)], []

    def _scene(self, words: list[str], saved: tuple[str, ...]):
        """ "put the world back to the start": the scene, reset."""
        said = set(words)
        if said & {"world", "scene", "setup", "simulation", "sim", "everything", "room", "environment", "things"} and \
                said & {"reset", "start", "beginning", "started", "back", "restore", "original", "begin", "initial", "state",
                        "restart", "again"}:
            return [{"intent": "reset_scene", "_guess": True}], [w for w in words if w in ("try", "again", "run", "it")]
        obstacle = said & {"box", "obstacle", "block", "blocker"}
        if obstacle and said & {"back", "original", "respawn", "return", "restore", "reset"} and \
                not said & {"aside", "away", "push", "shove", "remove", "clear", "move"}:
            return [{"intent": "reset_scene", "_guess": True}], _after_and(words)  # "put the box back where it was", "respawn the box"
        if "table" in said and find_phrase(words, _phrases(["start over", "start again", "over again"])):
            return [{"intent": "reset_scene", "_guess": True}], []
        if "table" in said and find_phrase(words, _phrases(["way it was", "at the start", "as it was", "how it was",
                                                      "like it was", "back up", "set up"])) and \
                not said & {"cup", "object", "mug", "item", "thing"} and not self._phrase_of_steps(words):
            return [{"intent": "reset_scene", "_guess": True}], []
        return None

    @staticmethod
    def _phrase_of_steps(words: list[str]) -> bool:
        """ "put it back on the table": an order about the object, not about the table's setting."""
        return bool(find_phrase(words, [("it", "back", "on"), ("it", "on", "the", "table"), ("it", "down", "on")]))

    def _question(self, words: list[str], saved: tuple[str, ...]):
        """A question about the session, said in its own words ("what did you learn today?")."""
        said = set(words)
        if not said & ASKING and not said & {"skills", "commands", "help", "lost", "confused", "options", "abilities"}:
            return None
        if said & {"remove", "delete", "add", "insert", "move", "swap", "put", "take", "drop", "write", "make"} and \
                words[0] not in ("what", "which", "wat", "wot", "did", "have", "last"):
            return None  # an order with a question word in it ("remove step four from the list")
        for name, one, other in KEYWORDS:
            if said & one and (not other or said & other):
                return [{"intent": name, "_guess": True}], []  # found by its words, not its phrase: asked
        return None

    def _named(self, words: list[str], saved: tuple[str, ...]):
        for kind, phrases in (("new", self._new), ("save", self._save), ("load", self._load)):
            span = find_phrase(words, phrases)
            if span is None:
                continue
            start, end = span
            if kind == "load" and start > 0:
                continue
            name_words = words[end:]
            for marker in (("by", "the", "name", "of"), ("under", "the", "name"), ("with", "the", "name"), ("called",),
                           ("named",), ("as",)):
                at = find_phrase(name_words, [marker])
                if at is not None:
                    name_words = name_words[at[1]:]
                    break
            cut = find_phrase(name_words, _phrases(["and run it", "and execute it", "and try it", "and then run it", "and run",
                                              "then run it", "and start it", "and test it"]))
            if cut is not None:
                name_words = name_words[:cut[0]]
                trailing = [{"intent": "execute"}]
            else:
                trailing = []
            while name_words and name_words[0] in NAME_LEADS:
                name_words = name_words[1:]
            while name_words and name_words[-1] in ("please", "now", "for", "me", "we", "shall", "ok", "thanks", "fresh",
                                                    "again", "over"):
                name_words = name_words[:-1]
            name = " ".join(name_words) or None
            if kind == "load":
                name = _saved_name(name_words, words, saved)
                if name is None:
                    return None
                return [{"intent": "load", "name": name}, *trailing], words[:start]
            if kind == "save":
                return [{"intent": "save", "name": name}, *trailing], words[:start]
            return [{"intent": "new", "name": name}, *trailing], words[:start]
        return self._saved_named(words, saved)

    def _saved_named(self, words: list[str], saved: tuple[str, ...]):
        """ "open the pick and place", "run the pick and place one": a saved task named in the clause."""
        said = set(words)
        if not said & {"load", "open", "fetch", "bring", "get", "run", "use", "reload", "restore", "reopen", "switch",
                       "back", "return"}:
            return None
        for name in sorted(saved, key=len, reverse=True):
            span = find_phrase(words, [tuple(name.lower().split())])
            if span is None:
                continue
            intents: list[dict] = [{"intent": "load", "name": name}]
            if said & {"run", "execute", "try", "start"}:
                intents.append({"intent": "execute"})
            return intents, []
        return None


def _saved_name(name_words: list[str], words: list[str], saved: tuple[str, ...]) -> str | None:
    """The name a load means: "the pick and place task" is "pick and place" when that is saved, and "the saved
    one" is the only saved tree."""
    known = {n.lower(): n for n in saved}
    trimmed = list(name_words)
    while trimmed and trimmed[-1] in ("task", "tree", "one", "for", "me", "please"):
        trimmed = trimmed[:-1]
        if " ".join(trimmed) in known:
            return known[" ".join(trimmed)]
    if len(saved) == 1 and set(words) & {"saved", "last", "previous", "stored"} and \
            set(name_words) <= {"my", "the", "saved", "task", "tree", "one", "last", "previous", "old", "stored", "that", "it",
                                "back", "again", "up", "please"}:
        return saved[0]  # "load my saved task", "get the saved task back": the one there is
    return " ".join(name_words) or None


def _after_and(words: list[str]) -> list[str]:
    """ "put the box back and have another go": the words after the first "and", said as a command of their own."""
    return words[words.index("and") + 1:] if "and" in words else []


def _verb_like(words: list[str]) -> bool:
    return bool(words) and words[0] in ("to", "and", "how", "grab", "get", "pick", "for")


def _count(words: list[str]) -> tuple[int, list[str]]:
    """ "the last two changes", "twice", "3 times": how many, and the words left."""
    for i, word in enumerate(words):
        if len(word) >= 2 and word[0] == "x" and word[1:].isdigit() and int(word[1:]) <= 20:
            return int(word[1:]), words[:i] + words[i + 1:]
        if word == "twice":
            return 2, words[:i] + words[i + 1:]
        if word in ("thrice",):
            return 3, words[:i] + words[i + 1:]
        number = number_at(words, i)
        if number is not None and 1 <= number <= 20 and (i + 1 == len(words) or words[i + 1] in
                                                       ("times", "changes", "edits", "steps", "things", "more", "of")):
            return number, words[:i] + words[i + 2:]
    return 1, words
