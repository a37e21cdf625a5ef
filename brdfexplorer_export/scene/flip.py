"""FLIP, NVIDIA's perceptual difference of two images (flip-evaluator, BSD-3): the one
door to it, for `brdfx compare`, `select --scene` and the paper's lit-view claims."""
from __future__ import annotations

import numpy as np

from ..errors import BrdfxError


def flip(ref, test, hdr: bool) -> np.ndarray:
    """The FLIP error map of two images (HDR: linear; LDR: displayed, in [0, 1])."""
    try:
        import flip_evaluator
    except ImportError:
        raise BrdfxError("FLIP needs NVIDIA's flip-evaluator (pip install "
                         "flip-evaluator)") from None
    err, _, _ = flip_evaluator.evaluate(np.ascontiguousarray(ref, np.float32),
                                        np.ascontiguousarray(test, np.float32),
                                        "HDR" if hdr else "LDR", inputsRGB=not hdr,
                                        applyMagma=False)
    return np.asarray(err, np.float64).reshape(ref.shape[:2])


def ldr(img) -> np.ndarray:
    """A scene.Image as FLIP's LDR input: the displayed 8-bit colours in [0, 1]."""
    return img.display().astype(np.float32) / 255.0


def stats(flip_map, mask) -> dict:
    """mean, p95, p99 and max of a FLIP map over mask (the whole map if empty)."""
    v = flip_map[mask] if mask.any() else flip_map.reshape(-1)
    return {"mean": float(v.mean()), "p95": float(np.quantile(v, 0.95)),
            "p99": float(np.quantile(v, 0.99)), "max": float(v.max())}
