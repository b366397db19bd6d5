"""The thesis's example trees (README.md here lists them), shipped as package data.

No code lives here; the package exists so the files ship in the wheel and
are found with `importlib.resources.files("trees")`, e.g.
`btuf check "$(python -c 'import importlib.resources as r; print(r.files("trees") / "subtask1.yaml")')"`.
"""
