"""The language side of BTUF: the grammar, understanding, the dialogue manager, transcripts.

`grammar` reads grammars/btuf.jsgf; `vocabulary` fills its slots from the
skill registry and tree store; `intents` gives parses their meaning;
`understanding` is the tolerant parser; `manager` is the dialogue as a state
machine; `transcript` replays sessions; `speaker` speaks replies when it can.
`audio` reads WAV files and `recognition` holds the first recogniser
adapter (PocketSphinx on the grammar's JSGF); no command listens yet — voice
sessions arrive with issue 5.
"""
