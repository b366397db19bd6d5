"""The everyday ways of saying session commands: run, undo, show, save, reset the scene, yes, no.

Each command is a list of phrases; a clause that holds one is that command,
and what is left of the clause ("take away the box and *try again*") is read
as an edit. Phrases are matched on whole words, longest first.
"""

from __future__ import annotations

from .words import find_phrase, number_at

__all__ = ["SessionPhrases"]

_PHRASES: dict[str, list[str]] = {
    "redo": ["undo the undo", "undo that undo", "redo", "redo that", "do that change again", "put that change back",
             "bring that change back", "bring it back", "re do", "that change back", "the change back", "ctrl y",
             "control y", "undo the last undo", "what you undid", "what you just undid", "bring back what you undid", "bring back what i undid", "un undo", "what i undid",
             "bring back what", "the undone change", "do again what you undid", "do again the thing you undid"],
    "undo": ["undo", "go back", "take that back", "take it back", "revert", "revert that", "oops", "whoops", "scratch that",
             "cancel that", "cancel the last change", "reverse", "reverse that", "step back", "back up", "undo that",
             "that was wrong", "that is wrong", "that was a mistake", "i made a mistake", "not like that", "un do",
             "go back one", "roll back", "rollback", "take back", "change it back", "change that back", "ctrl z", "control z",
             "cmd z", "make back", "back one", "what i had before", "how i had it", "the way i had it", "undo what i did", "back the way it was", "back how it was", "back as it was",
             "back the way they were", "back how they were", "back as they were", "back to how it was"],
    "reset_scene": ["reset the scene", "reset scene", "reset the world", "reset world", "reset the table",
                    "reset everything", "reset the room", "reset the simulation", "reset the set up", "reset the setup",
                    "start over with the scene", "start the scene again", "put the box back", "put the obstacle back",
                    "put the block back", "put everything back", "put it all back", "put things back",
                    "everything back to how it started", "everything back to the start", "back to how it started",
                    "back to how it was at the start", "back to the beginning", "set the scene again", "set it up again",
                    "set up again", "set up the scene again", "restore the scene", "restore the world",
                    "reset the box", "bring the box back", "return the box", "scene reset", "world reset",
                    "move the box back", "put the box where it was", "put the box back where it was",
                    "put the block back where it was", "put back the box", "put back the block", "reset the objects", "restart the scene", "restart the world",
                    "set it all up again", "set the scene up again", "set everything up again", "set up the table again",
                    "set the table up again", "reset the cup and the box", "reset the box and the cup"],
    "history": ["what did i change", "what have i changed", "what did we change", "what have we changed",
                "what did you learn", "what have you learned", "what have you learnt", "what did you learnt",
                "what changed", "what has changed", "what is different", "what is new", "history", "changes so far",
                "what have we done", "what did we do", "what did i teach", "what have i taught", "what did i tell you",
                "list the changes", "show the changes", "show me the changes", "show changes", "my changes",
                "what was changed", "the changes", "hx", "what did i do", "what have i done", "changelog",
                "log of changes", "what you learned", "what you learnt", "what you have learned", "what you have learnt",
                "the last thing i did", "what was the last thing", "what i have changed", "what i showed you", "what i changed", "teaching history"],
    "list_skills": ["what can you do", "what skills", "what are your skills", "what do you know", "what actions",
                    "list skills", "list the skills", "your skills", "what are you able", "what can the robot do",
                    "what can it do", "which skills", "which actions", "what can you", "skills list", "list of skills",
                    "what moves", "what things can you do", "what are you capable", "what do you do",
                    "list actions", "list the actions", "what conditions", "list conditions", "what checks"],
    "help": ["help", "how does this work", "what can i say", "what do i say", "what should i say", "i am lost",
             "i am confused", "confused", "how do i", "i do not know what", "i do not understand", "instructions",
             "what now", "what do i do", "what do i do now", "what should i do", "how do i use", "how does it work",
             "what can i do", "explain", "tutorial", "guide me", "sos"],
    "show": ["show the tree", "show me the tree", "show the task", "show me the task", "show the steps",
             "show me the steps", "show the plan", "show me the plan", "show it", "show me what you have",
             "display the tree", "display the steps", "display the task", "print the tree", "print the steps",
             "draw the tree", "what does the tree look like", "what does it look like", "what is the plan",
             "what are the steps", "where are we", "the tree", "list the steps", "what have we got", "what is the tree",
             "see the tree", "see the steps", "view the tree", "view the steps", "show tree", "show steps",
             "show the behaviour", "read the steps", "read me the steps", "read back the steps", "recap",
             "what is the task", "what does the task look like", "what is in the tree", "show the current tree",
             "show me", "show", "display", "overview", "summary", "what are the steps now"],
    "execute": ["run it", "run", "run the task", "run the tree", "run that", "run this", "try it", "try that", "try",
                "try again", "try it again", "try once more", "try one more time", "go ahead", "let us see", "let us see it",
                "lets see", "execute", "execute it", "start it", "start the task", "do it", "do the task",
                "do it again", "give it a go", "give it a try", "give it a whirl", "give it a shot", "have a go",
                "have another go", "another go", "test it", "test", "test the task", "perform", "perform the task",
                "go on then", "carry on", "carry on with the rest", "resume", "continue",
                "give it a burl", "have a crack", "have another crack", "give it a crack", "another crack", "have a burl",
                "give it another go", "give it another try", "have another try",
                "keep going", "proceed", "finish the task", "finish it", "off we go", "have a try", "try it again now", "begin", "let it run", "run again",
                "run it again", "show me how you do it", "show me what you can do", "do your thing", "off you go",
                "let us go", "lets go", "make it happen", "rerun", "re run", "go for it",
                "carry out the task", "do the thing", "see if it works", "see it", "let us try", "let us try it",
                "lets try", "try it out", "try it now", "run it now", "do the job", "go on", "start the robot", "play",
                "hit it", "try running it", "give it a spin", "do the whole thing", "run the whole thing", "launch it",
                "launch", "let it rip", "show me it working", "run it and see", "let us run it", "start running",
                "run through it", "do a test run", "test run", "do a run", "do a trial", "trial run", "dry run",
                "let me see you do it", "let me see it", "show me it", "go through it", "go through the steps",
                "try it out now", "set it going", "get going", "start it up", "fire away", "crack on"],
}
_SAVE = ["keep this one as", "save this one as", "call this one", "name this one", "save this one", "store this one as",
         "save it as", "save this as", "save the task as", "save the tree as", "save as", "save under", "save it under",
         "save it with the name", "save with the name", "save it called", "save", "store it as", "store as", "keep it as",
         "keep this as", "remember this as", "remember it as", "call it", "name it", "call this", "name this",
         "save the task", "save this", "save it", "store it", "store", "keep it"]
