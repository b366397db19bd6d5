"""The core knows nothing of PyBullet, audio, the command line, skills or dialogue."""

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
