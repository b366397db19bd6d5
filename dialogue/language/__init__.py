"""The language side of the dialogue: what people type or say, and what it means.

* `source` — grammars/btuf.jsgf read into node types, and the one `Fold` over them;
* `parser` — a token list parsed into a `Match` tree, or a `ParseFailure` saying where it stopped;
* `exports` — the JSGF grammar, phrase list and words the recognisers take;
* `vocabulary` — the slots (skill names, numbers, tree names), filled from the manifest and the store;
* `grammar` — `Grammar`, the rules and slots as one object (and the names others import from it);
* `text` — `normalise` and the number words;
* `intents` — one frozen value per DESIGN.md §6 intent, and which of them edit the tree;
* `interpreter` — a parse turned into intents;
* `understanding` — a line to intents, tolerantly: normalise, correct, parse, and the one snapper.

Nothing here imports the speech side.
"""
