"""BTUF core: the behaviour-tree model, its edits, files, pictures and runs.

The core knows nothing of PyBullet, audio or the command line: the robot side
lives in `skills`, the language side in `dialogue`, the command in `btuf_cli`.
"""

from .bundle import Bundle, BundleError, MissingSkills, Provenance, make_bundle, read_bundle, read_bundle_file
from .diff import NodeChange, TreeDiff, diff
from .edits import AddAction, AddAlternative, AddChain, AddCondition, Applied, Move, Remove, apply, apply_all
from .errors import (
    AmbiguousTarget,
    BTUFError,
    EditError,
    HistoryError,
    InvalidTree,
    NoSuchTarget,
    RunError,
    StoreError,
    TreeFileError,
    UnknownSkill,
    WrongSkillKind,
)
from .execution import NullWorld, RunReport, Runner, build
from .expert import AddNode, MoveNode, RemoveNode, Unwrap, Wrap
from .files import dumps, load, loads, save
from .history import History
from .journal import Journal
from .model import Kind, Mode, Node, Role, Tree, new_tree
from .registry import SkillKind, SkillRegistry, SkillSpec
from .pictures import render, text_tree, to_dot
from .store import TreeStore
from .teaching_history import Change, RunSummary, TeachingHistory, run_record
from .targets import After, Alternative, Before, Condition, Index, Last, Named, NodeRef, Step
from .validate import check_tree

__version__ = "0.1.0"

__all__ = [
    # model
    "Tree", "Node", "Kind", "Role", "Mode", "new_tree",
    # edits and where they go
    "AddAction", "AddCondition", "AddChain", "Remove", "Move", "AddAlternative", "Applied", "apply", "apply_all",
    "AddNode", "Wrap", "Unwrap", "MoveNode", "RemoveNode",
    "Step", "Condition", "Alternative", "Named", "Last", "NodeRef", "Index", "Before", "After",
    # sessions and files
    "History", "Journal", "TreeStore", "load", "loads", "save", "dumps", "check_tree",
    # what changed, and why
    "diff", "TreeDiff", "NodeChange", "TeachingHistory", "Change", "RunSummary", "run_record",
    # sharing
    "make_bundle", "read_bundle", "read_bundle_file", "Bundle", "Provenance",
    # skills, pictures, runs
    "SkillRegistry", "SkillSpec", "SkillKind", "render", "text_tree", "to_dot", "Runner", "RunReport", "NullWorld", "build",
    # errors
    "BTUFError", "EditError", "NoSuchTarget", "AmbiguousTarget", "WrongSkillKind", "UnknownSkill", "InvalidTree",
    "TreeFileError", "HistoryError", "StoreError", "RunError", "BundleError", "MissingSkills",
]
