"""BTUF's language as data: the grammar source `btuf.jsgf` and the enrolment sentences `enrolment.txt`.

No code lives here; the package exists so the files ship in the wheel and
are found with `importlib.resources.files("grammars")` (README.md here says
what each file is; `dialogue/language/` reads the grammar).
"""
