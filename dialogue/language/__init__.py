"""The language side of the dialogue: what people type or say, and what it means.

The grammar source (`grammars/btuf.jsgf`) is read into node types and parsed;
slots are filled from the skill manifest and the tree store; the interpreter
turns a parse into intents; understanding normalises, corrects and snaps text
before parsing. Nothing here imports the speech side.
"""
