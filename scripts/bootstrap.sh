#!/usr/bin/env bash
# Set up everything BTUF needs on a fresh machine: the Debian packages for
# pictures (Graphviz), speech (espeak-ng, PortAudio), enrolment (sphinxtrain) and the view's browser tests (chromium), and a .venv with BTUF installed
# editable with its dev extras. Safe to run again: it only does what is missing.
set -euo pipefail
cd "$(dirname "$0")/.."

PYTHON=${PYTHON:-python3}
VENV=.venv

missing=()
command -v dot >/dev/null 2>&1 || missing+=(graphviz)
command -v espeak-ng >/dev/null 2>&1 || missing+=(espeak-ng)
# PortAudio, for the microphone (btuf voice); without it BTUF says so and takes typing.
{ ldconfig -p 2>/dev/null | grep -q libportaudio.so.2; } || missing+=(libportaudio2)
# sphinxtrain's tools, for adapting the recogniser to a speaker (btuf enrol); listening does not need them.
command -v sphinx_fe >/dev/null 2>&1 || missing+=(sphinxbase-utils)
command -v pocketsphinx_mdef_convert >/dev/null 2>&1 || missing+=(pocketsphinx)
[ -x /usr/lib/sphinxtrain/bw ] || missing+=(sphinxtrain)
# A headless browser and its driver, for the live view's browser tests; the view itself needs no browser here.
command -v chromium >/dev/null 2>&1 || missing+=(chromium)
command -v chromedriver >/dev/null 2>&1 || missing+=(chromium-driver)
if [ ${#missing[@]} -gt 0 ]; then
  if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then
    echo "bootstrap: installing ${missing[*]} from Debian"
    DEBIAN_FRONTEND=noninteractive apt-get update -qq >/dev/null
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${missing[@]}" >/dev/null
  else
    echo "bootstrap: ${missing[*]} missing; BTUF works without them (no pictures, speech, microphone, enrolment or browser tests)."
    echo "bootstrap: to get them, run: sudo apt-get install -y ${missing[*]}"
  fi
fi

if [ ! -x "$VENV/bin/python" ]; then
  echo "bootstrap: creating $VENV"
  "$PYTHON" -m venv "$VENV"
fi
# Reinstall only when the project's requirements changed.
stamp="$VENV/.btuf-installed"
if [ ! -f "$stamp" ] || [ pyproject.toml -nt "$stamp" ]; then
  echo "bootstrap: installing BTUF and its Python packages into $VENV"
  log="$VENV/pip-install.log"
  if ! "$VENV/bin/python" -m pip install -q --disable-pip-version-check -e '.[dev]' >"$log" 2>&1; then
    grep -v "^WARNING: Location" "$log" >&2 || true
    echo "bootstrap: pip install failed (full log in $log)" >&2
    exit 1
  fi
  touch "$stamp"
fi
