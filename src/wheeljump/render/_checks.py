"""Checks of an output file's suffix and of an image size."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

from wheeljump.errors import InputError

if TYPE_CHECKING:
    pass

VIDEO_SUFFIXES = (".mp4", ".gif")
IMAGE_SUFFIXES = (".png",)
MAX_PIXELS = 4096  # per side of an image


def check_out(out_path: str | Path, suffixes: tuple[str, ...]) -> Path:
    p = Path(out_path)
    if p.suffix.lower() not in suffixes:
        raise InputError(f"output file must end in {' or '.join(suffixes)}, got {str(p)!r}")
    return p


def check_size(width: int, height: int, even: bool = False) -> None:
    for name, v in (("width", width), ("height", height)):
        if not isinstance(v, int) or not (16 <= v <= MAX_PIXELS):
            raise InputError(f"image {name} must be an integer in [16, {MAX_PIXELS}] px, got {v!r}")
        if even and v % 2:
            raise InputError(f"mp4 needs an even image {name}, got {v} px")
