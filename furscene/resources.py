"""Where the package's shaders and assets live, installed or in a checkout."""
from __future__ import annotations

from pathlib import Path

__all__ = ["shader_dir", "asset_dir"]


def _locate(package: str, folder: str) -> Path:
    try:
        from importlib.resources import files

        path = Path(str(files(package)))
        if path.is_dir():
            return path
    except (ImportError, ModuleNotFoundError, TypeError):
        pass
    # a source checkout: the design card keeps shaders/ and assets/ at the top
    path = Path(__file__).resolve().parent.parent / folder
    if path.is_dir():
        return path
    raise FileNotFoundError(f"furscene data folder '{folder}' not found (broken install?)")


def shader_dir() -> Path:
    """Folder of the GLSL files."""
    return _locate("furscene.shaders", "shaders")


def asset_dir() -> Path:
    """Folder of the bundled assets (the Newell teapot)."""
    return _locate("furscene.assets", "assets")
