"""Everyday text made ready to read: contractions opened, fillers and typos dealt with.

The tolerant reading works on these tokens. Clause marks ("," ";" ":" ">")
are kept as tokens of their own, because people separate steps with them.
"""

from __future__ import annotations

import re
from typing import Iterable

from rapidfuzz import process
from rapidfuzz.distance import OSA

__all__ = ["tokens", "Corrector", "forms", "find_phrase", "NUMBERS", "ORDINALS", "number_at"]

_CONTRACTIONS = {
    "isnt": "is not", "arent": "are not", "wasnt": "was not", "werent": "were not", "dont": "do not",
    "doesnt": "does not", "didnt": "did not", "hasnt": "has not", "havent": "have not", "hadnt": "had not",
    "cant": "can not", "cannot": "can not", "couldnt": "could not", "wont": "will not", "wouldnt": "would not",
    "shouldnt": "should not", "mustnt": "must not", "aint": "is not", "thats": "that is",
    "whats": "what is", "lets": "let us", "theres": "there is", "heres": "here is", "im": "i am",
    "youre": "you are", "were": "were", "theyre": "they are", "ive": "i have",
    "youve": "you have", "uve": "you have", "weve": "we have", "ill": "i will", "youll": "you will",
    "itll": "it will", "id": "i would", "youd": "you would", "hows": "how is", "wheres": "where is",
    "u": "you", "r": "are", "n": "and", "b4": "before", "pls": "please", "plz": "please", "thx": "thanks",
    "ty": "thanks", "gonna": "going to", "wanna": "want to", "gotta": "have to", "lemme": "let me",
    "oot": "out", "doon": "down", "haud": "hold", "naw": "no", "ye": "yes", "yea": "yes", "del": "delete",
    "rmv": "remove", "rm": "remove", "mv": "move", "lft": "lift", "stopit": "stop it", "outta": "out of",
    "teh": "the", "adn": "and", "thn": "then", "hte": "the", "taht": "that", "wht": "what", "whatve": "what have",
    "somethings": "something is", "nothings": "nothing is", "whatd": "what did", "whatre": "what are", "goals": "goal is", "grand": "grab", "pos": "position",
    "gimme": "give me", "thne": "then", "thatll": "that will", "thatd": "that would", "hten": "then", "tehn": "then", "plss": "please", "pleas": "please", "noo": "now", "nw": "now", "smth": "something", "sth": "something", "smthg": "something", "obj": "object", "chk": "check", "w": "with", "yr": "your", "nxt": "next",
}
# "we're" and "were" look the same once the apostrophe goes; "were" is kept as it is.
_APOSTROPHES = {"we're": "we are", "it's": "it is", "that's": "that is", "what's": "what is", "let's": "let us",
                "i'd": "i would", "i'll": "i will", "can't": "can not", "won't": "will not", "he's": "he is",
                "she's": "she is", "there's": "there is", "here's": "here is", "ain't": "is not"}
_SPELLINGS = {"behavior": "behaviour", "color": "colour", "colors": "colours", "favorite": "favourite"}

NUMBERS = {"one": 1, "two": 2, "three": 3, "four": 4, "five": 5, "six": 6, "seven": 7, "eight": 8, "nine": 9,
           "ten": 10, "eleven": 11, "twelve": 12}
ORDINALS = {"first": 1, "second": 2, "third": 3, "fourth": 4, "fifth": 5, "sixth": 6, "seventh": 7, "eighth": 8,
            "ninth": 9, "tenth": 10, "1st": 1, "2nd": 2, "3rd": 3, "4th": 4, "5th": 5, "6th": 6, "7th": 7,
            "8th": 8, "9th": 9, "10th": 10}
_AFTER_YOU_ARE = {"done", "finished", "going", "gonna", "ready", "not", "so", "good", "doing", "a", "the", "very", "too",
                  "finish", "complete", "all", "nearly", "almost", "getting", "meant", "supposed", "able", "free"}
