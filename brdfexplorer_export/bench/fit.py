"""`brdfx fit`'s own piece: the tolerance a display can show.

The fit itself is `choose.select(..., evaluator=True, whole_files=True)`: every
registry method and fitted family member of `lobes.FITTED_CANDIDATES` in every
delivery that serves the request, verified in float32 on Mesa and through the
project's GLSL evaluator (the larger error counting), costed on the targets (GPU
compiler targets: the whole exported file), chosen by the rule of `brdfx select`.
"""
from __future__ import annotations

import math

from ..errors import BrdfxError


def display_tolerance(exposure: float, gamma: float, bits: int = 8) -> float:
    """The lobe's absolute tolerance that keeps every displayed code within half a step.

    A lobe value L is displayed as v = min(E L, 1)^(1/G) (exposure E, display gamma G)
    and quantised to steps of 1/(2^bits - 1); an error d in L is invisible when it
    moves v by at most half a step, h = 0.5 / (2^bits - 1), from every L. For G >= 1
    v is concave in L, so the largest move is at black: v(d) - v(0) = (E d)^(1/G) <= h,
    d <= h^G / E. For G < 1 v is convex and the largest move is just below white
    (E L = 1): 1 - (1 - E d)^(1/G) <= h, d <= (1 - (1 - h)^G) / E. With E = G = 1 this
    is h itself, 0.5/255 for 8 bits (the default tolerance).
    """
    if not (math.isfinite(exposure) and exposure > 0 and math.isfinite(gamma) and gamma > 0):
        raise BrdfxError(f"exposure and gamma must be positive, got {exposure:g}, {gamma:g}")
    h = 0.5 / (2 ** bits - 1)
    if gamma >= 1.0:
        return h ** gamma / exposure
    return (1.0 - (1.0 - h) ** gamma) / exposure
