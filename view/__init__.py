"""The live view: the session's tree, run and arm in a browser, on 127.0.0.1 only.

`state` holds what the page shows (the tree as rows, each node's status, the
dialogue, the last failure, the latest camera frame) and wakes whoever waits
for a change; `server` serves the page and a Server-Sent Events stream of that
state behind a random token; `png` encodes camera frames and run videos
(animated PNG) with the standard library. The page's own files are in `page/`
and are served by BTUF: no CDN, nothing read from disk by a path the browser
sends. The view only shows: it never changes the session.
"""

from .png import AnimatedPNG, encode_frame, encode_png
from .server import LiveServer
from .state import LiveState, tree_rows

__all__ = ["LiveState", "LiveServer", "tree_rows", "encode_png", "encode_frame", "AnimatedPNG"]
