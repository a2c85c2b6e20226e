"""What a real laser does that a ray caster does not: the Hokuyo effects of ``hokuyo``.

Applied to the ray caster's true ranges (``inf`` = nothing within range_max) before the
profile's noise, each drawing a fixed number of random values per scan (a seed repeats a
run), and only when the profile switches it on (the EMC profiles draw nothing here):

* **Grazing incidence** (sparse returns): a beam meeting a surface far from its normal
  sends little light back. The incidence ``alpha`` comes from the true ranges of the
  neighbouring beams on a flat surface, ``tan(alpha) = |dr / dphi| / r``, taking the smaller
  of the two one-sided differences so that a depth jump on one side is not read as a
  grazing wall. Beyond ``laser_grazing_onset_rad`` the return is lost with a probability
  rising linearly to ``laser_grazing_loss_max`` at 90 degrees.
* **Mixed returns** at depth jumps (Hebert & Krotkov, "3-D measurements from imaging laser
  radars", 1992; Tuley et al., "Analysis and removal of artifacts in 3-D LADAR data", 2005):
  a beam whose footprint straddles an edge returns a range between the near and the far
  surface. Each beam next to a jump of more than ``laser_mixed_jump_m`` (between two hits)
  reads, with probability ``laser_mixed_prob``, a range uniform between the two.
* **Self-returns**: the outermost beams (bearing beyond ``laser_self_return_from_rad``)
  see the robot's own body, closer than 0.15 m.

Readings at range_max (a Hokuyo's "no return") are the sensor's job (``sensors``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from pico_bt.core.io import FloatArray

from .profiles import SimProfile

RIGHT_ANGLE = math.pi / 2  # rad, a beam along the surface


def incidence_angles(true: FloatArray, increment: float) -> FloatArray:
    """Angle (rad) between each beam and the normal of the surface it hits (``nan``: none).

    From the neighbouring beams' ranges on a flat surface (module docstring); a beam with no
    hit, or no hit beside it, has ``nan``.
    """
    r = np.asarray(true, dtype=float)
    back = np.full(len(r), np.inf)
    fwd = np.full(len(r), np.inf)
    with np.errstate(invalid="ignore"):
        d = np.abs(np.diff(r))
    d[~np.isfinite(d)] = np.inf
    back[1:] = d
    fwd[:-1] = d
    slope = np.minimum(back, fwd)
    out = np.full(len(r), np.nan)
    ok = np.isfinite(r) & np.isfinite(slope) & (r > 0.0)
    out[ok] = np.arctan(slope[ok] / (r[ok] * increment))
    return out


def grazing_loss(true: FloatArray, increment: float, p: SimProfile) -> FloatArray:
    """Probability per beam that its return is lost to grazing incidence."""
    alpha = incidence_angles(true, increment)
    span = RIGHT_ANGLE - p.laser_grazing_onset_rad
    frac = np.clip((np.nan_to_num(alpha, nan=0.0) - p.laser_grazing_onset_rad) / span, 0.0, 1.0)
    return np.asarray(p.laser_grazing_loss_max * frac)


@dataclass(frozen=True, eq=False)
class EffectDraws:
    """The random values one scan's effects use, drawn before anything is computed (the
    same values in the same order whatever the scene: ``draw_effects``)."""

    mixed_draw: FloatArray | None = None  # (n,) uniform [0, 1): whether a beam mixes
    mixed_frac: FloatArray | None = None  # (n,) where between the two surfaces it reads
    grazing: FloatArray | None = None  # (n,) uniform [0, 1) against the loss probability
    self_return: FloatArray | None = None  # (n,) m, the body's reading


def draw_effects(n: int, p: SimProfile, rng: np.random.Generator) -> EffectDraws:
    """The draws of ``apply_effects`` for ``n`` beams, in its order."""
    mixed_draw = mixed_frac = grazing = self_return = None
    if p.laser_mixed_prob > 0.0:
        mixed_draw = rng.random(n)
        mixed_frac = rng.random(n)
    if p.laser_grazing_loss_max > 0.0:
        grazing = rng.random(n)
    if math.isfinite(p.laser_self_return_from_rad):
        self_return = rng.uniform(p.laser_self_return_min_m, p.laser_self_return_max_m, n)
    return EffectDraws(mixed_draw, mixed_frac, grazing, self_return)


def apply_effects(
    true: FloatArray, angles: FloatArray, p: SimProfile, rng: np.random.Generator
) -> FloatArray:
    """The ranges a real laser reports for ``true`` (``inf`` = no return), before noise."""
    return apply_drawn_effects(true, angles, p, draw_effects(len(true), p, rng))


def apply_drawn_effects(
    true: FloatArray, angles: FloatArray, p: SimProfile, draws: EffectDraws
) -> FloatArray:
    """``apply_effects`` with its random values drawn already (``draw_effects``)."""
    r = np.array(true, dtype=float)
    n = len(r)
    if draws.mixed_draw is not None and draws.mixed_frac is not None:
        with np.errstate(invalid="ignore"):
            jump = np.abs(np.diff(r)) > p.laser_mixed_jump_m  # nan (inf - inf) is no jump
        jump &= np.isfinite(r[:-1]) & np.isfinite(r[1:])
        near = np.minimum(r[:-1], r[1:])
        far = np.maximum(r[:-1], r[1:])
        lo = np.full(n, np.nan)
        hi = np.full(n, np.nan)
        # a beam beside two jumps mixes with the first; either neighbour will do
        for side, sl in ((jump, slice(1, None)), (jump, slice(None, -1))):
            free = np.isnan(lo[sl]) & side
            lo[sl] = np.where(free, near, lo[sl])
            hi[sl] = np.where(free, far, hi[sl])
        mixed = ~np.isnan(lo) & (draws.mixed_draw < p.laser_mixed_prob)
        r = np.where(mixed, lo + draws.mixed_frac * (np.nan_to_num(hi) - np.nan_to_num(lo)), r)
    if draws.grazing is not None:
        increment = p.laser_angle_increment_rad
        lost = draws.grazing < grazing_loss(true, increment, p)
        r[lost] = np.inf
    if draws.self_return is not None:
        body = np.abs(np.asarray(angles)) >= p.laser_self_return_from_rad
        r = np.where(body, draws.self_return, r)
    return r
