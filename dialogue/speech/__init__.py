"""The speech side of the dialogue: audio in, recognisers, and spoken replies out.

Audio is read and resampled (`audio`), cut into utterances (`endpoint`,
`microphone`), cleaned of the room's noise (`cleaning`), and decoded by a
recogniser behind one protocol (`recogniser`): PocketSphinx constrained by the
grammar (`pocketsphinx_engine`, with the bundled model and dictionary in
`models`) or Vosk (`vosk_engine`); `recognition.make_recognizer` picks one.
An enrolled person's profile (`profiles`) is a PocketSphinx model adapted to
their voice (`adaptation`). `listening` decides on what was heard (apply,
confirm or ask again). Every tuned number is a field of `thresholds.Thresholds`,
passed in; docs/tuning.md says how each was chosen. Replies are spoken by
`voice_output`. The language side does the understanding; this side only hears.
"""
