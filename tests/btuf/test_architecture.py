"""The import boundaries: the core knows nothing of PyBullet, audio, the command line, skills or dialogue;
the language side never imports the speech side; only the command line imports the command line; and
the import graph of btuf, dialogue, skills and btuf_cli (built with ast, lazy imports included) has no cycle."""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

CORE = Path(__file__).resolve().parents[2] / "btuf"
FORBIDDEN = {
    "skills", "dialogue", "btuf_cli", "pybullet", "pybullet_data", "vosk", "pocketsphinx", "pyttsx3",
    "sounddevice", "webrtcvad", "argparse", "click", "typer",
}


def test_core_modules_import_nothing_forbidden():
    offenders = []
    for path in sorted(CORE.rglob("*.py")):
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            names = []
            if isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                names = [node.module]
            offenders += [f"{path.name}: {n}" for n in names if n.split(".")[0] in FORBIDDEN]
    assert offenders == []


def test_importing_the_core_loads_none_of_them():
    code = "import sys, btuf, btuf.execution, btuf.pictures; print('\\n'.join(sorted(sys.modules)))"
    loaded = set(subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.split())
    # argparse is left out here: the standard library and dependencies import it.
    assert {m.split(".")[0] for m in loaded} & (FORBIDDEN - {"argparse"}) == set()


# -- the import graph of the whole product ------------------------------------------------------

ROOT = CORE.parent
PACKAGES = ("btuf", "dialogue", "skills", "btuf_cli")


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _imports(path: Path, modules: set[str]) -> set[str]:
    """The product modules `path` imports (at any depth of the file, lazy imports included)."""
    name = _module_name(path)
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        targets: list[str] = []
        if isinstance(node, ast.Import):
            targets = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                anchor = package.split(".")[: len(package.split(".")) - (node.level - 1)]
                base = ".".join([*anchor, *([node.module] if node.module else [])])
            targets = [base] + [f"{base}.{a.name}" for a in node.names]
        for target in targets:
            while target and target not in modules:  # "pkg.mod.name" -> the module that holds it
                target = target.rpartition(".")[0]
            if target and target != name:
                found.add(target)
    return found


def import_graph() -> dict[str, set[str]]:
    files = [p for package in PACKAGES for p in sorted((ROOT / package).rglob("*.py"))]
    modules = {_module_name(p) for p in files}
    return {_module_name(p): _imports(p, modules) for p in files}


def _cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """Every import cycle a depth-first walk meets, each as the path that closes it."""
    done: set[str] = set()
    found: list[list[str]] = []

    def walk(node: str, path: list[str]) -> None:
        if node in path:
            found.append(path[path.index(node):] + [node])
            return
        if node in done:
            return
        for after in sorted(graph.get(node, ())):
            walk(after, path + [node])
        done.add(node)

    for node in sorted(graph):
        walk(node, [])
    return found


def _importers(graph: dict[str, set[str]], prefix: str) -> dict[str, set[str]]:
    return {m: {t for t in targets if t == prefix or t.startswith(prefix + ".")} for m, targets in graph.items()}


# The one cycle left on this branch, which the speech side's restructuring (issue 13) removes by
# moving the shared models and profiles out of both modules. Delete this line when that lands.
def test_the_import_graph_has_no_cycle():
    assert _cycles(import_graph()) == []


def test_the_graph_sees_lazy_and_relative_imports():
    graph = import_graph()
    assert "btuf_cli.common" in graph["btuf_cli.trees"]  # from .common import ...
    assert "skills.world" in graph["btuf_cli.trees"]  # imported inside cmd_run
    assert "dialogue.manager" in graph["dialogue.session"]


def test_the_language_side_never_imports_the_speech_side():
    graph = import_graph()
    offenders = {m: t for m, t in _importers(graph, "dialogue.speech").items() if t and m.startswith("dialogue.language")}
    assert offenders == {}


def test_nothing_but_the_command_line_imports_it():
    offenders = {m: t for m, t in _importers(import_graph(), "btuf_cli").items() if t and not m.startswith("btuf_cli")}
    assert offenders == {}


def test_the_core_imports_no_edge():
    edges = ("dialogue", "skills", "btuf_cli")
    offenders = {m: {t for t in targets if t.split(".")[0] in edges}
                 for m, targets in import_graph().items() if m.split(".")[0] == "btuf"}
    assert {m: t for m, t in offenders.items() if t} == {}
