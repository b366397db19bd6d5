"""The language side of BTUF: grammar, dialogue manager and speech.

Nothing here yet: the dialogue arrives with issue 4 and speech with issue 5.
"""
