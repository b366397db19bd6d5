"""The language side of BTUF: the grammar, understanding, the dialogue manager, transcripts.

`grammar` reads grammars/btuf.jsgf; `vocabulary` fills its slots from the
skill registry and tree store; `intents` gives parses their meaning;
`understanding` is the tolerant parser; `manager` is the dialogue as a state
machine; `transcript` replays sessions; `speaker` speaks replies when it can.
Speech: `audio` reads WAV files, `endpoint` and `microphone` cut utterances
out of audio, `recognition` holds the PocketSphinx and Vosk adapters, and
`listening` turns what was heard into apply, confirm or ask again.
"""
