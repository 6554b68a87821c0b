"""Where the package's shaders and assets live, installed or in a checkout."""
from __future__ import annotations

from pathlib import Path

__all__ = ["shader_dir", "asset_dir"]


def _locate(folder: str) -> Path:
    package = Path(__file__).resolve().parent.parent
    # installed: setup.cfg maps shaders/ and assets/ into the package
    # (furscene.shaders, furscene.assets); a source checkout keeps them at
    # the top, beside furscene/, as the design card has it
    for path in (package / folder, package.parent / folder):
        if path.is_dir():
            return path
    raise FileNotFoundError(f"furscene data folder '{folder}' not found (broken install?)")


def shader_dir() -> Path:
    """Folder of the GLSL files."""
    return _locate("shaders")


def asset_dir() -> Path:
    """Folder of the bundled assets (the Newell teapot)."""
    return _locate("assets")
