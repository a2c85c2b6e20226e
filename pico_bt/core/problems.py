"""Errors in input files, reported all at once with file, line and place.

Every loader (maps, trees, world models) collects ``Problem`` s and raises one
``InputError`` holding all of them; the command line prints them and exits 2.
"""

from __future__ import annotations

import difflib
from collections.abc import Iterable
from dataclasses import dataclass


@dataclass(frozen=True)
class Problem:
    """One thing wrong with one input file."""

    file: str
    line: int | None
    where: str  # the place inside the file: a node path or a key path ("" for the whole file)
    message: str
    suggestion: str | None = None  # the closest valid name, for unknown names

    def __str__(self) -> str:
        loc = self.file if self.line is None else f"{self.file}:{self.line}"
        where = f" {self.where}:" if self.where else ""
        hint = f" (did you mean '{self.suggestion}'?)" if self.suggestion else ""
        return f"{loc}:{where} {self.message}{hint}"


class InputError(Exception):
    """Bad input: one or more problems, each naming its file and place."""

    def __init__(self, problems: Iterable[Problem]) -> None:
        self.problems = list(problems)
        super().__init__("\n".join(str(p) for p in self.problems))


def closest_name(name: str, valid: Iterable[str]) -> str | None:
    """The valid name closest to ``name``, or None when nothing is near."""
    candidates = list(valid)
    matches = difflib.get_close_matches(name, candidates, n=1, cutoff=0.6)
    if matches:
        return matches[0]
    lowered = {c.lower(): c for c in candidates}
    matches = difflib.get_close_matches(name.lower(), list(lowered), n=1, cutoff=0.5)
    return lowered[matches[0]] if matches else None
