"""BTUF core: the behaviour-tree model, its edits, files, pictures and runs.

The core knows nothing of PyBullet, audio or the command line: the robot side
lives in `skills`, the language side in `dialogue`, the command in `btuf_cli`.
"""

from .btcpp import from_xml, models_xml, to_xml
from .bundle import Bundle, BundleError, MissingSkills, Provenance, make_bundle, read_bundle, read_bundle_file
from .diff import NodeChange, TreeDiff, diff
from .edits import AddAction, AddAlternative, AddChain, AddCondition, Applied, Move, Remove, apply, apply_all
from .errors import (
    AmbiguousTarget,
    BTUFError,
    EditError,
    HistoryError,
    InvalidName,
    InvalidTree,
    JournalDamaged,
    NameTaken,
    NoSuchTarget,
    OutputError,
    RunError,
    SessionError,
    SessionLocked,
    StoreError,
    TreeFileError,
    UnknownSkill,
    WriteFailed,
    WriteRefused,
    WrongSkillKind,
    XMLTreeError,
)
from .execution import NullWorld, RunReport, Runner, build
from .expert import AddNode, MoveNode, RemoveNode, Unwrap, Wrap
from .files import dumps, load, loads, save
from .history import History
from .journal import Journal, repair
from .lock import SessionLock, lock_session
from .model import MAX_NAME_LENGTH, Kind, Mode, Node, Role, Tree, check_tree_name, new_tree
from .names import printable, session_folder, session_name
from .owned import OwnedFolder
from .registry import SkillKind, SkillRegistry, SkillSpec
from .pictures import render, text_tree, to_dot
from .safe_files import write_crash_log, write_regular_file
from .session import Session, open_session
from .store import TreeStore
from .teaching_history import Change, RunSummary, TeachingHistory, run_record
from .targets import After, Alternative, Before, Condition, Index, Last, Named, NodeRef, Step
from .validate import check_tree, tree_warnings

from .version import __version__

__all__ = [
    # model
    "Tree", "Node", "Kind", "Role", "Mode", "new_tree", "check_tree_name", "MAX_NAME_LENGTH",
    # edits and where they go
    "AddAction", "AddCondition", "AddChain", "Remove", "Move", "AddAlternative", "Applied", "apply", "apply_all",
    "AddNode", "Wrap", "Unwrap", "MoveNode", "RemoveNode",
    "Step", "Condition", "Alternative", "Named", "Last", "NodeRef", "Index", "Before", "After",
    # sessions and files
    "History", "Journal", "repair", "lock_session", "SessionLock", "open_session", "Session", "TreeStore", "load", "loads", "save", "dumps",
    "check_tree", "tree_warnings",
    # safe files and names
    "OwnedFolder", "write_regular_file", "write_crash_log", "session_name", "session_folder", "printable",
    # BehaviorTree.CPP v4 XML
    "to_xml", "from_xml", "models_xml",
    # what changed, and why
    "diff", "TreeDiff", "NodeChange", "TeachingHistory", "Change", "RunSummary", "run_record",
    # sharing
    "make_bundle", "read_bundle", "read_bundle_file", "Bundle", "Provenance",
    # skills, pictures, runs
    "SkillRegistry", "SkillSpec", "SkillKind", "render", "text_tree", "to_dot", "Runner", "RunReport", "NullWorld", "build",
    # errors
    "BTUFError", "EditError", "NoSuchTarget", "AmbiguousTarget", "WrongSkillKind", "UnknownSkill", "InvalidTree",
    "TreeFileError", "XMLTreeError", "HistoryError", "StoreError", "NameTaken", "InvalidName", "SessionError",
    "SessionLocked", "JournalDamaged", "OutputError", "WriteRefused", "WriteFailed", "RunError", "BundleError",
    "MissingSkills",
]
