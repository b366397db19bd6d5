"""Edits from a clause's mentions: a goal, a check, a robust step, a removal, a move, or steps to add.

`read_edit` decides which frame a clause is by the words that make each
("done when", "if ... otherwise", "more reliable", "get rid of", "swap",
"before reaching"), then fills it from the mentions. `tidy` applies the
placement rules of `tolerant` to the whole line.
"""

from __future__ import annotations

from typing import Any

from btuf.guided import all_steps, behaviours, goal_conditions, is_chain, chain_condition
from btuf.model import Tree

from .mentions import NEGATIONS, Found, Mentions, step_number
from .words import ORDINALS, find_phrase, number_at

__all__ = ["read_edit", "tidy", "VOCABULARY"]

Intent = dict[str, Any]

_GOAL_HEADS = {"done", "finished", "finish", "complete", "completed", "ready", "successful", "success",
               "succeeded", "achieved", "accomplished", "stop", "stops", "end", "ends", "finishes"}
_GOAL_LINKS = {"when", "once", "if", "after", "as", "until", "whenever", "means", "soon"}
_CHECK_HEADS = {"if", "unless", "when", "always", "check", "checking", "verify", "ensure", "whether", "case", "whenever",
                "otherwise", "else", "confirm", "chk"}
_ROBUST = {"robust", "reliable", "reliably", "dependable", "safer", "robustify", "stronger",
           "strong", "sturdier", "surer", "resilient", "foolproof", "failsafe", "robustly", "sure", "reliabler"}
_REMOVE = [("get", "rid", "of"), ("take", "out"), ("leave", "out"), ("cut", "out"), ("do", "not", "need"),
           ("no", "need", "for"), ("no", "need", "to"), ("not", "need"), ("need", "not"), ("remove",), ("delete",),
           ("drop",), ("skip",), ("erase",), ("scrap",), ("kill",), ("lose",), ("ditch",), ("cut",), ("without",),
           ("take", "away"), ("forget",), ("bin",), ("do", "not", "want"), ("not", "want"), ("no", "more")]
_MOVE = {"move", "shift", "swap", "switch", "swop", "exchange", "reorder", "rearrange", "bump", "relocate", "shunt",
         "reposition"}
_BEFORE = [("in", "front", "of"), ("ahead", "of"), ("prior", "to"), ("earlier", "than"), ("before",)]
_AFTER = [("right", "after"), ("just", "after"), ("later", "than"), ("following",), ("behind",), ("after",)]
_START = [("at", "the", "start"), ("at", "the", "beginning"), ("to", "the", "top"), ("at", "the", "top"), ("up", "top"), ("to", "begin", "with"), ("to", "start", "with"),
          ("at", "the", "front"), ("to", "the", "start"), ("to", "the", "beginning"), ("to", "the", "front"),
          ("first", "of", "all"), ("firstly",), ("first",), ("beginning",), ("start",)]
_END = [("at", "the", "end"), ("to", "the", "end"), ("to", "the", "bottom"), ("at", "the", "bottom"), ("lastly",),
        ("finally",), ("as", "the", "last", "step"), ("at", "last"), ("end",)]
_INDEX_LEADS = {"at", "in", "as", "into", "to", "on", "for"}
_INDEX_WORDS = {"position", "step", "place", "number", "spot", "slot", "pos"}


VOCABULARY = (_GOAL_HEADS | _GOAL_LINKS | _CHECK_HEADS | _ROBUST | _MOVE | _INDEX_LEADS | _INDEX_WORDS
              | {w for phrases in (_REMOVE, _BEFORE, _AFTER, _START, _END) for p in phrases for w in p}
              | {"add", "insert", "include", "append", "step", "steps", "sure", "make", "more", "between"})


def _steps(tree: Tree | None) -> list[tuple[int, str | None, Any]]:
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


def _in_tree(skill: str, tree: Tree | None) -> bool:
    return any(s == skill for _, s, _ in _steps(tree))


