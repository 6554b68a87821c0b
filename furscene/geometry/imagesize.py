"""The size of an image from its first bytes, and the texture limits (pure Python, no decoding).

A texture is sized from its header before it is read, so a 30000 x 30000 PNG
(a few hundred bytes on disk) is refused from a few dozen bytes, never decoded.
"""
from __future__ import annotations

import struct
from typing import Optional, Tuple

__all__ = ["IMAGE_HEAD", "MAX_TEXTURE_PIXELS", "MAX_TEXTURE_TOTAL_PIXELS", "image_size", "texture_too_large"]

IMAGE_HEAD = 1 << 16
"""Bytes read to size an image from its header."""

MAX_TEXTURE_PIXELS = 1 << 26
"""Most pixels of one texture that is decoded (8192 x 8192: 256 MB as RGBA).
Textures are used at most 4096 pixels a side (``colors.MAX_TEXTURE_SIDE``), so a
larger one costs memory and time and adds nothing; it is left out with a
:class:`furscene.geometry.safety.TextureTooLargeWarning` and the fur takes the parameters' colour."""

MAX_TEXTURE_TOTAL_PIXELS = 4 * MAX_TEXTURE_PIXELS
"""Most pixels of all the textures of one mesh file together."""


def image_size(head) -> Optional[Tuple[int, int]]:
    """(width, height) of a PNG, JPEG, GIF, WebP or BMP from its first bytes, or None.

    Only the header is looked at (nothing is decoded), so a 30000 x 30000
    image is sized from a few dozen bytes.
    """
    head = bytes(head)
    if head[:8] == b"\x89PNG\r\n\x1a\n" and head[12:16] == b"IHDR" and len(head) >= 24:
        w, h = struct.unpack(">II", head[16:24])
        return w, h
    if head[:2] == b"\xff\xd8":
        i = 2
        while i + 9 <= len(head):
            if head[i] != 0xFF:
                i += 1
                continue
            marker = head[i + 1]
            if marker == 0xFF:
                i += 1
                continue
            if marker in (0x01, 0xD8) or 0xD0 <= marker <= 0xD7:
                i += 2
                continue
            (seg,) = struct.unpack(">H", head[i + 2:i + 4])
            if 0xC0 <= marker <= 0xCF and marker not in (0xC4, 0xC8, 0xCC):
                h, w = struct.unpack(">HH", head[i + 5:i + 9])
                return w, h
            i += 2 + seg
        return None
    if head[:4] in (b"GIF8",) and len(head) >= 10:
        return struct.unpack("<HH", head[6:10])
    if head[:4] == b"RIFF" and head[8:12] == b"WEBP" and len(head) >= 30:
        kind = head[12:16]
        if kind == b"VP8X":
            return (int.from_bytes(head[24:27], "little") + 1, int.from_bytes(head[27:30], "little") + 1)
        if kind == b"VP8 ":
            w, h = struct.unpack("<HH", head[26:30])
            return w & 0x3FFF, h & 0x3FFF
        if kind == b"VP8L":
            bits = int.from_bytes(head[21:25], "little")
            return (bits & 0x3FFF) + 1, ((bits >> 14) & 0x3FFF) + 1
        return None
    if head[:2] == b"BM" and len(head) >= 26:
        w, h = struct.unpack("<ii", head[18:26])
        return abs(w), abs(h)
    return None


def texture_too_large(name, size, used=0) -> Optional[str]:
    """Why a texture of ``size`` = (w, h) must be left out (one line), or None.

    ``used``: pixels of the file's textures already accepted (for
    :data:`MAX_TEXTURE_TOTAL_PIXELS`).
    """
    if size is None:
        return None
    w, h = size
    n = w * h
    if n > MAX_TEXTURE_PIXELS:
        return (f"texture '{name}' is {w}x{h} ({n:,} pixels), over the limit of {MAX_TEXTURE_PIXELS:,} "
                "pixels: left out, the fur takes the parameters' colour")
    if used + n > MAX_TEXTURE_TOTAL_PIXELS:
        return (f"texture '{name}' ({w}x{h}) would bring the mesh's textures to {used + n:,} pixels, over "
                f"the limit of {MAX_TEXTURE_TOTAL_PIXELS:,}: left out, the fur takes the parameters' colour")
    return None
