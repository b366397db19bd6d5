"""The speech side of the dialogue: audio in, recognisers, and spoken replies out.

Audio is read and resampled (`audio`), cut into utterances (`endpoint`,
`microphone`), cleaned of the room's noise (`cleaning`), decoded by a
recogniser constrained by the grammar (`recognition`, `adaptation` for an
enrolled speaker), and decided on (`listening`: apply, confirm or ask again).
Replies are spoken by `voice_output`. The language side does the
understanding; this side only hears.
"""