def _achieved(reader, skill: str) -> str | None:
    for statement in reader.registry.spec(skill).achieves:
        if not statement.startswith("not "):
            return statement
    return None


def _needed_by(reader, condition: str, tree: Tree | None) -> str | None:
    for _, skill, node in _steps(tree):
        if skill and not is_chain(node) and skill in reader.registry and condition in reader.registry.spec(skill).needs:
            return skill
    return None


# -- positions -------------------------------------------------------------------------------


def _position(words: list[str], m: Mentions, used: set[int]) -> tuple[Intent | None, bool, bool, set[int]]:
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
        what, index = anchor_after(span[1])
        if what and index is not None:
            anchors.add(index)
            second = next((j for j, f in enumerate(m.actions) if j > index and j not in anchors), None)
            if second is not None:
                anchors.add(second)
            return {"after": what}, True, False, anchors
    for phrases, side in ((_BEFORE, "before"), (_AFTER, "after")):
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
        if word in _INDEX_LEADS and i + 1 < len(words):
            j = i + 1
            if j < len(words) and words[j] == "the":
                j += 1
            if j < len(words) and words[j] in _INDEX_WORDS and j + 1 < len(words) and words[j + 1] == "number":
                j += 1  # "to position number two"
                if number_at(words, j + 1) is not None:
                    return {"index": number_at(words, j + 1)}, True, False, anchors
            if j < len(words) and words[j] in _INDEX_WORDS and number_at(words, j + 1) is not None:
                return {"index": number_at(words, j + 1)}, True, False, anchors
            if j < len(words) and words[j] in ORDINALS and j + 1 < len(words) and words[j + 1] in _INDEX_WORDS | {"one"}:
                return {"index": ORDINALS[words[j]]}, True, ORDINALS[words[j]] == 1, anchors
            if number_at(words, j) is not None and j == i + 1:
                return {"index": number_at(words, j)}, True, False, anchors
    if find_phrase(words, [("as", "step"), ("step",)]):
        for i, word in enumerate(words):
            number = step_number(words, i)
            if number is not None and i > 0 and words[i - 1] in ("as", "be", "is", "at"):
                return {"index": number}, True, False, anchors
    if find_phrase(words, _END):
        return None, True, False, anchors
    if find_phrase(words, _START):
        # "do it first" is relative to what failed; "at the start" names the place
        relative = find_phrase(words, [("first",), ("firstly",), ("first", "of", "all"), ("beforehand",)]) is not None and \
            find_phrase(words, [("at", "the", "start"), ("at", "the", "beginning"), ("to", "the", "start"), ("to", "the", "top"),
                         ("at", "the", "top"), ("to", "the", "beginning"), ("at", "the", "front")]) is None
        return {"index": 1}, True, relative, anchors
    return None, False, False, anchors


# -- targets ---------------------------------------------------------------------------------


def _targets(words: list[str], m: Mentions, tree: Tree | None, skip: set[int] = frozenset()) -> list[Intent]:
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
    chains = {s for _, s, node in _steps(tree) if is_chain(node)}
    for f in m.conditions:
        if f.what in chains:  # "remove the obstacle check": a check is named by its condition
            found.append((f.start, {"name": f.what}))
    for f in m.actions:
        if f.start not in skip:
            found.append((f.start, {"name": f.what}))
    if not any("name" in t for _, t in found) and ("check" in words or "chain" in words):
        chains = [s for _, s, node in _steps(tree) if is_chain(node)]
        if len(chains) == 1:
            found.append((words.index("check" if "check" in words else "chain"), {"name": chains[0]}))
    found.sort(key=lambda x: x[0])
    out: list[Intent] = []
    for _, target in found:
        if target not in out or target == {"last": True}:
            out.append(target)
    return out


# -- frames ----------------------------------------------------------------------------------


