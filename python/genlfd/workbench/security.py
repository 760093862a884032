"""What keeps the workbench to its folder and its user: the URL token, file names that cannot
leave the folder, and uploads checked for size and type before anything is kept.

The server binds to 127.0.0.1 only; every request must carry the random token printed with the
URL (``?token=``, the ``X-Workbench-Token`` header, or the cookie set by the first page load), so
another local user's browser or a web page open in another tab cannot drive it.
"""

from __future__ import annotations

import hmac
import os
import secrets
from pathlib import Path
from typing import Optional

import numpy as np

from genlfd.errors import InvalidInput

TOKEN_HEADER = "x-workbench-token"
TOKEN_COOKIE = "workbench_token"
DEFAULT_MAX_UPLOAD_MB = 50
#: Photos are JPEG or PNG (what cameras and the folder format use), told by their first bytes and
#: decoded by OpenCV; a file that fails either is not an image, whatever its name says.
IMAGE_TYPES = "JPEG or PNG"
#: Largest photo in pixels, read from the file's header before decoding, so a small file that
#: would expand to gigabytes (a decompression bomb) is refused without being decoded.
MAX_PIXELS = 80_000_000


class UploadRefused(InvalidInput):
    """An upload that is too large (``status`` 413) or not an image (415)."""

    def __init__(self, message: str, status: int):
        super().__init__(message)
        self.status = status


def new_token() -> str:
    """A random URL-safe token (256 bits)."""
    return secrets.token_urlsafe(32)


def token_matches(expected: str, given: Optional[str]) -> bool:
    """Constant-time comparison; a missing token never matches."""
    return bool(given) and hmac.compare_digest(expected.encode(), str(given).encode())


def inside(folder: Path, name: str) -> Path:
    """The file ``name`` of ``folder``, refused unless it is a plain name that stays inside.

    Refused: absolute paths, ``..``, separators, and names whose real path (symbolic links
    followed) leaves the folder.

    Raises
    ------
    InvalidInput
        Naming the file and why.
    """
    if not isinstance(name, str) or not name or name in (".", "..") or "/" in name or "\\" in name \
            or "\x00" in name or os.path.isabs(name):
        raise InvalidInput(f"file name {name!r} is not a plain name inside the folder")
    root = folder.resolve()
    path = (root / name).resolve()
    if path.parent != root:
        raise InvalidInput(f"file {name!r} leads outside the folder {root} (a symbolic link?)")
    return path


async def read_limited(stream, limit_bytes: int, declared: Optional[str] = None) -> bytes:
    """Read an upload's body from an async byte ``stream``; refuse it (413) once past the limit."""
    mb = limit_bytes / (1 << 20)
    if declared is not None and declared.isdigit() and int(declared) > limit_bytes + (1 << 16):
        raise UploadRefused(f"the file is {int(declared) / (1 << 20):.1f} MB; the workbench takes at most "
                            f"{mb:.3g} MB per upload (--max-upload-mb)", 413)
    chunks, size = [], 0
    async for chunk in stream:
        size += len(chunk)
        if size > limit_bytes:
            raise UploadRefused(f"the file is larger than {mb:.3g} MB, the most the workbench takes per upload "
                                "(--max-upload-mb)", 413)
        chunks.append(chunk)
    return b"".join(chunks)


def _jpeg_size(data: bytes) -> Optional[tuple[int, int]]:
    """(width, height) from a JPEG's start-of-frame marker, None if there is none."""
    i = 2
    while i + 9 < len(data):
        if data[i] != 0xFF:
            return None
        marker = data[i + 1]
        if marker in (0xD8, 0x01) or 0xD0 <= marker <= 0xD7:
            i += 2
            continue
        length = int.from_bytes(data[i + 2:i + 4], "big")
        if 0xC0 <= marker <= 0xCF and marker not in (0xC4, 0xC8, 0xCC):
            return int.from_bytes(data[i + 7:i + 9], "big"), int.from_bytes(data[i + 5:i + 7], "big")
        i += 2 + length
    return None


def image_size(data: bytes, name: str) -> tuple[int, int]:
    """(width, height) of a JPEG or PNG from its header; refuse (415) any other file."""
    if data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) >= 24:
        return int.from_bytes(data[16:20], "big"), int.from_bytes(data[20:24], "big")
    if data[:3] == b"\xff\xd8\xff":
        size = _jpeg_size(data)
        if size is not None:
            return size
    raise UploadRefused(f"{name}: this file is not an image the workbench can read ({IMAGE_TYPES}); "
                        "its name may say otherwise", 415)


def decode_image(data: bytes, name: str = "upload") -> np.ndarray:
    """Decode an uploaded photo to an 8-bit BGR image; refuse (415) what is not one, and (413) one
    of more than :data:`MAX_PIXELS` pixels."""
    import cv2

    if not data:
        raise UploadRefused(f"{name}: the file is empty", 415)
    w, h = image_size(data, name)
    if w * h > MAX_PIXELS:
        raise UploadRefused(f"{name}: the photo is {w} x {h} pixels; the workbench takes at most "
                            f"{MAX_PIXELS / 1e6:g} megapixels", 413)
    image = cv2.imdecode(np.frombuffer(data, np.uint8), cv2.IMREAD_COLOR)
    if image is None or image.ndim != 3 or image.shape[2] != 3:
        raise UploadRefused(f"{name}: this file is not an image the workbench can read ({IMAGE_TYPES}); "
                            "its name may say otherwise", 415)
    return np.ascontiguousarray(image)


__all__ = ["UploadRefused", "new_token", "token_matches", "inside", "read_limited", "decode_image",
           "TOKEN_HEADER", "TOKEN_COOKIE", "DEFAULT_MAX_UPLOAD_MB"]
