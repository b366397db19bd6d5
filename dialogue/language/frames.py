"""Edits from a clause's mentions: a goal, a check, a robust step, a removal, a move, or steps to add.

`read_edit` decides which frame a clause is by the words that make each
("done when", "if ... otherwise", "more reliable", "get rid of", "swap",
"before reaching"), then fills it from the mentions (where things go is
`places`; how clauses join is `clauses`).
"""

from __future__ import annotations

from typing import Any

from btuf.model import Tree

from . import places
from .mentions import Mentions, step_number
from .places import achieves, find_position, find_targets, in_tree, top_steps
from .words import find_phrase, number_at

__all__ = ["read_edit", "is_goal", "failing", "CHECK_HEADS", "VOCABULARY"]

Intent = dict[str, Any]

_GOAL_HEADS = {"done", "finished", "finish", "complete", "completed", "ready", "successful", "success",
               "succeeded", "achieved", "accomplished", "stop", "stops", "end", "ends", "finishes"}
GOAL_WORDS = {"goal", "aim", "until", "objective", "endpoint", "criteria", "criterion", "completion"}
_GOAL_LINKS = {"when", "once", "if", "after", "as", "until", "whenever", "means", "soon"}
CHECK_HEADS = {"if", "unless", "when", "always", "check", "checking", "verify", "ensure", "whether", "case", "whenever",
                "otherwise", "else", "confirm", "chk"}
_ROBUST = {"double", "robust", "reliable", "reliably", "dependable", "safer", "robustify", "stronger",
           "strong", "sturdier", "surer", "resilient", "foolproof", "failsafe", "robustly", "sure", "reliabler"}
_REMOVE = [("discontinue",), ("not", "needed"), ("unnecessary",), ("not", "necessary"), ("no", "longer", "needed"), ("get", "rid", "of"), ("take", "out"), ("leave", "out"), ("cut", "out"), ("do", "not", "need"),
           ("no", "need", "for"), ("no", "need", "to"), ("not", "need"), ("need", "not"), ("remove",), ("delete",),
           ("drop",), ("skip",), ("erase",), ("scrap",), ("kill",), ("lose",), ("ditch",), ("cut",), ("without",),
           ("take", "away"), ("forget",), ("bin",), ("do", "not", "want"), ("not", "want"), ("no", "more")]
_MOVE = {"move", "shift", "swap", "switch", "swop", "exchange", "reorder", "rearrange", "bump", "relocate", "shunt",
         "reposition"}


_FAILING = [("not", "work"), ("does", "not", "work"), ("did", "not", "work"), ("fails",), ("failed",), ("fail",),
            ("not", "working"), ("goes", "wrong"), ("misses",), ("missed",), ("drops",), ("dropped",), ("slips",),
            ("not", "properly"), ("not", "right"), ("not", "good"), ("is", "not"), ("has", "not"), ("does", "not"),
            ("did", "not"), ("can", "not"), ("could", "not"), ("unsuccessful",), ("fumbles",), ("fumbled",), ("loses",),
            ("messes", "up"), ("screws", "up"), ("no", "good"), ("unable",), ("miss",), ("drop",), ("slip",)]
_WORKED = {"worked", "works", "succeeded", "succeeds", "success", "happened", "went", "fumbles", "fumbled", "loses",
           "lost", "fumble"}
_ADDING = {"add", "insert", "include", "append", "slip", "another", "extra", "new", "also", "additional"}

VOCABULARY = (_GOAL_HEADS | _GOAL_LINKS | CHECK_HEADS | _ROBUST | _MOVE | places.VOCABULARY
              | {w for p in _REMOVE for w in p} | {w for p in _FAILING for w in p} | _WORKED
              | {"add", "insert", "include", "append", "step", "steps", "sure", "make", "more"})


def failing(words: list[str], m: Mentions) -> bool:
    """ "if the grasp does not work": a step said to fail, so a check that it worked."""
    return bool(m.actions) and bool(set(words) & {"if", "when", "unless", "whenever", "case"}) and find_phrase(words, _FAILING) is not None