_FAILING = [("not", "work"), ("does", "not", "work"), ("did", "not", "work"), ("fails",), ("failed",), ("fail",),
            ("not", "working"), ("goes", "wrong"), ("misses",), ("missed",), ("drops",), ("dropped",), ("slips",),
            ("not", "properly"), ("not", "right"), ("not", "good"), ("is", "not"), ("has", "not"), ("does", "not"),
            ("did", "not"), ("can", "not"), ("could", "not"), ("unsuccessful",)]
_ADDING = {"add", "insert", "include", "append", "slip", "another", "extra", "new", "also", "additional"}


def clause_kind(reader, words: list[str], saved) -> str:
    """How a clause stands in its line: "command", "content", "check" (a condition waiting for its
    action), "position" (only says where), "back" ("if not, ..." refers to the clause before) or "empty"."""
    if words and (words[0] in ("otherwise", "else") or tuple(words[:2]) in (("if", "not"), ("if", "no"), ("if", "so"),
                                                                             ("and", "if"), ("if", "it"), ("if", "that"))):
        m = reader.lexicons.read(words)
        if not m.conditions:
            return "back"
    if reader.session.command(words, saved) is not None:
        return "command"
    m = reader.lexicons.read(words)
    if not m.actions and not m.conditions:
        return "empty"
    _, said_at, _, anchors = _position(words, m, set())
    free = [k for k in range(len(m.actions)) if k not in anchors]
    if words[0] in ("after", "then", "afterwards", "next") and len(m.actions) == 1:
        return "content"  # "after, take it": the next step
    if m.actions and not free and not m.conditions and said_at:
        return "position"
    if m.conditions and not free and set(words) & (_CHECK_HEADS | {"sure"}) and not _is_goal(words, m):
        return "check"
    if _failing(words, m) and len(free) <= 1 and not set(words) & {"again", "retry"}:
        return "check"  # "if the grasp does not work," waits for what to do then
    if not m.conditions and not free and m.actions and said_at:
        return "position"
    return "content"


def merge_clauses(reader, clauses: list[list[str]], saved) -> list[list[str]]:
    """Join clauses that only make sense together: "if the box is in the way, | push it aside",
    "before reaching, | check ...", "check the box is gone | and if not | move it", "Goal: | the cup is back"."""
    kinds = [clause_kind(reader, c, saved) for c in clauses]
    merged: list[list[str]] = []
    merged_kinds: list[str] = []
    carry: list[str] = []
    waiting = False  # the last merged clause is a check that still needs its action
    for words, kind in zip(clauses, kinds):
        if kind in ("empty", "position"):
            carry += words
            continue
        if kind == "back" and merged:
            merged[-1] = merged[-1] + carry + words
            carry = []
            waiting = merged_kinds[-1] == "check"
            continue
        if waiting and merged and kind in ("content", "back"):
            merged[-1] = merged[-1] + carry + words
            carry, waiting = [], False
            continue
        merged.append(carry + words)
        merged_kinds.append(kind)
        carry = []
        waiting = kind == "check"
    if carry:
        if merged:
            merged[-1] = merged[-1] + carry
        else:
            merged.append(carry)
    return merged


def states_goal(reader, words: list[str]) -> bool:
    """ "we'll call it a day once the cup is back": a goal, though it holds session words."""
    return _is_goal(words, reader.lexicons.read(words))


def targets_in(reader, words: list[str], tree: Tree | None) -> list[Intent]:
    """What a bare phrase points at: "step 4", "the 5", "the inspect step"."""
    found = _targets(words, reader.lexicons.read(words), tree)
    if not found:
        numbers = [number_at(words, i) for i in range(len(words)) if number_at(words, i) is not None]
        found = [{"step": n} for n in numbers[-1:]]  # "not 3, the 5": the last number said
    return found


def _failing(words: list[str], m: Mentions) -> bool:
    """ "if the grasp does not work": a step said to fail, so a check that it worked."""
    return bool(m.actions) and bool(set(words) & {"if", "when", "unless", "whenever", "case"}) and find_phrase(words, _FAILING) is not None


