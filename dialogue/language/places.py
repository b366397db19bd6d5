"""Where things go and what a clause points at: the tree's steps, positions, targets, and the placement rules.

`find_position` reads "before reaching", "between grasp and lift", "at the
start", "as step 3"; `find_targets` reads "step 3", "the last two steps",
"the inspect step", "the obstacle check"; `tidy` applies the placement rules
of `tolerant` to a whole line's intents.
"""

from __future__ import annotations

from typing import Any

from btuf.guided import all_steps, behaviours, is_chain, chain_condition
from btuf.model import Tree

from .mentions import Mentions, step_number
from .words import ORDINALS, find_phrase, number_at

__all__ = ["top_steps", "in_tree", "achieves", "needed_by", "find_position", "find_targets", "targets_in", "tidy",
           "VOCABULARY"]

Intent = dict[str, Any]

BEFORE = [("in", "front", "of"), ("ahead", "of"), ("prior", "to"), ("earlier", "than"), ("before",)]
AFTER = [("right", "after"), ("just", "after"), ("later", "than"), ("following",), ("behind",), ("after",),
         ("as", "soon", "as"), ("once",)]
START = [("at", "the", "start"), ("at", "the", "beginning"), ("to", "the", "top"), ("at", "the", "top"), ("up", "top"), ("to", "begin", "with"), ("to", "start", "with"),
          ("at", "the", "front"), ("to", "the", "start"), ("to", "the", "beginning"), ("to", "the", "front"),
          ("first", "of", "all"), ("firstly",), ("first",), ("beginning",), ("start",)]
END = [("at", "the", "end"), ("to", "the", "end"), ("to", "the", "bottom"), ("at", "the", "bottom"), ("lastly",),
        ("finally",), ("as", "the", "last", "step"), ("at", "last"), ("end",)]
INDEX_LEADS = {"at", "in", "as", "into", "to", "on", "for"}
INDEX_WORDS = {"position", "step", "place", "number", "spot", "slot", "pos"}

VOCABULARY = (INDEX_LEADS | INDEX_WORDS | {w for phrases in (BEFORE, AFTER, START, END) for p in phrases for w in p}
              | {"between"})


def top_steps(tree: Tree | None) -> list[tuple[int, str | None, Any]]:
    """(number, skill or chain condition, node) of the main behaviour's top-level steps."""
    if tree is None:
        return []
    try:
        found = behaviours(tree)
    except Exception:
        return []
    if not found:
        return []
    out = []
    for entry in all_steps(found[0]):
        if len(entry.path) != 1:
            continue
        node = entry.node
        skill = chain_condition(node).skill if is_chain(node) else node.skill
        out.append((entry.path[0], skill, node))
    return out


def in_tree(skill: str, tree: Tree | None) -> bool:
    return any(s == skill for _, s, _ in top_steps(tree))


def achieves(reader, skill: str) -> str | None:
    for statement in reader.registry.spec(skill).achieves:
        if not statement.startswith("not "):
            return statement
    return None


def needed_by(reader, condition: str, tree: Tree | None) -> str | None:
    for _, skill, node in top_steps(tree):
        if skill and not is_chain(node) and skill in reader.registry and condition in reader.registry.spec(skill).needs:
            return skill
    return None


# -- positions -------------------------------------------------------------------------------