def read_edit(reader, words: list[str], tree: Tree | None, situation, before: list[Intent], alone: bool = False) -> list[Intent] | None:
    """The edit intents one clause holds, or None when it holds nothing BTUF can do."""
    m = reader.lexicons.read(words)
    said = set(words)
    goal_removal = _remove_goal(words)
    if goal_removal is not None:
        return goal_removal
    if "until" in words and not said & _GOAL_HEADS and any(f.start < words.index("until") for f in m.actions):
        # "keep trying to grab it until it holds it": the step, retried until it worked
        return _robust(reader, words[:words.index("until")], reader.lexicons.read(words[:words.index("until")]), tree)
    if is_goal(words, m):
        return _goal(reader, words, m)
    if m.conditions and said & (CHECK_HEADS | {"sure"}) and not said & {"check", "chain", "step"} - {"check"} \
            and not find_phrase(words, [("the", "check"), ("check", "step"), ("the", "obstacle", "check")]):
        return _check(reader, words, m, tree, situation)
    removal = _removal(words, m, tree)
    if removal is not None:
        return removal
    if (said & _ROBUST or (said & {"retry", "retries"} and said & {"add", "with", "to"})) and \
            not (m.conditions and said & {"if", "unless", "check"}):
        return _robust(reader, words, m, tree)
    if (m.conditions or failing(words, m) or (m.actions and said & ({"sure", "ensure", "verify"} | _WORKED))) and \
            said & (CHECK_HEADS | {"sure"}):
        return _check(reader, words, m, tree, situation)
    moved = _move(reader, words, m, tree)
    if moved is not None:
        return moved
    if situation.failed_step and not m.actions and len(m.conditions) == 1 and not m.conditions[0].holds and alone:
        return _check(reader, words, m, tree, situation)  # the failure waits, and "the box is in the way": check for it
    return _add(reader, words, m, tree, before)


def is_goal(words: list[str], m: Mentions) -> bool:
    if not (m.conditions or m.actions):
        return False
    said = set(words)
    if said & GOAL_WORDS:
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
    said_while = words.index("while") if "while" in words else len(words)  # "... while it is up in the air" describes
    found: list[tuple[int, str, bool]] = [(f.start, f.what, f.holds) for f in m.conditions if f.end <= said_while]
    covered = {i for f in m.conditions for i in range(f.start, f.end)}
    for f in m.actions:
        if f.start in covered or f.start > said_while:
            continue
        achieved = achieves(reader, f.what)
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
    for lead in (("do", "not"), ("no",), ("stop",), ("never",)):  # "don't inspect it", "no inspecting": not that step
        if tuple(words[:len(lead)]) == lead and len(words) > len(lead) and \
                (lead not in (("stop",), ("no",)) or words[1].endswith("ing")):
            return 0, len(lead)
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
    _, _, _, anchors = find_position(words, m)
    m = Mentions(words, [f for k, f in enumerate(m.actions) if k not in anchors], m.conditions, m.things)
    rest = words[span[1]:] + words[:span[0]]
    phrase_words = {i for p in _REMOVE for i in range(len(words)) if tuple(words[i:i + len(p)]) == p for i in range(i, i + len(p))}
    mentions = [f for f in m.actions if not (f.start <= span[0] < f.end) and not (f.start in phrase_words and f.how == "verb")]
    after = [f for f in m.actions if f.start >= span[1]]
    if after and after[0].what == "RemoveObstacleWithGripper" and not set(words) & {"check", "step", "chain"}:
        return None  # "first remove the obstacle, then reach": the action, not a removal
    targets = find_targets(words, Mentions(words, mentions, m.conditions, m.things), tree, skip=set(range(*span)))
    obstacle_only = all(t.get("name") == "RemoveObstacleWithGripper" for t in targets) and \
        any(t == "obstacle" for _, t in m.things) and not set(words) & {"check", "step", "chain", "action"}
    if not targets or obstacle_only:
        return None  # "get rid of the box": the action that pushes it aside, not a removal
    del rest
    return [{"intent": "remove", "target": t} for t in targets]
