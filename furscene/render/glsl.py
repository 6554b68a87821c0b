"""GLSL source assembly: ``#include`` chunks and defines, no GL calls.

A stage file starts with ``#version``; ``#include "name.glsl"`` pulls in a
chunk from the same shader folder, recursively, and a missing chunk or an
include cycle raises. Defines become real ``#define NAME value`` lines right
after ``#version``, followed by ``#line`` directives so that the driver's
error lines point into the right file: each file gets its own GLSL source
string number, listed by :attr:`ShaderSource.files`.
"""
from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path
from typing import List, Mapping, Tuple

from ..io.resources import shader_dir

__all__ = ["ShaderSource", "ShaderSourceError", "assemble", "format_defines"]

_INCLUDE = re.compile(r'^[ \t]*#include[ \t]+"([^"]+)"[ \t]*$', re.MULTILINE)
_NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")
_MAX_DEPTH = 16


class ShaderSourceError(ValueError):
    """A shader file or chunk is missing or malformed."""


@dataclass(frozen=True)
class ShaderSource:
    """An assembled GLSL stage.

    Attributes
    ----------
    text : str
        The full source handed to the driver.
    files : tuple of str
        File names by GLSL source-string number (``#line n k`` uses k).
    """

    text: str
    files: Tuple[str, ...]

    def numbered(self) -> str:
        """The source with line numbers, for error messages."""
        return "\n".join(f"{i + 1:4d}  {line}" for i, line in enumerate(self.text.splitlines()))


def format_defines(defines: Mapping[str, object]) -> str:
    """``#define`` lines for ``defines``, sorted by name (one place builds them)."""
    lines = []
    for name in sorted(defines):
        if not _NAME.match(name):
            raise ShaderSourceError(f"bad define name {name!r}")
        value = defines[name]
        if isinstance(value, bool):
            value = int(value)
        elif hasattr(value, "glsl"):          # e.g. fur.constants.Uint32: its own literal (0x...u)
            value = value.glsl()
        lines.append(f"#define {name} {value}")
    return "\n".join(lines)


def assemble(filename: str, defines: Mapping[str, object] | None = None,
             directory: Path | None = None) -> ShaderSource:
    """Read a stage file, resolve its includes and insert its defines.

    Parameters
    ----------
    filename : str
        Stage file name inside ``directory`` (default: the package's shaders).
    defines : mapping of str to int, float or bool
        Emitted as ``#define NAME value`` after ``#version``.
    """
    directory = Path(directory) if directory is not None else shader_dir()
    files: List[str] = [filename]
    text = _read(directory, filename, filename)
    first, _, rest = text.partition("\n")
    if not first.startswith("#version"):
        raise ShaderSourceError(f"{filename}: first line must be #version, got {first!r}")
    body = _expand(directory, rest, filename, 0, files, (filename,), 2)
    head = [first]
    if defines:
        head.append(format_defines(defines))
    head.append("#line 2 0")
    return ShaderSource("\n".join(head) + "\n" + body, tuple(files))


def _read(directory: Path, name: str, where: str) -> str:
    path = directory / name
    try:
        return path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise ShaderSourceError(f"{where}: shader file '{name}' not found in {directory}") from None


def _expand(directory: Path, text: str, name: str, index: int, files: List[str],
            stack: Tuple[str, ...], first_line: int) -> str:
    if len(stack) > _MAX_DEPTH:
        raise ShaderSourceError(f"includes nested deeper than {_MAX_DEPTH}: {' -> '.join(stack)}")
    out: List[str] = []
    pos = 0
    for m in _INCLUDE.finditer(text):
        chunk = m.group(1)
        if chunk in stack:
            raise ShaderSourceError(f"include cycle: {' -> '.join(stack + (chunk,))}")
        out.append(text[pos:m.start()])
        line_after = first_line + text.count("\n", 0, m.end()) + 1
        files.append(chunk)
        k = len(files) - 1
        sub = _read(directory, chunk, name)
        out.append(f"#line 1 {k}\n")
        out.append(_expand(directory, sub, chunk, k, files, stack + (chunk,), 1))
        out.append(f"\n#line {line_after} {index}")
        pos = m.end()
    out.append(text[pos:])
    return "".join(out)