_LOAD = ["reopen", "open the saved", "load the saved", "open my saved", "bring back the saved", "bring back the task", "bring back the saved task", "fetch the task", "load the saved task", "load the saved tree", "load the task", "load the tree", "load saved", "load",
         "open the saved task", "open the saved tree", "open the task", "open the tree", "open saved",
         "use the saved task", "use the saved tree", "bring up the task", "bring up", "get the saved task",
         "get the saved tree", "reload", "load up", "switch to the task", "switch to", "go to the task"]
_NEW = ["begin a fresh task", "begin a fresh one", "clear everything and start fresh", "wipe it and start",
        "scrap it and start", "scrap this and start", "clear it and start", "wipe the slate", "clean slate", "blank slate",
        "start a fresh one", "start a fresh task", "a fresh task", "fresh one", "start a new task", "start a new tree", "start a new one", "new task", "new tree", "make a new task",
        "make a new tree", "create a new task", "create a new tree", "begin a new task", "begin a new one",
        "a new task", "start fresh", "start from scratch", "from scratch", "fresh start", "blank task", "empty task",
        "clear everything and start", "brand new task", "new one", "start new task"]
_NAME_LEADS = ("called", "named", "as", "under", "with", "the", "name", "a", "of", "to", "task", "tree", "saved",
               "one", "behaviour", "up", "my task", "this")
_YES = ["yes", "yeah", "yep", "yes proceed", "yes go ahead", "yup", "yes please", "sure", "ok", "okay", "do it", "go on", "correct", "please do",
        "that is right", "absolutely", "aye", "of course", "right", "exactly", "affirmative", "fine", "yes do it",
        "go ahead", "sounds good", "that is it", "that is correct", "definitely", "indeed", "please", "yeh", "ya",
        "uh huh", "alright", "all right", "certainly", "confirmed", "confirm", "i confirm", "yes confirmed", "y", "k", "kk", "yass", "sure thing", "why not", "perfect",
        "good", "great", "lovely", "brilliant", "spot on", "yes that is right", "correct yes", "that is what i meant"]
