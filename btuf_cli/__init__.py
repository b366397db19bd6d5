"""The `btuf` command line: parses arguments, builds core and dialogue objects, calls one function, prints.

One module per family of commands: `trees` (check, show, run), `manifest`
(skills), `language` (parse, grammar), `conversation` (chat, voice, with the
reading and listening threads), `replay` (replay, transcribe), `demo`, and
`enrol`. `common` holds the exit codes, the shared options and how the
registry and tree store are built; `main` builds the parser and turns errors
into one line. Session wiring lives in `dialogue.session`, not here, and
nothing outside this package imports it.
"""