def read_edit(reader, words: list[str], tree: Tree | None, situation, before: list[Intent]) -> list[Intent] | None:
    """The edit intents one clause holds, or None when it holds nothing BTUF can do."""
    m = reader.lexicons.read(words)
    said = set(words)
    goal_removal = _remove_goal(words)
    if goal_removal is not None:
        return goal_removal
    if _is_goal(words, m):
        return _goal(reader, words, m)
    if m.conditions and said & (_CHECK_HEADS | {"sure"}) and not said & {"check", "chain", "step"} - {"check"} \
            and not find_phrase(words, [("the", "check"), ("check", "step"), ("the", "obstacle", "check")]):
        return _check(reader, words, m, tree, situation)
    removal = _removal(words, m, tree)
    if removal is not None:
        return removal
    if (said & _ROBUST or (said & {"retry", "retries"} and said & {"add", "with", "to"})) and \
            not (m.conditions and said & {"if", "unless", "check"}):
        return _robust(reader, words, m, tree)
    if (m.conditions or _failing(words, m) or (m.actions and said & {"sure", "ensure", "verify"})) and \
            said & (_CHECK_HEADS | {"sure"}):
        return _check(reader, words, m, tree, situation)
    moved = _move(reader, words, m, tree)
    if moved is not None:
        return moved
    return _add(reader, words, m, situation, before)


def _is_goal(words: list[str], m: Mentions) -> bool:
    if not (m.conditions or m.actions):
        return False
    said = set(words)
    if said & {"goal", "aim", "until", "objective", "endpoint", "criteria", "criterion", "completion"}:
        return True
    if find_phrase(words, [("finish", "line"), ("end", "goal"), ("end", "state")]):
        return True
    if find_phrase(words, [("end", "condition"), ("finish", "condition"), ("stop", "condition"), ("done", "when"),
                    ("done", "once"), ("success", "is"), ("stop", "once"), ("stop", "when"), ("call", "it", "a", "day")]):
        return True
    for i, word in enumerate(words):
        if word in _GOAL_HEADS:
            window = words[i + 1:i + 3]
            if set(window) & _GOAL_LINKS or (i > 0 and words[i - 1] in ("is", "are", "be", "was", "were")):
                return True
            if i == 0 and any(f.start in (1, 2) for f in m.conditions):
                return True  # "done: cup in the gripper"
    return False


def _goal(reader, words: list[str], m: Mentions) -> list[Intent] | None:
    """Goal conditions: those named, or what the named steps achieve ("done once it has been looked at")."""
    found: list[tuple[int, str, bool]] = [(f.start, f.what, f.holds) for f in m.conditions]
    covered = {i for f in m.conditions for i in range(f.start, f.end)}
    for f in m.actions:
        if f.start in covered:
            continue
        achieved = _achieved(reader, f.what)
        if achieved:
            found.append((f.start, achieved, True))
    if not found or any(not holds for _, _, holds in found):
        return None  # a goal BTUF cannot check ("done when the arm is not blocked")
    conditions = list(dict.fromkeys(c for _, c, _ in sorted(found)))
    return [{"intent": "add_condition", "condition": c} for c in conditions]


def _remove_span(words: list[str]) -> tuple[int, int] | None:
    span = find_phrase(words, _REMOVE)
    if span is not None:
        return span
    for head in ("take", "leave", "cut", "taking", "took"):  # "take the inspect step out"
        if head in words:
            i = words.index(head)
            if "out" in words[i + 2:i + 7]:
                return i, i + 1
    return None


