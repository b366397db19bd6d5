"""The dialogue's answers that only read the session: help and the other fixed answers, the skills, the teaching
history, a tree's summary and picture, and the export of the tree as BehaviorTree.CPP XML (written in the session
folder)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from btuf import OutputError, TeachingHistory, render, to_xml, write_regular_file
from btuf.btcpp import tree_id
from btuf.guided import behaviours, plural, steps_node
from btuf.model import Tree
from btuf.registry import SkillRegistry

from .language.intents import Help, No, Stop, Yes
from .turns import Turn

__all__ = ["HELP", "ANSWERS", "skills_reply", "history_replies", "export_reply", "tree_summary", "draw"]

HELP = (
    "Tell me the steps of the task and I build it as a behaviour tree. For example: "
    "'add free arm, reach object and grasp object', 'insert inspect object at position 4', "
    "'the task is done when the object is placed on the table', "
    "'check if obstacle removed, otherwise remove obstacle', 'remove step 3', 'undo', "
    "'run it', 'stop', 'reset the scene', 'save as pick and place', 'load pick and place', 'show the tree', "
    "'what did I change', 'what can you do'."
)


def skills_reply(registry: SkillRegistry) -> str:
    actions = ", ".join(s.name for s in registry.actions())
    conditions = ", ".join(s.name for s in registry.conditions())
    return f"I can do these actions: {actions}. I can check these conditions: {conditions}."


def history_replies(records: list[dict[str, Any]], registry: SkillRegistry, last: int = 3) -> list[str]:
    """The last few changes taught in a session (from its journal), each with the run it followed and the next."""
    changes = TeachingHistory.from_records(records, registry).last(last)
    if not changes:
        return ["Nothing has been taught in this session yet."]
    replies = [f"The last {plural(len(changes), 'change')} you taught:" if len(changes) > 1
               else "The last change you taught:"]
    for change in changes:
        said = f" ('{change.said}')" if change.canonical and change.said != change.canonical else ""
        after = f", after a run that {change.followed.describe().rstrip('.')}" if change.followed is not None else ""
        then = f"; the next run {change.next_run.describe().rstrip('.')}" if change.next_run is not None else ""
        replies.append(f"{change.number}. {change.edit}{said}{after}{then}.")
    return replies


def export_path(tree: Tree) -> str:
    """Where in the session folder a tree's export goes."""
    return f"export/{tree_id(tree.name)}.xml"


def export_reply(tree: Tree, registry: SkillRegistry, path: Path) -> str:
    """Write `tree` as BehaviorTree.CPP XML at `path` (in the session's export folder), and say where."""
    write_regular_file(path, to_xml(tree, registry).encode("utf-8"))
    return f"Exported the tree as BehaviorTree.CPP XML, which Groot2 opens: {path}."


def tree_summary(tree: Tree, name: str) -> str:
    """'This is NAME: N steps, M nodes.' (`name`: what it was saved or loaded as, else the tree's own name)."""
    steps = len(steps_node(behaviours(tree)[0]).children) if behaviours(tree) else 0
    return f"This is '{name}': {plural(steps, 'step')}, {tree.tbtn} nodes."


# The answers that are always the same (intent type -> reply): out of place or needing no work.
ANSWERS = {Help: HELP, Yes: "There is nothing to confirm.", No: "There is nothing to cancel.", Stop: "Nothing is running."}


def draw(turn: Turn, tree: Tree, registry: SkillRegistry, where: Path, statuses: dict[str, str] | None) -> None:
    """The tree's picture at `where`, named in `turn`; a picture that cannot be written is said, never raised."""
    try:
        picture = render(tree, where, registry, statuses)
    except OutputError as error:  # a full disk: the change is on disk already, so say so and go on
        kept = " (the change was kept in the journal)" if turn.changed else ""
        turn.replies.append(f"I could not draw the tree: {error.message.rstrip('.')}{kept}.")
    else:
        turn.picture = str(picture.image or picture.dot)
        if picture.note:
            turn.replies.append(picture.note)
