"""The live page's server: loopback only, a random token in every path.

`ThreadingHTTPServer` from the standard library, one thread per connection.
The page at `/TOKEN/` opens `/TOKEN/events`, a Server-Sent Events stream that
sends the whole state whenever it changes (a state is a few kilobytes, so
sending it whole keeps every tab and every reconnect simply right). The
browser's own SSE retry reconnects a page left open while BTUF restarts.
Nothing is served from disk by a path the browser gives: the page's three
files are read once from the package, by name. The state is encoded to JSON
once per version, whatever the number of tabs.
"""

from __future__ import annotations

import hmac
import secrets
import socket
import sys
import threading
import time
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from importlib import resources

from .state import LiveState

__all__ = ["LiveServer"]

_PAGE_FILES = {"": ("index.html", "text/html; charset=utf-8"),
               "app.js": ("app.js", "text/javascript; charset=utf-8"),
               "style.css": ("style.css", "text/css; charset=utf-8")}
_HEARTBEAT_SECONDS = 10.0  # a comment line now and then shows a dead connection to the server
# Statuses, lines and frames go to a page at most this often: a --fast run ticks a thousand times a second,
# which no one can see, and each event costs the server and the page. A new tree goes at once.
_MIN_GAP_SECONDS = 0.02


def _page_files() -> dict[str, tuple[bytes, str]]:
    folder = resources.files("view") / "page"
    return {route: ((folder / name).read_bytes(), kind) for route, (name, kind) in _PAGE_FILES.items()}


class _Handler(BaseHTTPRequestHandler):
    server: "_Server"
    protocol_version = "HTTP/1.1"

    def log_message(self, format: str, *args: object) -> None:  # the terminal belongs to the dialogue
        pass

    def do_GET(self) -> None:
        live = self.server.live
        parts = self.path.split("?", 1)[0].split("/")
        if len(parts) < 2 or not hmac.compare_digest(parts[1].encode(), live.token.encode()):
            return self._plain(403, "forbidden")
        if not self._host_ok():
            return self._plain(403, "forbidden")
        route = "/".join(parts[2:])
        if route in live.files:
            body, kind = live.files[route]
            return self._send(200, kind, body)
        if route == "state":
            return self._send(200, "application/json", live.state.encoded()[1])
        if route == "camera.png":
            frame = live.state.frame()
            return self._send(200, "image/png", frame) if frame else self._plain(404, "no camera view yet")
        if route == "events":
            return self._events()
        return self._plain(404, "not found")

    def _host_ok(self) -> bool:
        # A page on another site could otherwise reach this server through DNS rebinding.
        host = (self.headers.get("Host") or "").rsplit(":", 1)[0]
        return host in ("127.0.0.1", "localhost", "[::1]")

    def _send(self, code: int, kind: str, body: bytes) -> None:
        self.send_response(code)
        self.send_header("Content-Type", kind)
        self.send_header("Content-Length", str(len(body)))
        self.send_header("Cache-Control", "no-store")
        self.send_header("X-Content-Type-Options", "nosniff")
        self.end_headers()
        self.wfile.write(body)

    def _plain(self, code: int, text: str) -> None:
        self._send(code, "text/plain; charset=utf-8", text.encode())

    def _events(self) -> None:
        live = self.server.live
        # Each event is one small write: without this, Nagle's algorithm may hold it back for the last one's ACK.
        self.connection.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        self.send_response(200)
        self.send_header("Content-Type", "text/event-stream")
        self.send_header("Cache-Control", "no-store")
        self.send_header("Connection", "close")
        self.end_headers()
        self.close_connection = True
        seen, seen_tree, sent = -1, -1, 0.0
        live.watching(+1)
        try:
            self.wfile.write(b"retry: 1000\n\n")
            while not live.stopping.is_set():
                if live.state.version > seen:
                    early = _MIN_GAP_SECONDS - (time.monotonic() - sent)
                    if early > 0 and live.state.tree_version == seen_tree:
                        live.state.wait_tree(seen_tree, early)
                    # Only the newest state, however many changes came meanwhile: a slow tab skips, never queues.
                    seen_tree = live.state.tree_version
                    seen, body = live.state.encoded()
                    self.wfile.write(b"event: state\ndata: " + body + b"\n\n")
                    self.wfile.flush()
                    sent = time.monotonic()
                if live.state.closed:
                    break
                if live.state.wait(seen, _HEARTBEAT_SECONDS) <= seen:
                    self.wfile.write(b": still here\n\n")
                    self.wfile.flush()
        except (BrokenPipeError, ConnectionResetError):
            pass  # the tab was closed
        finally:
            live.watching(-1)


class _Server(ThreadingHTTPServer):
    daemon_threads = True
    allow_reuse_address = True
    live: "LiveServer"

    def handle_error(self, request, client_address) -> None:
        # socketserver prints a traceback to the terminal, which belongs to the dialogue. A tab that drops a
        # request (a camera frame replaced by a newer one before it came) is normal; anything else is one line.
        error = sys.exc_info()[1]
        if not isinstance(error, ConnectionError):
            print(f"The live view could not answer a request: {error}", file=sys.stderr)


class LiveServer:
    """Serves one session's `LiveState` on 127.0.0.1 until `stop()`."""

    def __init__(self, state: LiveState, port: int = 0) -> None:
        self.state = state
        self.token = secrets.token_urlsafe(18)
        self.files = _page_files()
        self.stopping = threading.Event()
        self._watchers = 0
        self._watchers_lock = threading.Lock()
        self._server = _Server(("127.0.0.1", port), _Handler)
        self._server.live = self
        # Polled 10 times a second (not the default 2) so that stopping the session closes the port at once.
        self._thread = threading.Thread(target=self._server.serve_forever, args=(0.1,), name="btuf-view", daemon=True)

    @property
    def watchers(self) -> int:
        """How many pages hold the event stream open now (frames are rendered only for someone)."""
        return self._watchers

    def watching(self, change: int) -> None:
        with self._watchers_lock:
            self._watchers += change

    @property
    def port(self) -> int:
        return self._server.server_address[1]

    @property
    def url(self) -> str:
        return f"http://127.0.0.1:{self.port}/{self.token}/"

    def start(self) -> "LiveServer":
        self._thread.start()
        return self

    def stop(self) -> None:
        """Close the streams and the port; a page left open then retries on its own."""
        self.stopping.set()
        self.state.close()
        self._server.shutdown()
        self._server.server_close()
        self._thread.join(timeout=2)

    def __enter__(self) -> "LiveServer":
        return self.start()

    def __exit__(self, *exc: object) -> None:
        self.stop()