def _remove_goal(words: list[str]) -> list[Intent] | None:
    """ "remove the goal", "take away the done when": the goal condition, not a step."""
    span = _remove_span(words)
    if span is None:
        return None
    rest = words[span[1]:]
    if find_phrase(rest, [("done", "when"), ("goal",), ("goals",), ("finish", "condition"), ("end", "condition"), ("done", "condition")]):
        number = next((number_at(rest, i + 1) for i, w in enumerate(rest) if w in ("goal", "condition") and number_at(rest, i + 1)), None)
        return [{"intent": "remove", "target": {"condition": number or 1}}]
    return None


def _removal(words: list[str], m: Mentions, tree: Tree | None) -> list[Intent] | None:
    span = _remove_span(words)
    if span is None or set(words) & {"add", "insert", "include", "append"}:
        return None
    _, _, _, anchors = _position(words, m, set())
    m = Mentions(words, [f for k, f in enumerate(m.actions) if k not in anchors], m.conditions, m.things)
    rest = words[span[1]:] + words[:span[0]]
    phrase_words = {i for p in _REMOVE for i in range(len(words)) if tuple(words[i:i + len(p)]) == p for i in range(i, i + len(p))}
    mentions = [f for f in m.actions if not (f.start <= span[0] < f.end) and not (f.start in phrase_words and f.how == "verb")]
    after = [f for f in m.actions if f.start >= span[1]]
    if after and after[0].what == "RemoveObstacleWithGripper" and not set(words) & {"check", "step", "chain"}:
        return None  # "first remove the obstacle, then reach": the action, not a removal
    targets = _targets(words, Mentions(words, mentions, m.conditions, m.things), tree, skip=set(range(*span)))
    obstacle_only = all(t.get("name") == "RemoveObstacleWithGripper" for t in targets) and \
        any(t == "obstacle" for _, t in m.things) and not set(words) & {"check", "step", "chain", "action"}
    if not targets or obstacle_only:
        return None  # "get rid of the box": the action that pushes it aside, not a removal
    del rest
    return [{"intent": "remove", "target": t} for t in targets]
def _robust(reader, words: list[str], m: Mentions, tree: Tree | None) -> list[Intent] | None:
    skills = [f.what for f in m.actions]
    steps = {n: s for n, s, _ in _steps(tree)}
    for target in _targets(words, Mentions(words), tree):
        if "step" in target and steps.get(target["step"]):
            skills.append(steps[target["step"]])
    if not skills:
        return None
    intents = []
    for skill in dict.fromkeys(skills):
        condition = _achieved(reader, skill)
        if condition is None:
            return None  # nothing to check that it worked ("make lifting reliable")
        intents.append({"intent": "add_chain", "condition": condition, "actions": [skill], "at": None,
                        "replace": {"name": skill}})
    return intents


def _check(reader, words: list[str], m: Mentions, tree: Tree | None, situation) -> list[Intent] | None:
    at, _, start_said, anchors = _position(words, m, set())
    in_conditions = {i for f in m.conditions for i in range(f.start, f.end)}
    actions_said = [(k, f) for k, f in enumerate(m.actions)
                    if k not in anchors and words[f.start] not in _CHECK_HEADS and f.start not in in_conditions]
    actions_said = [(k, f) for n, (k, f) in enumerate(actions_said) if f.what not in {g.what for _, g in actions_said[:n]}]
    if m.conditions:
        condition = m.conditions[0].what
        actions = [f.what for _, f in actions_said]
        achieved = _achieved(reader, actions[0]) if actions else None
        about = reader.registry.spec(achieved).lexicon.about if achieved else ""
        if achieved and achieved not in {f.what for f in m.conditions} and any(t == about for _, t in m.things):
            condition = achieved  # "if the cup can't be reached because of the box, push the box away"
    else:  # "if the grasp does not work, grasp again", "make sure it puts it back": check that the step worked
        condition = _achieved(reader, m.actions[0].what)
        if condition is None:
            return None
        actions = [f.what for _, f in actions_said][-1:]
    if not actions:
        achiever = next((s.id for s in reader.registry.actions() if condition in s.achieves), None)
        if achiever is None:
            return None
        actions = [achiever]
    intent: Intent = {"intent": "add_chain", "condition": condition, "actions": actions, "at": at, "replace": None,
                      "_start": start_said}
    return [intent]


