"""Generated maps by mission name: ``pico-bt map generate --mission NAME --style S``.

Each mission that has a generator draws and checks its own maps (``Mission.generate_map``,
``Mission.check_generated``); this module finds the mission by name.
"""

from __future__ import annotations

from functools import cache
from typing import Any

from pico_bt.missions.registry import MissionRegistry, default_missions
from pico_bt.worlds.generation import checked_map
from pico_bt.worlds.rotation import Rotation, resolve_rotation, rotate_document

DEFAULT_STYLE = "default"


@cache
def _installed() -> MissionRegistry:
    return default_missions()


def _missions(missions: MissionRegistry | None) -> MissionRegistry:
    return missions if missions is not None else _installed()


def generating_missions(missions: MissionRegistry | None = None) -> list[str]:
    """The names of the missions that can generate maps."""
    return [m.name for m in _missions(missions) if m.map_styles]


def generate_map(
    mission: str,
    seed: int,
    style: str = DEFAULT_STYLE,
    missions: MissionRegistry | None = None,
    rotate: Rotation | None = None,
) -> dict[str, Any]:
    """The map document (``specs/map-format.md``) for ``mission`` drawn from ``seed``;
    with ``rotate`` (degrees, or ``random``: drawn from ``seed``) turned about the world
    origin (``pico_bt.worlds.rotation``) and checked again by the mission's rules.

    Raises ``ValueError`` for an unknown mission or style or a negative seed, and
    ``MapGenerationError`` if the map breaks the mission's rules or the map file model (a
    bug). ``pico_bt.worlds.generation.write_map`` then loads the written file back before it
    is renamed into place.
    """
    registry = _missions(missions)
    names = generating_missions(registry)
    if mission not in names:
        raise ValueError(f"unknown mission '{mission}'; valid: {', '.join(names)}")
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise ValueError(f"seed must be a non-negative integer, not {seed!r}")
    doc = registry.get(mission).generate_map(seed, style)
    if rotate is None:
        return doc
    degrees = resolve_rotation(rotate, seed)
    rotated = rotate_document(doc, degrees)
    what = f"{mission} map (style {style}, seed {seed}) rotated {degrees:g} deg"
    return checked_map(rotated, check_generated(rotated, registry), what)


def check_generated(doc: dict[str, Any], missions: MissionRegistry | None = None) -> list[str]:
    """Every way ``doc`` breaks the rules of its mission, as sentences; [] if none."""
    registry = _missions(missions)
    name = doc.get("mission")
    if not isinstance(name, str) or name not in registry:
        return [f"unknown mission {name!r}"]
    try:
        return registry.get(name).check_generated(doc)
    except (KeyError, TypeError, ValueError, IndexError) as exc:
        return [f"malformed document: {type(exc).__name__}: {exc}"]


def summarize(doc: dict[str, Any], missions: MissionRegistry | None = None) -> str:
    """One line about a generated map."""
    return _missions(missions).get(str(doc["mission"])).summarize_map(doc)