def _robust(reader, words: list[str], m: Mentions, tree: Tree | None) -> list[Intent] | None:
    skills = [f.what for f in m.actions]
    steps = {n: s for n, s, _ in top_steps(tree)}
    for target in find_targets(words, Mentions(words), tree):
        if "step" in target and steps.get(target["step"]):
            skills.append(steps[target["step"]])
    if not skills:
        return None
    intents = []
    for skill in dict.fromkeys(skills):
        condition = achieves(reader, skill)
        if condition is None:
            return None  # nothing to check that it worked ("make lifting reliable")
        intents.append({"intent": "add_chain", "condition": condition, "actions": [skill], "at": None,
                        "replace": {"name": skill}})
    return intents


def _check(reader, words: list[str], m: Mentions, tree: Tree | None, situation) -> list[Intent] | None:
    at, _, start_said, anchors = find_position(words, m)
    in_conditions = {i for f in m.conditions for i in range(f.start, f.end)}
    actions_said = [(k, f) for k, f in enumerate(m.actions)
                    if k not in anchors and words[f.start] not in CHECK_HEADS and f.start not in in_conditions]
    actions_said = [(k, f) for n, (k, f) in enumerate(actions_said) if f.what not in {g.what for _, g in actions_said[:n]}]
    if m.conditions:
        condition = m.conditions[0].what
        actions = [f.what for _, f in actions_said]
        achieved = achieves(reader, actions[0]) if actions else None
        about = reader.registry.spec(achieved).lexicon.about if achieved else ""
        if achieved and achieved not in {f.what for f in m.conditions} and any(t == about for _, t in m.things):
            condition = achieved  # "if the cup can't be reached because of the box, push the box away"
    else:  # "if the grasp does not work, grasp again", "make sure it puts it back": check that the step worked
        condition = achieves(reader, m.actions[0].what)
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
    existing = [(k, f) for k, f in enumerate(m.actions) if in_tree(f.what, tree)]
    swap = said & {"swap", "switch", "swop", "exchange", "flip"}
    numbers = [t["step"] for t in find_targets(words, Mentions(words), tree) if "step" in t]
    steps = {n: s for n, s, _ in top_steps(tree)}
    if swap and len(numbers) < 2 and find_phrase(words, [("last", "two"), ("last", "2")]) and len(steps) >= 2:
        numbers = sorted(steps)[-2:]  # "swap the last two steps"
    if swap and len(numbers) < 2:
        numbers = [number_at(words, i) for i in range(len(words)) if number_at(words, i) is not None][:2]
    if swap and len(numbers) == 2 and all(steps.get(n) for n in numbers):
        low, high = sorted(numbers)
        return [{"intent": "move", "target": {"step": high}, "at": {"before": steps[low]}}]
    at, said_at, start_said, anchors = find_position(words, m)
    nudge = None if at and not find_phrase(words, [("by",)]) else _nudge(words, numbers, existing, steps)
    if nudge is not None:
        return nudge
    if swap and len(existing) >= 2:
        (_, a), (_, b) = existing[:2]
        order = {s: n for n, s, _ in top_steps(tree)}
        side = "after" if order.get(a.what, 0) < order.get(b.what, 0) else "before"
        return [{"intent": "move", "target": {"name": a.what}, "at": {side: b.what}}]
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
    if movers and not (said & _MOVE) and len([f for f in m.actions if not in_tree(f.what, tree)]) > 0:
        return None
    if movers and not said & (_MOVE | {"put", "do", "have", "place", "order", "sequence", "earlier", "later", "be", "is",
                                       "comes", "come", "goes"}) and \
            movers[0].how == "verb" and words[movers[0].start] in _BASE_FORMS(reader, movers[0]):
        return None  # "before lifting, inspect the cup": an order to do it there, one more step
    target = {"name": movers[0].what} if movers else {"step": number_target}
    return [{"intent": "move", "target": target, "at": _moved_to(at, target, tree)}]