_POSSESSED = {"idle", "rest", "resting", "home", "starting", "start", "original", "own", "place", "position", "spot",
              "way", "pose", "arm", "gripper", "hand", "neutral", "normal", "usual", "initial", "fingers", "claw"}
_LONG = re.compile(r"([a-z])\1{2,}")
_MARKS = re.compile(r"([,;:>]|->|=>|\u2192)")


def tokens(text: str) -> list[str]:
    """Lower-case words, contractions opened; "," ";" ":" ">" kept as clause marks."""
    text = text.lower().replace("\u2019", "'").replace("\u2018", "'")
    for written, opened in _APOSTROPHES.items():
        text = re.sub(rf"\b{re.escape(written)}\b", opened, text)
    text = _MARKS.sub(lambda m: " , " if m.group(1) in (",", ";", ":") else " > ", text)
    text = re.sub(r"(?<!\d)\.|\.(?!\d)", " , ", text)  # a full stop ends a clause; "2.1" stays whole
    text = re.sub(r"\b(ctrl|control|cmd)\s*\+\s*([a-z])\b", r"\1 \2", text)  # "ctrl+z"
    text = re.sub(r"[?!]", " , ", text)
    text = re.sub(r"\bd/c\b", "discontinue", text)  # a nurse's "d/c": stop, take out
    text = re.sub(r"\b(step|position|pos|number|no)(\d+)\b", r"\1 \2", text)  # "step1"  # a question or an exclamation ends a clause too
    text = re.sub(r"[&+]", " and ", text)
    text = text.replace("-", " ").replace("/", " ")
    text = re.sub(r"[^a-z0-9.' ,>]+", " ", text).replace("'", "")
    out: list[str] = []
    said = text.split()
    for k, word in enumerate(said):
        if word == "ur":  # "ur done" is "you are done"; "get ur arm out" is "your arm"
            out.extend(["you", "are"] if said[k + 1:k + 2] and said[k + 1] in _AFTER_YOU_ARE else ["your"])
            continue
        if word == "its":  # "its done" is "it is done"; "back to its resting pose" is its own
            out.extend(["its"] if said[k + 1:k + 2] and said[k + 1] in _POSSESSED else ["it", "is"])
            continue
        if word == "rn":  # "rn it" is "run it"; "what are the steps rn", "right now"
            out.extend(["run"] if said[k + 1:k + 2] in (["it"], ["the"], ["again"]) or k == 0 else ["right", "now"])
            continue
        if not word.isdigit():
            word = _LONG.sub(r"\1", word)  # "nooo", "pleeease", "sooo": said long, meant once
        word = _SPELLINGS.get(word, word)
        out.extend(_CONTRACTIONS.get(word, word).split())
    while out and out[-1] in (",", ">"):
        out.pop()
    while out and out[0] in (",", ">"):
        out.pop(0)
    return out


def find_phrase(words: list[str], phrases) -> tuple[int, int] | None:
    """Where the first of `phrases` (word tuples, tried in order) is said in `words`: (start, end), or None."""
    for phrase in phrases:
        n = len(phrase)
        for i in range(len(words) - n + 1):
            if tuple(words[i:i + n]) == phrase:
                return i, i + n
    return None


def number_at(words: list[str], i: int) -> int | None:
    """The whole number at words[i] ("3", "three"), or None; "4.5" and "-1" are not step numbers."""
    if i >= len(words):
        return None
    word = words[i]
    if word.isdigit() and len(word) <= 3:
        return int(word)
    return NUMBERS.get(word)