def _move(reader, words: list[str], m: Mentions, tree: Tree | None) -> list[Intent] | None:
    said = set(words)
    if said & _ADDING or "again" in said:
        return None
    existing = [(k, f) for k, f in enumerate(m.actions) if _in_tree(f.what, tree)]
    swap = said & {"swap", "switch", "swop", "exchange", "flip"}
    numbers = [t["step"] for t in _targets(words, Mentions(words), tree) if "step" in t]
    steps = {n: s for n, s, _ in _steps(tree)}
    if swap and len(numbers) < 2:
        numbers = [number_at(words, i) for i in range(len(words)) if number_at(words, i) is not None][:2]
    if swap and len(numbers) == 2 and all(steps.get(n) for n in numbers):
        low, high = sorted(numbers)
        return [{"intent": "move", "target": {"step": high}, "at": {"before": steps[low]}}]
    explicit, _, _, _ = _position(words, m, set())
    nudge = None if explicit and "index" in explicit and not find_phrase(words, [("by",)]) else _nudge(words, numbers, existing, steps)
    if nudge is not None:
        return nudge
    if swap and len(existing) >= 2:
        (_, a), (_, b) = existing[:2]
        order = {s: n for n, s, _ in _steps(tree)}
        side = "after" if order.get(a.what, 0) < order.get(b.what, 0) else "before"
        return [{"intent": "move", "target": {"name": a.what}, "at": {side: b.what}}]
    at, said_at, start_said, anchors = _position(words, m, set())
    if not said_at:
        return None
    movers = [f for k, f in existing if k not in anchors]
    last = find_phrase(words, [("last", "step"), ("last", "one"), ("final", "step")])
    number_target = next((step_number(words, i) for i in range(len(words)) if step_number(words, i)
                          and not (at and at.get("index") == step_number(words, i))), None)
    if last and not movers:
        return [{"intent": "move", "target": {"last": True}, "at": at}]
    if not movers and not (said & _MOVE and number_target):
        return None
    if said & (_ADDING | {"a", "an", "stick", "slip", "pop"}) and not said & _MOVE:
        return None  # "stick an inspect in before the place" adds one more; "put inspect before lift" moves it
    if not (said & _MOVE) and not movers:
        return None
    if movers and not (said & _MOVE) and len([f for f in m.actions if not _in_tree(f.what, tree)]) > 0:
        return None
    target = {"name": movers[0].what} if movers else {"step": number_target}
    return [{"intent": "move", "target": target, "at": _moved_to(at, target, tree)}]


def _moved_to(at: Intent | None, target: Intent, tree: Tree | None) -> Intent | None:
    """ "move step 5 after step 6": after the step that is 6 now, not at index 7 of a list that loses one."""
    if not at or "_step" not in at:
        return at
    steps = {n: s for n, s, _ in _steps(tree)}
    skill = steps.get(at["_step"])
    if skill and target != {"step": at["_step"]} and target != {"name": skill}:
        return {at["_side"]: skill}
    return {"index": at["index"]}


def _nudge(words: list[str], numbers: list[int], existing, steps: dict) -> list[Intent] | None:
    """ "move step four up by one", "the place step one up": a step one place earlier or later."""
    said = set(words)
    if not said & {"up", "down", "earlier", "later", "forward", "back", "backward"} or not said & {"one", "1", "place", "step"}:
        return None
    numbers = [n for i, n in enumerate(numbers)]
    if numbers and not (existing and find_phrase(words, [("one", "up"), ("one", "down"), ("by", "one"), ("by", "1"), ("up", "one"), ("down", "one")]) and len(numbers) == 1 and not find_phrase(words, [("step",)])):
        number, target = numbers[0], {"step": numbers[0]}
    elif existing:
        skill = existing[0][1].what
        number = next((n for n, s in steps.items() if s == skill), None)
        target = {"name": skill}
    else:
        return None
    if number is None:
        return None
    earlier = bool(said & {"up", "earlier", "forward"})
    return [{"intent": "move", "target": target, "at": {"index": number - 1 if earlier else number + 1}}]