def find_position(words: list[str], m: Mentions) -> tuple[Intent | None, bool, bool, set[int]]:
    """(at, said at all, said "first", indexes of action mentions that only anchor the position)."""
    anchors: set[int] = set()

    def anchor_after(k: int) -> tuple[str | None, int | None]:
        for index, found in enumerate(m.actions):
            if k <= found.start <= k + 3 and index not in anchors:
                return found.what, index
        for index, found in enumerate(m.conditions):
            if k <= found.start <= k + 3:
                return f"check:{found.what}", None
        return None, None

    span = find_phrase(words, [("between",)])
    if span:
        k = span[1] + (words[span[1]:span[1] + 1] in (["steps"], ["step"], ["positions"]))
        low, high = number_at(words, k), number_at(words, k + 2)
        if low is not None and high == low + 1 and words[k + 1:k + 2] in (["and"], ["to"]):
            return {"index": low + 1, "_step": low, "_side": "after"}, True, False, anchors  # "between steps 3 and 4"
        what, index = anchor_after(span[1])
        if what and index is not None:
            anchors.add(index)
            second = next((j for j, f in enumerate(m.actions) if j > index and j not in anchors), None)
            if second is not None:
                anchors.add(second)
            return {"after": what}, True, False, anchors
    for phrases, side in ((BEFORE, "before"), (AFTER, "after")):
        span = find_phrase(words, phrases)
        if span is None:
            continue
        k = span[1]
        number = next((step_number(words, j) for j in range(k, min(k + 2, len(words))) if step_number(words, j)), None)
        if number is not None:
            return {"index": number if side == "before" else number + 1, "_step": number, "_side": side}, True, False, anchors
        what, index = anchor_after(k)
        if what and index is not None:
            anchors.add(index)
            return {side: what}, True, False, anchors
        if what and what.startswith("check:"):
            return {side: what}, True, False, anchors
    for i, word in enumerate(words):
        if word in INDEX_LEADS and i + 1 < len(words):
            j = i + 1
            if j < len(words) and words[j] == "the":
                j += 1
            if j < len(words) and words[j] in INDEX_WORDS and j + 1 < len(words) and words[j + 1] == "number":
                j += 1  # "to position number two"
                if number_at(words, j + 1) is not None:
                    return {"index": number_at(words, j + 1)}, True, False, anchors
            if j < len(words) and words[j] in INDEX_WORDS and number_at(words, j + 1) is not None:
                return {"index": number_at(words, j + 1)}, True, False, anchors
            if j < len(words) and words[j] in ORDINALS and j + 1 < len(words) and words[j + 1] in INDEX_WORDS | {"one"}:
                return {"index": ORDINALS[words[j]]}, True, ORDINALS[words[j]] == 1, anchors
            if number_at(words, j) is not None and j == i + 1:
                return {"index": number_at(words, j)}, True, False, anchors
    for i, word in enumerate(words[:-1]):  # "make the reset the second step"
        if word in ORDINALS and words[i + 1] in INDEX_WORDS and i > 0 and words[i - 1] == "the" and \
                set(words[:i]) & {"make", "be", "become", "is"}:
            return {"index": ORDINALS[word]}, True, ORDINALS[word] == 1, anchors
    if find_phrase(words, [("as", "step"), ("step",)]):
        for i, word in enumerate(words):
            number = step_number(words, i)
            if number is not None and i > 0 and words[i - 1] in ("as", "be", "is", "at"):
                return {"index": number}, True, False, anchors
    if find_phrase(words, END):
        return None, True, False, anchors
    if find_phrase(words, START):
        # "do it first" is relative to what failed; "at the start" names the place
        relative = find_phrase(words, [("first",), ("firstly",), ("first", "of", "all"), ("beforehand",)]) is not None and \
            find_phrase(words, [("at", "the", "start"), ("at", "the", "beginning"), ("to", "the", "start"), ("to", "the", "top"),
                         ("at", "the", "top"), ("to", "the", "beginning"), ("at", "the", "front")]) is None
        return {"index": 1}, True, relative, anchors
    return None, False, False, anchors


# -- targets ---------------------------------------------------------------------------------


def find_targets(words: list[str], m: Mentions, tree: Tree | None, skip: set[int] = frozenset()) -> list[Intent]:
    found: list[tuple[int, Intent]] = []
    for i in range(len(words)):
        number = step_number(words, i)
        if number is not None:
            found.append((i, {"step": number}))
            # "steps 2 and 3"
            j = i + 2
            while j + 1 < len(words) and words[j] in ("and", "or") and number_at(words, j + 1) is not None:
                found.append((j, {"step": number_at(words, j + 1)}))
                j += 2
    for phrase in (("last", "step"), ("last", "one"), ("last", "action"), ("final", "step"), ("last", "thing")):
        span = find_phrase(words, [phrase])
        if span:
            found.append((span[0], {"last": True}))
    if "last" in words:  # "the last two steps"
        k = words.index("last")
        count = number_at(words, k + 1)
        if count and 1 < count <= 10 and k + 2 < len(words) and words[k + 2] in ("steps", "actions", "ones", "things"):
            found.extend((k + n / 10, {"last": True}) for n in range(count))
    goal = find_phrase(words, [("done", "when"), ("goal",), ("goal", "condition"), ("finish", "condition"), ("stop", "condition")])
    if goal:
        found.append((goal[0], {"condition": 1}))
    chains = {s for _, s, node in top_steps(tree) if is_chain(node)}
    for f in m.conditions:
        if f.what in chains:  # "remove the obstacle check": a check is named by its condition
            found.append((f.start, {"name": f.what}))
    for f in m.actions:
        if f.start not in skip:
            found.append((f.start, {"name": f.what}))
    if not any("name" in t for _, t in found) and ("check" in words or "chain" in words):
        chains = [s for _, s, node in top_steps(tree) if is_chain(node)]
        if len(chains) == 1:
            found.append((words.index("check" if "check" in words else "chain"), {"name": chains[0]}))
    found.sort(key=lambda x: x[0])
    out: list[Intent] = []
    for _, target in found:
        if target not in out or target == {"last": True}:
            out.append(target)
    return out


def targets_in(reader, words: list[str], tree: Tree | None) -> list[Intent]:
    """What a bare phrase points at: "step 4", "the 5", "the inspect step"."""
    found = find_targets(words, reader.lexicons.read(words), tree)
    if not found:
        numbers = [number_at(words, i) for i in range(len(words)) if number_at(words, i) is not None and words[i] != "one"]
        found = [{"step": n} for n in numbers[-1:]]  # "not 3, the 5": the last number said
    return found


