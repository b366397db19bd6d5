"""The dialogue: a caregiver's words in, tree edits and replies out.

`language/` is what the words mean (grammar, parser, intents, understanding);
`speech/` is hearing and speaking (audio, recognisers, the decision from a
hypothesis, spoken replies); `manager` is the dialogue as a state machine;
`transcript` reads and replays transcripts; `session` is the wiring the
command line, the demo and the tests share (`SessionOptions`,
`run_transcript`); `demo/` holds the demo's transcripts (package data).
`language` never imports `speech`.
"""