def _BASE_FORMS(reader, found) -> set[str]:
    """The plain verb a mention may begin with ("inspect", "grab"), not "inspecting" or "the inspect step"."""
    return {first for rest, forms_of, skill in reader.lexicons.verbs if skill == found.what for first in forms_of
            if not first.endswith(("ing", "ed", "s"))}


def _moved_to(at: Intent | None, target: Intent, tree: Tree | None) -> Intent | None:
    """ "move step 5 after step 6": after the step that is 6 now, not at index 7 of a list that loses one."""
    if not at or "_step" not in at:
        return at
    steps = {n: s for n, s, _ in top_steps(tree)}
    skill = steps.get(at["_step"])
    if skill and target != {"step": at["_step"]} and target != {"name": skill}:
        return {at["_side"]: skill}
    return {"index": at["index"]}


def _nudge(words: list[str], numbers: list[int], existing, steps: dict) -> list[Intent] | None:
    """ "move step four up by one", "the place step one up": a step one place earlier or later."""
    said = set(words)
    if not said & {"up", "down", "earlier", "later", "forward", "back", "backward"} or not said & {"one", "1", "place", "step"}:
        return None
    amount = find_phrase(words, [("one", "up"), ("one", "down"), ("by", "one"), ("by", "1"), ("up", "one"), ("down", "one")])
    if numbers and not (existing and amount and len(numbers) == 1):  # "the place step one up": one is how far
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


def _add(reader, words: list[str], m: Mentions, tree: Tree | None, before: list[Intent]) -> list[Intent] | None:
    at, said_at, start_said, anchors = find_position(words, m)
    said_while = words.index("while") if "while" in words else len(words)
    # "it can't reach because of the box": what it failed to do, not a step to add
    anchors = anchors | {k for k, f in enumerate(m.actions) if set(words[max(0, f.start - 3):f.start]) & {"not", "never", "unable"}}
    if any(f.start < said_while for f in m.actions):  # "look at it while you are holding it up": one step, described
        anchors = anchors | {k for k, f in enumerate(m.actions) if f.start > said_while}
    skills = [f.what for k, f in enumerate(m.actions) if k not in anchors]
    if not skills and anchors and words and words[0] in ("after", "then", "afterwards", "next"):
        at, skills = None, [f.what for f in m.actions]  # "after, take it": the next step, not a place
    if not skills and len(m.conditions) == 1 and m.conditions[0].holds and not set(words) & (CHECK_HEADS | {"is", "are"}):
        # "first the obstacle away": the state to bring about, so the step that brings it about
        achiever = next((s.id for s in reader.registry.actions() if m.conditions[0].what in s.achieves), None)
        skills = [achiever] if achiever else []
    if not skills or (words[0] in ("with", "where", "which") and not any(f.how == "verb" for f in m.actions)):
        return None  # "..., with the beaker on the table": how things are, not a step
    if not set(words) & {"again", "twice", "another", "more", "extra"}:
        skills = [s for k, s in enumerate(skills) if k == 0 or s != skills[k - 1]]  # "a reset so it goes back to rest": one
    if "pick" in words and "up" in words and skills.count("LiftObjectFromTableWithArm") and "GraspObjectWithGripper" not in skills:
        k = skills.index("LiftObjectFromTableWithArm")
        if not any(i.get("skill") == "GraspObjectWithGripper" for i in before) and not in_tree("GraspObjectWithGripper", tree):
            skills.insert(k, "GraspObjectWithGripper")  # to pick something up is to grasp it, then lift it
    out = []
    for skill in skills:
        out.append({"intent": "add_action", "skill": skill, "at": at, "_start": start_said})
    return out