_IRREGULAR = {
    "take": ("took", "taken", "taking", "takes"), "put": ("putting", "puts"), "get": ("got", "gotten", "getting", "gets"),
    "hold": ("held", "holding", "holds"), "go": ("went", "gone", "going", "goes"), "set": ("setting", "sets"),
    "catch": ("caught", "catching", "catches"), "bring": ("brought", "bringing", "brings"), "see": ("saw", "seen", "seeing", "sees"),
    "come": ("came", "coming", "comes"), "lay": ("laid", "laying", "lays"), "let": ("letting", "lets"),
    "have": ("had", "having", "has"), "do": ("did", "done", "doing", "does"), "make": ("made", "making", "makes"),
    "grip": ("gripped", "gripping", "grips"), "grab": ("grabbed", "grabbing", "grabs"), "drop": ("dropped", "dropping", "drops"),
    "stop": ("stopped", "stopping", "stops"), "slip": ("slipped", "slipping", "slips"), "pinch": ("pinched", "pinching", "pinches"),
    "push": ("pushed", "pushing", "pushes"), "reach": ("reached", "reaching", "reaches"), "miss": ("missed", "missing", "misses"),
}


def forms(verb: str) -> set[str]:
    """A verb and its inflections: "place" -> place, places, placed, placing (and a few common slips)."""
    found = {verb}
    if verb in _IRREGULAR:
        found.update(_IRREGULAR[verb])
        return found
    if verb.endswith("e"):
        found.update({verb + "s", verb + "d", verb[:-1] + "ing"})
    elif verb.endswith("y") and len(verb) > 2 and verb[-2] not in "aeiou":
        found.update({verb[:-1] + "ies", verb[:-1] + "ied", verb + "ing"})
    else:
        found.update({verb + "s", verb + "ed", verb + "ing"})
    return found


_ROWS = ("qwertyuiop", "asdfghjkl", "zxcvbnm")
_KEYS = {c: (r, i) for r, row in enumerate(_ROWS) for i, c in enumerate(row)}


def _next_key(typed: str, word: str) -> bool:
    """The one letter that differs is a key next to the right one."""
    if len(typed) != len(word):
        return False
    differ = [(a, b) for a, b in zip(typed, word) if a != b]
    if len(differ) != 1 or not all(c in _KEYS for c in differ[0]):
        return False
    (ra, ia), (rb, ib) = _KEYS[differ[0][0]], _KEYS[differ[0][1]]
    return abs(ra - rb) <= 1 and abs(ia - ib) <= 1


def _similarity(a: str, b: str, **_: object) -> float:
    return OSA.normalized_similarity(a, b) * 100


class Corrector:
    """Typing slips put right against the words BTUF knows ("lfit" -> "lift", "obstical" -> "obstacle").

    A word is only corrected when it is unknown and one word is clearly the
    closest; short words are left alone, since "box" and "bot" are both words.
    """

    def __init__(self, vocabulary: Iterable[str], known: Iterable[str] = ()) -> None:
        self.vocabulary = sorted({w for w in vocabulary if w.isalpha()})
        self.known = set(self.vocabulary) | set(known)

    def correct(self, word: str) -> str:
        if word in self.known or len(word) < 4 or not word.isalpha():
            return word
        if any(word.endswith(end) and word[:-len(end)] in self.known for end in ("d", "ed", "es")):
            return word  # "showed", "remembered": a known word, inflected
        cutoff = 74 if len(word) >= 6 else 70
        best = process.extract(word, self.vocabulary, scorer=_similarity, score_cutoff=cutoff, limit=2)
        if not best:
            return word
        if len(best) > 1 and best[1][1] == best[0][1]:
            swapped = [b for b in best if sorted(b[0]) == sorted(word)]
            if len(swapped) == 1:
                return swapped[0][0]  # "laod": two letters swapped is the likelier slip
            near = [b for b in best if _next_key(word, b[0])]
            if len(near) == 1:
                return near[0][0]  # "moce": c is next to v, so "move", not "more"
            if best[1][0][0] != best[0][0][0]:
                return word  # two words equally close: no guess
        if len(word) <= 4 and OSA.distance(word, best[0][0]) > 1:
            return word
        return best[0][0]

    def __call__(self, words: list[str]) -> list[str]:
        return [self.correct(w) for w in words]
