"""Where the bundled trees and maps are: beside the package in a checkout, inside it when
installed from a wheel (``pico_bt/data/``; ``pyproject.toml`` maps the folders there)."""

from __future__ import annotations

from pathlib import Path

_PACKAGE = Path(__file__).resolve().parents[1]  # pico_bt/


def bundled_dir(kind: str) -> Path:
    """The folder of the bundled ``kind`` ("trees" or "maps")."""
    installed = _PACKAGE / "data" / kind
    if installed.is_dir():
        return installed
    return _PACKAGE.parent / kind  # a checkout (an editable install): the top-level folder


def bundled_names(kind: str) -> list[str]:
    """The bundled files of ``kind`` by name: the path under its folder without ``.yaml``."""
    folder = bundled_dir(kind)
    return sorted(str(p.relative_to(folder).with_suffix("")) for p in folder.rglob("*.yaml"))


def bundled_file(kind: str, name: str) -> Path | None:
    """The bundled file called ``name`` (its path under the folder, no ``.yaml``), or None."""
    if not name or name.startswith(("/", ".")) or ".." in Path(name).parts:
        return None
    path = bundled_dir(kind) / f"{name}.yaml"
    return path if path.is_file() else None
