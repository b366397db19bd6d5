#!/usr/bin/env bash
# Does BTUF work as a user installs it? Build the wheel, install it with its dependencies into a
# fresh virtual environment in a temporary folder, and from another temporary folder, with nothing
# of the checkout on sys.path, run `btuf parse`, `btuf check` on a tree shipped in the wheel, and
# `btuf demo`. Called by `make test` after pytest.
#
# To stay fast, everything is installed from a wheelhouse kept between runs (the build's setuptools
# and every dependency, as wheels); only when it lacks something (the first run on a machine, or a
# new dependency) is it filled from the package index, then the install is tried again.
set -euo pipefail
cd "$(dirname "$0")/.."
checkout=$PWD
PYTHON=${PYTHON:-.venv/bin/python}
started=$SECONDS
scratch=$(mktemp -d "${TMPDIR:-/tmp}/btuf-wheel.XXXXXX")
trap 'rm -rf "$scratch"' EXIT
wheelhouse=${BTUF_WHEELHOUSE:-${XDG_CACHE_HOME:-$HOME/.cache}/btuf/wheelhouse}
mkdir -p "$wheelhouse"
offline=(--disable-pip-version-check --no-index --find-links "$wheelhouse")
say() { echo "wheel check: $*"; }
fail() { echo "wheel check: FAILED: $*" >&2; exit 1; }
log() { cat "$scratch/pip.log" >&2; }

say "building the wheel"
build() { "$PYTHON" -m pip wheel -q "${offline[@]}" --no-deps -w "$scratch/dist" . >"$scratch/pip.log" 2>&1; }
if ! build; then
  say "filling the wheelhouse $wheelhouse with the build's setuptools"
  "$PYTHON" -m pip download -q --disable-pip-version-check -d "$wheelhouse" "setuptools>=68" wheel >"$scratch/pip.log" 2>&1 \
    || { log; fail "could not fetch setuptools"; }
  build || { log; fail "the wheel did not build"; }
fi
wheel=$(ls "$scratch"/dist/btuf-*.whl)
say "built in $((SECONDS - started)) s; installing $(basename "$wheel") into a fresh venv in $scratch"
"$PYTHON" -m venv "$scratch/venv"
venv="$scratch/venv"
install() { "$venv/bin/python" -m pip install -q --no-compile "${offline[@]}" "$wheel" >"$scratch/pip.log" 2>&1; }
if ! install; then
  say "filling the wheelhouse $wheelhouse with BTUF's dependencies (once per machine or new dependency)"
  "$PYTHON" -m pip download -q --disable-pip-version-check -d "$wheelhouse" "$wheel" >"$scratch/pip.log" 2>&1 \
    || { log; fail "could not fetch the dependencies"; }
  rm -f "$wheelhouse"/btuf-*.whl  # only dependencies live there; BTUF is always the wheel just built
  install || { log; fail "the wheel did not install"; }
fi
say "installed in $((SECONDS - started)) s"
mkdir "$scratch/elsewhere"
cd "$scratch/elsewhere"
# Nothing of the checkout may help: no PYTHONPATH, no editable finder, no path inside it.
export -n PYTHONPATH 2>/dev/null || true
unset PYTHONPATH
export XDG_DATA_HOME="$scratch/data" HOME="$scratch/home"
mkdir -p "$HOME"
"$venv/bin/python" - "$checkout" "$venv" <<'PY' || fail "the installed BTUF is not the wheel's"
import importlib, sys
from pathlib import Path
checkout, venv = Path(sys.argv[1]).resolve(), Path(sys.argv[2]).resolve()
leaks = [p for p in sys.path if p and Path(p).resolve().is_relative_to(checkout)]
assert not leaks, f"the checkout is on sys.path: {leaks}"
assert not [f for f in sys.meta_path if "editable" in type(f).__module__.lower()], "an editable finder is installed"
for name in ("btuf", "btuf_cli", "dialogue", "dialogue.language", "dialogue.speech", "skills", "view", "grammars", "trees"):
    where = Path(importlib.import_module(name).__file__).resolve()
    assert where.is_relative_to(venv), f"{name} comes from {where}"
from importlib.resources import files
for page in ("index.html", "app.js", "style.css"):  # the live view's page is package data
    assert (files("view") / "page" / page).is_file(), f"the wheel lacks view/page/{page}"
PY

parsed=$("$venv/bin/btuf" parse "add reach object" --json) || fail "btuf parse exited $?"
"$venv/bin/python" -c 'import json, sys; data = json.loads(sys.argv[1]); assert data["understood"] is True and data["intents"] == [
    {"intent": "add_action", "skill": "ReachObjectWithArm", "at": None}], data' "$parsed" || fail "btuf parse printed $parsed"
say "btuf parse \"add reach object\" --json: $parsed"

tree=$("$venv/bin/python" -c 'from importlib.resources import files; print(files("trees") / "pick_inspect_place_obstacle.yaml")')
checked=$("$venv/bin/btuf" check "$tree") || fail "btuf check $tree exited $?"
say "btuf check (shipped tree): $checked"

say "running the demo"
"$venv/bin/btuf" demo --out "$scratch/demo" >"$scratch/demo.log" 2>&1 || { cat "$scratch/demo.log" >&2; fail "btuf demo exited non-zero"; }
grep -q "phase 1   |    2     4    13" "$scratch/demo.log" && grep -q "phase 2   |    1     5    16" "$scratch/demo.log" \
  || { cat "$scratch/demo.log" >&2; fail "btuf demo did not give AC 2 and 1, TBTN 13 and 16"; }
say "btuf demo: $(grep -E '^phase [12] ' "$scratch/demo.log" | awk -F'|' '{print $1 "AC/turns/TBTN/RC/runs" $2}' | tr -s ' ' | paste -sd ';')"
say "OK in $((SECONDS - started)) s: the wheel installed outside the checkout parses, checks and runs the demo"