_NO = ["no", "nope", "nah", "do not", "cancel", "never mind", "nevermind", "wrong", "not that", "neither", "leave it",
       "no thanks", "no thank you", "not really", "negative", "incorrect", "that is wrong", "that is not right",
       "that is not what i meant", "not what i meant", "no way", "n", "nay", "not quite", "forget it", "stop asking",
       "none", "none of them", "neither of them", "not right", "no no", "not"]


# Said alone, these mean "run it again"; inside a longer clause they only repeat its verb ("grasp again").
_ALONE_AGAIN = {("again",), ("once", "more"), ("one", "more", "time"), ("again", "please"), ("go",), ("send", "it"),
                ("go", "go", "go"), ("lets", "go"), ("ready", "go"), ("retry",),
                ("retry", "it"), ("and", "retry"), ("then", "retry"), ("and", "try", "again")}


def _phrases(texts: list[str]) -> list[tuple[str, ...]]:
    return sorted((tuple(t.split()) for t in texts), key=len, reverse=True)


class SessionPhrases:
    def __init__(self) -> None:
        self._commands = [(name, _phrases(texts)) for name, texts in _PHRASES.items()]
        self._save, self._load, self._new = _phrases(_SAVE), _phrases(_LOAD), _phrases(_NEW)
        self._yes, self._no = _phrases(_YES), _phrases(_NO)

    def vocabulary(self) -> set[str]:
        words: set[str] = set()
        for texts in (*_PHRASES.values(), _SAVE, _LOAD, _NEW, _YES, _NO):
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
        if tuple(words) in _ALONE_AGAIN:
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
        if not said & _TAKE_BACK or not said & {"change", "changes", "edit", "edits", "modification", "thing", "things"}:
            return None
        if not find_phrase(words, _CHANGES):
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
        if not said & _ASKING and not said & {"skills", "commands", "help", "lost", "confused", "options", "abilities"}:
            return None
        if said & {"remove", "delete", "add", "insert", "move", "swap", "put", "take", "drop", "write", "make"} and \
                words[0] not in ("what", "which", "wat", "wot", "did", "have", "last"):
            return None  # an order with a question word in it ("remove step four from the list")
        for name, one, other in _KEYWORDS:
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
            while name_words and name_words[0] in _NAME_LEADS:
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


_TAKE_BACK = {"remove", "delete", "cancel", "scrap", "forget", "drop", "ditch", "lose", "bin", "reverse", "revert",
              "undo", "rid", "erase", "discard", "unmake", "kill", "remove"}
_CHANGES = [tuple(p.split()) for p in ("last change", "last changes", "last edit", "last edits", "last thing", "last two",
                                          "last 2", "last three", "last 3", "previous change", "latest change", "that change",
                                          "my change", "the change", "those changes", "these changes", "last modification",
                                          "recent change", "my last", "that edit", "the edit")]
_ASKING = {"what", "which", "wat", "wot", "whats", "did", "have", "how", "remind", "tell", "summarize", "summarise",
           "review", "recap", "list", "any", "where", "last"}
_KEYWORDS: list[tuple[str, set[str], set[str]]] = [
    # (command, words of which one must be said, words of which one must also be said; empty: none needed)
    ("history", {"change", "changed", "changes", "chnages", "learn", "learned", "learnt", "learning", "added", "add",
                 "modified", "modify", "taught", "teach", "told", "edits", "edit", "history", "remembered", "different",
                 "modification", "modifications", "altered", "alteration", "alterations"},
     {"what", "which", "wat", "wot", "did", "have", "last", "summarize", "summarise", "review", "remind", "recap", "list"}),
    ("list_skills", {"skills", "abilities", "capabilities", "able", "capable", "skill", "actions"}, set()),
    ("list_skills", {"do", "can"}, {"what", "which", "wat", "wot"}),
    ("help", {"help", "lost", "confused", "options", "commands", "stuck", "manual"}, set()),
    ("help", {"type", "say", "use", "work", "works", "meant"}, {"how", "what", "wat"}),
    ("show", {"steps", "tree", "plan", "task", "list", "sequence", "order"}, {"what", "wat", "show", "display", "see",
                                                                            "view", "print", "read", "list"}),
]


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