def _add(reader, words: list[str], m: Mentions, situation, before: list[Intent]) -> list[Intent] | None:
    at, said_at, start_said, anchors = _position(words, m, set())
    skills = [f.what for k, f in enumerate(m.actions) if k not in anchors]
    if not skills and anchors and words and words[0] in ("after", "then", "afterwards", "next"):
        at, skills = None, [f.what for f in m.actions]  # "after, take it": the next step, not a place
    if not skills and len(m.conditions) == 1 and m.conditions[0].holds and not set(words) & (_CHECK_HEADS | {"is", "are"}):
        # "first the obstacle away": the state to bring about, so the step that brings it about
        achiever = next((s.id for s in reader.registry.actions() if m.conditions[0].what in s.achieves), None)
        skills = [achiever] if achiever else []
    if not skills:
        return None
    if "pick" in words and "up" in words and skills.count("LiftObjectFromTableWithArm") and "GraspObjectWithGripper" not in skills:
        k = skills.index("LiftObjectFromTableWithArm")
        if not any(i.get("skill") == "GraspObjectWithGripper" for i in before):
            skills.insert(k, "GraspObjectWithGripper")  # to pick something up is to grasp it, then lift it
    out = []
    for skill in skills:
        out.append({"intent": "add_action", "skill": skill, "at": at, "_start": start_said})
    return out


# -- the line --------------------------------------------------------------------------------


def _removals_by_name(intents: list[Intent], tree: Tree | None) -> list[Intent]:
    """ "remove steps 2 and 3": once step 2 goes, step 3 is another step; name them, or go from the last."""
    by_step = [i for i in intents if i["intent"] == "remove" and "step" in i["target"]]
    if len(by_step) < 2:
        return intents
    steps = {n: s for n, s, node in _steps(tree) if not is_chain(node)}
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


def tidy(reader, intents: list[Intent], tree: Tree | None, situation) -> list[Intent]:
    """The placement rules over the whole line (see `tolerant`)."""
    intents = _removals_by_name(intents, tree)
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
                at = {side: value.split(":", 1)[1]}
            if kind == "add_chain" and intent.get("replace") is None and len(intent["actions"]) == 1:
                only = intent["actions"][0]
                if _in_tree(only, tree) and _achieved(reader, only) == intent["condition"] and at is None:
                    intent["replace"] = {"name": only}
            if intent.get("replace") is None:
                if failed and (at is None or start_said):
                    at = {"before": failed}
                elif at is None and previous is not None and previous.get("at") is not None and previous["intent"] in ("add_action", "add_chain"):
                    prev_at = previous["at"]
                    last = previous.get("skill") or (previous.get("actions") or [None])[-1]
                    at = {"index": prev_at["index"] + 1} if "index" in prev_at else ({"before": prev_at["before"]} if "before" in prev_at else {"after": last})
                elif at is None and kind == "add_chain":
                    needer = _needed_by(reader, intent["condition"], tree)
                    if needer:
                        at = {"before": needer}
            if at is not None and previous is not None and previous.get("at") == at and "index" in at and \
                    previous["intent"] == "add_action" and kind == "add_action":
                at = {"index": at["index"] + 1}  # "add A and B at position 5": B goes after A
            intent["at"] = at
        if failed and kind == "add_action" and intent.get("skill") == failed and out and intent.get("at") == {"before": failed}:
            continue  # "remove the block, then you can reach": the reach is the step that failed, already there
        if intent not in out or kind in ("undo", "redo", "add_action"):
            out.append(intent)
        if kind in ("add_action", "add_chain"):
            previous = intent
    return out
