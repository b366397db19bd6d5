"""The live view's server over raw HTTP: token, loopback, routes, the SSE stream."""

from __future__ import annotations

import http.client
import json
import socket
import threading
import time

import pytest

from btuf import new_tree
from btuf.edits import AddAction, apply
from view import LiveServer, LiveState


@pytest.fixture()
def live():
    state = LiveState()
    state.show_tree(new_tree("pick and place"))
    with LiveServer(state) as server:
        yield server


def get(server: LiveServer, path: str, host: str = "127.0.0.1") -> tuple[int, dict[str, str], bytes]:
    connection = http.client.HTTPConnection("127.0.0.1", server.port, timeout=5)
    connection.request("GET", path, headers={"Host": f"{host}:{server.port}"})
    response = connection.getresponse()
    body = response.read()
    connection.close()
    return response.status, dict(response.getheaders()), body


def test_binds_to_loopback_only_with_a_random_token(live):
    assert live._server.server_address[0] == "127.0.0.1"
    assert live.url.startswith(f"http://127.0.0.1:{live.port}/")
    assert len(live.token) >= 20
    other = LiveServer(LiveState())
    try:
        assert other.token != live.token
    finally:
        other._server.server_close()


def test_the_page_and_its_files_are_served_behind_the_token(live):
    status, headers, body = get(live, f"/{live.token}/")
    assert status == 200 and headers["Content-Type"].startswith("text/html")
    assert b'src="app.js"' in body and b'href="style.css"' in body
    for name in ("", "app.js", "style.css"):
        status, _, asset = get(live, f"/{live.token}/{name}")
        assert status == 200
        assert b"http://" not in asset and b"https://" not in asset  # no CDN: every asset is BTUF's own


@pytest.mark.parametrize("path", ["/", "/wrong/", "/x", "/favicon.ico", "/../../etc/passwd"])
def test_a_wrong_token_is_forbidden(live, path):
    assert get(live, path)[0] == 403


@pytest.mark.parametrize("route", ["nothing", "page/index.html", "../view/server.py", "%2e%2e/server.py", "state/x"])
def test_unknown_paths_are_not_found_and_nothing_is_read_from_disk(live, route):
    assert get(live, f"/{live.token}/{route}")[0] == 404


def test_another_host_name_is_refused(live):
    # DNS rebinding: a page of another site, resolved to 127.0.0.1, must not read the session.
    assert get(live, f"/{live.token}/state", host="evil.example")[0] == 403


def test_state_is_the_sessions_own(live):
    status, _, body = get(live, f"/{live.token}/state")
    data = json.loads(body)
    assert status == 200 and data["title"] == "pick and place"
    assert [row["kind"] for row in data["rows"]][:2] == ["fallback", "sequence"]
    assert {c["status"] for c in data["legend"]["colours"]} == {"success", "failure", "running", ""}


def test_no_camera_frame_is_a_404_until_one_arrives(live):
    assert get(live, f"/{live.token}/camera.png")[0] == 404
    live.state.show_frame(b"\x89PNG fake")
    status, headers, body = get(live, f"/{live.token}/camera.png")
    assert status == 200 and headers["Content-Type"] == "image/png" and body == b"\x89PNG fake"


class EventReader:
    """Reads an SSE stream on a raw socket, event by event."""

    def __init__(self, server: LiveServer) -> None:
        self.sock = socket.create_connection(("127.0.0.1", server.port), timeout=5)
        self.sock.sendall(f"GET /{server.token}/events HTTP/1.1\r\nHost: 127.0.0.1:{server.port}\r\n\r\n".encode())
        self.buffer = b""
        self.retry: int | None = None

    def next_event(self) -> dict:
        while True:
            while b"\n\n" in self.buffer:
                block, self.buffer = self.buffer.split(b"\n\n", 1)
                lines = block.decode().splitlines()
                for line in lines:
                    if line.startswith("retry: "):
                        self.retry = int(line[7:])
                data = [line[6:] for line in lines if line.startswith("data: ")]
                if data:
                    return json.loads("".join(data))
            chunk = self.sock.recv(65536)
            if not chunk:
                raise EOFError("the stream closed")
            self.buffer += chunk

    def close(self) -> None:
        self.sock.close()


def test_the_stream_sends_the_state_and_every_change(live, registry):
    reader = EventReader(live)
    try:
        first = reader.next_event()
        assert first["title"] == "pick and place"
        assert reader.retry == 1000  # a page left open reconnects on its own
        tree = apply(new_tree("pick and place"), AddAction("ReachObjectWithArm"), registry).tree
        started = time.perf_counter()
        live.state.show_tree(tree)
        changed = reader.next_event()
        assert time.perf_counter() - started < 5
        assert [row["label"] for row in changed["rows"] if row["kind"] == "action"][0] == "1. ReachObjectWithArm"
        live.state.say("you", "run it")
        assert reader.next_event()["dialogue"][-1] == {"who": "you", "text": "run it"}
    finally:
        reader.close()


def test_two_tabs_see_the_same_state(live):
    a, b = EventReader(live), EventReader(live)
    try:
        a.next_event(), b.next_event()
        live.state.show_statuses({"R0": "failure"}, outcome="failure")
        assert a.next_event()["outcome"] == b.next_event()["outcome"] == "failure"
    finally:
        a.close(), b.close()


def test_stopping_closes_the_streams_and_the_port():
    state = LiveState()
    server = LiveServer(state).start()
    reader = EventReader(server)
    reader.next_event()
    done = threading.Event()

    def drain() -> None:
        try:
            while True:
                reader.next_event()
        except (EOFError, OSError):
            done.set()

    threading.Thread(target=drain, daemon=True).start()
    server.stop()
    assert done.wait(5)
    with pytest.raises(OSError):
        socket.create_connection(("127.0.0.1", server.port), timeout=1).close()


def test_a_burst_of_ticks_reaches_a_page_as_fewer_events_ending_in_the_newest(live, registry):
    reader = EventReader(live)
    try:
        root = reader.next_event()["rows"][0]["id"]
        for tick in range(300):  # a --fast run: far more ticks than a page can show
            live.state.show_statuses({root: "running" if tick < 299 else "success"})
        events = [reader.next_event()]
        while events[-1]["rows"][0]["status"] != "success":
            events.append(reader.next_event())
        assert len(events) < 100
        tree = apply(new_tree("pick and place"), AddAction("ReachObjectWithArm"), registry).tree
        live.state.show_tree(tree)  # a new tree is not held back behind the last tick's event
        assert len(reader.next_event()["rows"]) == tree.tbtn
    finally:
        reader.close()


def test_a_dropped_request_prints_no_traceback_and_another_error_one_line(live, capsys):
    for error, printed in ((BrokenPipeError(32, "Broken pipe"), ""), (ValueError("bad"), "could not answer a request: bad\n")):
        try:
            raise error
        except Exception:
            live._server.handle_error(None, ("127.0.0.1", 1))
        err = capsys.readouterr().err
        assert "Traceback" not in err and err.endswith(printed) and err.count("\n") == (1 if printed else 0)
