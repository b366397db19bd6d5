"""PNG and APNG written with zlib alone decode to the same pixels."""

from __future__ import annotations

import struct
import zlib

import numpy as np
import pytest

from view import AnimatedPNG, encode_png


def chunks(data: bytes) -> list[tuple[bytes, bytes]]:
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    found, at = [], 8
    while at < len(data):
        (length,) = struct.unpack(">I", data[at:at + 4])
        kind, body = data[at + 4:at + 8], data[at + 8:at + 8 + length]
        (crc,) = struct.unpack(">I", data[at + 8 + length:at + 12 + length])
        assert crc == zlib.crc32(kind + body) & 0xFFFFFFFF, kind
        found.append((kind, body))
        at += 12 + length
    return found


def pixels(body: bytes, width: int, height: int) -> np.ndarray:
    raw = np.frombuffer(zlib.decompress(body), dtype=np.uint8).reshape(height, 1 + width * 3)
    assert not raw[:, 0].any()  # filter type 0 on every row
    return raw[:, 1:].reshape(height, width, 3)


def test_a_frame_round_trips():
    frame = np.random.default_rng(1).integers(0, 256, (24, 32, 3), dtype=np.uint8)
    found = chunks(encode_png(frame))
    assert [k for k, _ in found] == [b"IHDR", b"IDAT", b"IEND"]
    width, height = struct.unpack(">II", found[0][1][:8])
    assert (width, height) == (32, 24)
    assert np.array_equal(pixels(found[1][1], 32, 24), frame)


def test_an_rgba_frame_loses_only_its_alpha():
    frame = np.zeros((4, 5, 4), dtype=np.uint8)
    frame[..., 0] = 200
    frame[..., 3] = 17
    assert np.array_equal(pixels(chunks(encode_png(frame))[1][1], 5, 4)[..., 0], frame[..., 0])


def test_an_animation_holds_every_frame_in_order():
    frames = [np.full((6, 8, 3), value, dtype=np.uint8) for value in (10, 120, 250)]
    video = AnimatedPNG(fps=5)
    for frame in frames:
        video.add(frame)
    found = chunks(video.to_bytes())
    kinds = [k for k, _ in found]
    assert kinds == [b"IHDR", b"acTL", b"fcTL", b"IDAT", b"fcTL", b"fdAT", b"fcTL", b"fdAT", b"IEND"]
    assert struct.unpack(">II", found[1][1]) == (3, 0)  # three frames, played forever
    sequences = [struct.unpack(">I", body[:4])[0] for kind, body in found if kind in (b"fcTL", b"fdAT")]
    assert sequences == list(range(5))  # APNG's one sequence counter across both chunk kinds
    delay = struct.unpack(">HH", [b for k, b in found if k == b"fcTL"][0][20:24])
    assert delay == (20, 100)  # 5 frames a second
    decoded = [pixels(found[3][1], 8, 6)] + [pixels(body[4:], 8, 6) for kind, body in found if kind == b"fdAT"]
    assert [int(d[0, 0, 0]) for d in decoded] == [10, 120, 250]


def test_frames_of_another_size_and_empty_videos_are_refused():
    video = AnimatedPNG()
    with pytest.raises(ValueError):
        video.to_bytes()
    video.add(np.zeros((4, 4, 3), dtype=np.uint8))
    with pytest.raises(ValueError):
        video.add(np.zeros((5, 4, 3), dtype=np.uint8))


def test_a_live_frame_is_a_png_that_decodes_to_the_same_pixels():
    from view import encode_frame

    rgb = (np.arange(24 * 32 * 3) % 251).astype(np.uint8).reshape(24, 32, 3)
    data = encode_frame(rgb)
    assert data.startswith(b"\x89PNG")
    idat = data[data.index(b"IDAT") + 4: data.index(b"IEND") - 8]
    rows = np.frombuffer(zlib.decompress(idat), dtype=np.uint8).reshape(24, 1 + 32 * 3)
    assert (rows[:, 0] == 0).all() and np.array_equal(rows[:, 1:].reshape(24, 32, 3), rgb)
