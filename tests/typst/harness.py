"""Compiles test documents with the real Typst (PyPI `typst`) in fresh processes, and reads the PNGs back."""

import colorsys
import os
import pathlib
import struct
import subprocess
import sys
import zlib
from dataclasses import dataclass, field

REPO = pathlib.Path(__file__).resolve().parents[2]
MODELS = REPO.parent / "shared" / "models"
COMPILE = REPO / "scripts" / "typst_compile.py"

# A page exactly the size of its content, transparent, so at 72 ppi one PNG
# pixel is one point of the document (and one pixel of a default-size render).
PAGE = '#set page(width: auto, height: auto, margin: 0pt, fill: none)\n'
IMPORT = '#import "@preview/maquette:0.2.0": *\n'


@dataclass
class Compiled:
    ok: bool
    stderr: str
    png: "Png | None"


def compile_doc(tmp: pathlib.Path, body: str, *, ppi: float = 72, page: str = PAGE) -> Compiled:
    """Compile IMPORT + page + body as tmp/doc.typ to a PNG, in a new process.

    Typst caches plugin calls per process, so each document gets its own.
    The document sees the shared models as `data/...`, as in the reference.
    """
    data = tmp / "data"
    if not data.exists():
        data.symlink_to(MODELS, target_is_directory=True)
    doc = tmp / "doc.typ"
    doc.write_text(IMPORT + page + body)
    out = tmp / "doc.png"
    if out.exists():
        out.unlink()
    proc = subprocess.run(
        [sys.executable, str(COMPILE), str(doc), "-o", str(out), "--ppi", str(ppi), "--root", str(tmp)],
        capture_output=True,
        text=True,
        timeout=300,
        env={**os.environ, "PYTHONDONTWRITEBYTECODE": "1"},
    )
    png = read_png(out) if proc.returncode == 0 and out.exists() else None
    return Compiled(proc.returncode == 0, proc.stderr, png)


def must_compile(tmp: pathlib.Path, body: str, **kwargs) -> "Png":
    result = compile_doc(tmp, body, **kwargs)
    assert result.ok, f"the document did not compile:\n{result.stderr}"
    assert result.png is not None
    return result.png


def must_fail(tmp: pathlib.Path, body: str, **kwargs) -> str:
    result = compile_doc(tmp, body, **kwargs)
    assert not result.ok, "the document compiled, but an error was expected"
    return result.stderr


@dataclass
class Png:
    """An 8-bit PNG decoded to RGBA rows."""

    width: int
    height: int
    rgba: bytes = field(repr=False)

    def pixel(self, x: int, y: int) -> tuple:
        i = 4 * (y * self.width + x)
        return tuple(self.rgba[i : i + 4])

    def pixels(self):
        for i in range(0, len(self.rgba), 4):
            yield tuple(self.rgba[i : i + 4])

    def model_pixels(self, background: tuple) -> list:
        """Pixels that differ from the background (RGBA) by more than a little."""
        return [p for p in self.pixels() if max(abs(a - b) for a, b in zip(p, background)) > 8]

    def bbox(self, background: tuple) -> tuple:
        """(x0, y0, x1, y1) of the pixels that differ from the background."""
        xs, ys = [], []
        for y in range(self.height):
            for x in range(self.width):
                p = self.pixel(x, y)
                if max(abs(a - b) for a, b in zip(p, background)) > 8:
                    xs.append(x)
                    ys.append(y)
        assert xs, "no model pixels"
        return min(xs), min(ys), max(xs), max(ys)


def read_png(path: pathlib.Path) -> Png:
    """Decode a non-interlaced 8-bit RGB/RGBA/grey PNG (what Typst writes) with the standard library."""
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", "not a PNG"
    pos, idat, header = 8, [], None
    while pos < len(data):
        (length,) = struct.unpack(">I", data[pos : pos + 4])
        kind, body = data[pos + 4 : pos + 8], data[pos + 8 : pos + 8 + length]
        pos += 12 + length
        if kind == b"IHDR":
            header = struct.unpack(">IIBBBBB", body)
        elif kind == b"IDAT":
            idat.append(body)
        elif kind == b"IEND":
            break
    width, height, depth, colour, _, _, interlace = header
    assert depth == 8 and interlace == 0, f"unsupported PNG: depth {depth}, interlace {interlace}"
    channels = {0: 1, 2: 3, 4: 2, 6: 4}[colour]
    raw = zlib.decompress(b"".join(idat))
    stride = width * channels
    rows, prev = [], bytearray(stride)
    for y in range(height):
        start = y * (stride + 1)
        kind, line = raw[start], bytearray(raw[start + 1 : start + 1 + stride])
        for i in range(stride):
            a = line[i - channels] if i >= channels else 0
            b = prev[i]
            c = prev[i - channels] if i >= channels else 0
            if kind == 1:
                line[i] = (line[i] + a) & 255
            elif kind == 2:
                line[i] = (line[i] + b) & 255
            elif kind == 3:
                line[i] = (line[i] + (a + b) // 2) & 255
            elif kind == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[i] = (line[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        rows.append(bytes(line))
        prev = line
    rgba = bytearray()
    for line in rows:
        for i in range(0, stride, channels):
            px = line[i : i + channels]
            if channels == 1:
                rgba += bytes((px[0], px[0], px[0], 255))
            elif channels == 2:
                rgba += bytes((px[0], px[0], px[0], px[1]))
            elif channels == 3:
                rgba += bytes((*px, 255))
            else:
                rgba += px
    return Png(width, height, bytes(rgba))


def hue(rgb) -> float:
    """Hue in degrees of an (r, g, b) in 0..255."""
    return 360 * colorsys.rgb_to_hsv(*(c / 255 for c in rgb[:3]))[0]


def mean_luma(pixels) -> float:
    pixels = list(pixels)
    return sum(0.2126 * p[0] + 0.7152 * p[1] + 0.0722 * p[2] for p in pixels) / len(pixels)
