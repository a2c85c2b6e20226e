"""Where the paths written inside tree and map files may point.

A tree or map file names other files (``include:``, ``map:``, ``image:``, ``emc_json:``,
``ros_map:``). Resolved (symbolic links followed), each must lie inside one of the folders
the user named by giving the file on the command line:

* the folder of that file, with everything under it;
* when that folder is a project's ``trees/`` or ``maps/`` folder, the project's ``trees/``
  and ``maps/`` folders beside it (so a tree's ``map: ../maps/room.yaml`` works);
* the bundled trees and maps (``pico_bt.core.bundled``).

Anything else (``image: /etc/passwd``, ``include: ../../../secret.yaml``) is refused before
it is opened. Files the user names on the command line (``--map``, ``--world-model``) are
the user's choice and are not confined.
"""

from __future__ import annotations

from pathlib import Path

from pico_bt.core.bundled import bundled_dir

PROJECT_FOLDERS = ("trees", "maps")  # a project's data folders, siblings of each other


def allowed_roots(named: str | Path) -> tuple[Path, ...]:
    """The folders that paths inside the user-named file ``named`` may point into."""
    folder = Path(named).resolve().parent
    roots = [folder]
    if folder.name in PROJECT_FOLDERS:
        roots += [folder.parent / name for name in PROJECT_FOLDERS]
    roots += [bundled_dir(kind).resolve() for kind in PROJECT_FOLDERS]
    return tuple(dict.fromkeys(roots))


def is_confined(target: str | Path, roots: tuple[Path, ...]) -> bool:
    """Whether ``target`` (resolved, links followed) lies inside one of ``roots``."""
    resolved = Path(target).resolve()
    return any(resolved.is_relative_to(root) for root in roots)


def confinement_message(value: str, target: str | Path, roots: tuple[Path, ...]) -> str:
    """Why ``value`` (as written in the file) is refused."""
    shown = ", ".join(str(r) for r in roots)
    return (
        f"'{value}' resolves to {Path(target).resolve()}, outside the folders this file may "
        f"name ({shown}); put the file under one of them"
    )