# -- the line --------------------------------------------------------------------------------


def _removals_by_name(intents: list[Intent], tree: Tree | None) -> list[Intent]:
    """ "remove steps 2 and 3": once step 2 goes, step 3 is another step; name them, or go from the last."""
    by_step = [i for i in intents if i["intent"] == "remove" and "step" in i["target"]]
    if len(by_step) < 2:
        return intents
    steps = {n: s for n, s, node in top_steps(tree) if not is_chain(node)}
    named = []
    for intent in intents:
        if intent in by_step and steps.get(intent["target"]["step"]) and \
                list(steps.values()).count(steps[intent["target"]["step"]]) == 1:
            intent = {"intent": "remove", "target": {"name": steps[intent["target"]["step"]]}}
        named.append(intent)
    if any(i["intent"] == "remove" and "step" in i["target"] for i in named):
        rest = [i for i in named if not (i["intent"] == "remove" and "step" in i["target"])]
        numbered = sorted((i for i in named if i not in rest), key=lambda i: -int(i["target"]["step"]))
        return rest + numbered
    return named


def _step_making(reader, condition: str, tree: Tree | None) -> str:
    """ "before the object is placed": the check on it if there is one, else the step that places it."""
    steps = top_steps(tree)
    if any(s == condition and is_chain(node) for _, s, node in steps):
        return condition
    return next((s for _, s, node in steps if s and not is_chain(node) and s in reader.registry
                 and achieves(reader, s) == condition), condition)


def _after_a_new_step(intents: list[Intent], tree: Tree | None) -> list[Intent]:
    """ "once you have lifted it, have a look at it" while there is no lift yet: the lift, then the look."""
    if tree is None:
        return intents
    out: list[Intent] = []
    for intent in intents:
        at = intent.get("at")
        after = at.get("after") if isinstance(at, dict) else None
        added = {i.get("skill") for i in out}
        if intent["intent"] == "add_action" and after and not after.startswith("check:") and not in_tree(after, tree) \
                and after not in added:
            out.append({"intent": "add_action", "skill": after, "at": None})
            intent = {**intent, "at": None}
        out.append(intent)
    return out


def tidy(reader, intents: list[Intent], tree: Tree | None, situation) -> list[Intent]:
    """The placement rules over the whole line (see `tolerant`)."""
    intents = _after_a_new_step(_removals_by_name(intents, tree), tree)
    if any(i["intent"] == "save" and i.get("name") for i in intents):  # "save it please, call it cup test": one save
        intents = [i for i in intents if not (i["intent"] == "save" and not i.get("name"))]
    out: list[Intent] = []
    previous: Intent | None = None
    failed = situation.failed_step
    for intent in intents:
        intent = dict(intent)
        start_said = intent.pop("_start", False)
        if isinstance(intent.get("at"), dict) and "_step" in intent["at"]:
            intent["at"] = {"index": intent["at"]["index"]}
        kind = intent["intent"]
        if kind in ("add_action", "add_chain"):
            at = intent.get("at")
            if isinstance(at, dict) and any(str(v).startswith("check:") for v in at.values()):
                side, value = next(iter(at.items()))
                at = {side: _step_making(reader, value.split(":", 1)[1], tree)}
            if kind == "add_chain" and intent.get("replace") is None and len(intent["actions"]) == 1:
                only = intent["actions"][0]
                if in_tree(only, tree) and achieves(reader, only) == intent["condition"] and at is None:
                    intent["replace"] = {"name": only}
            if intent.get("replace") is None:
                if failed and (at is None or start_said):
                    at = {"before": failed}
                elif at is None and previous is not None and previous.get("at") is not None and previous["intent"] in ("add_action", "add_chain"):
                    prev_at = previous["at"]
                    last = previous.get("skill") or (previous.get("actions") or [None])[-1]
                    at = {"index": prev_at["index"] + 1} if "index" in prev_at else ({"before": prev_at["before"]} if "before" in prev_at else {"after": last})
                elif at is None and kind == "add_chain":
                    needer = needed_by(reader, intent["condition"], tree)
                    if needer:
                        at = {"before": needer}
            if at is not None and previous is not None and previous.get("at") == at and "index" in at and \
                    previous["intent"] == "add_action" and kind == "add_action":
                at = {"index": at["index"] + 1}  # "add A and B at position 5": B goes after A
            intent["at"] = at
        if failed and kind == "add_action" and intent.get("skill") == failed and out and intent.get("at") == {"before": failed}:
            continue  # "remove the block, then you can reach": the reach is the step that failed, already there
        if intent not in out or kind in ("undo", "redo", "add_action") or intent.get("target") == {"last": True}:
            out.append(intent)
        if kind in ("add_action", "add_chain"):
            previous = intent
    return out
