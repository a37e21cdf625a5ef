"""The scene as the tolerance (`select --scene OBJECT:ENV[:LIGHT] --max-flip X`): a
candidate is good enough when its Lit Object image stays within X of pow's, by FLIP,
at every sampled n of the range.

Each candidate is exported as the .brdf file `export --auto` would write for it, and
rendered beside the exported blinn_phong.brdf at the same n, from the same sample
directions (BRDF Explorer's sequence), so the FLIP is the lobes' difference, not Monte
Carlo noise. Every image is a pure function of the file's text, the scene and Mesa,
and is kept in the result cache (scene.render); candidates whose files are the same
text render once.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from .. import cache, lobes, scene
from ..brdf import export
from ..errors import BrdfxError
from ..scene.flip import flip, ldr, stats

FLIP_STATS = ("mean", "p99")
SCENE_N = 3            # sampled n: the range's ends and its geometric middle


@dataclass(frozen=True)
class SceneSpec:
    object: str
    env: str
    light: str = "ibl"

    @classmethod
    def parse(cls, text: str) -> "SceneSpec":
        parts = text.split(":")
        if len(parts) not in (2, 3) or not all(parts):
            raise BrdfxError(f"--scene {text!r}: expected OBJECT:ENV[:LIGHT], e.g. "
                             "teapot:sky or sphere:furnace:ibl")
        light = parts[2] if len(parts) == 3 else "ibl"
        if light not in scene.LIGHTS:
            raise BrdfxError(f"--scene {text!r}: light {light!r} is not "
                             f"{' or '.join(scene.LIGHTS)}")
        from ..scene import env, objects
        objects.identity(parts[0])
        env.identity(parts[1])
        return cls(parts[0], parts[1], light)

    def describe(self) -> str:
        return f"{self.object}:{self.env}:{self.light}"


def scene_ns(lo: float, hi: float) -> list[float]:
    """The n at which the scene is judged: lo, the geometric middle, hi (rounded to
    integers above 2, as sliders are set)."""
    if hi <= lo:
        return [lo]
    mid = math.sqrt(lo * hi)
    ns = [lo, round(mid) if mid > 2 else mid, hi]
    return sorted(set(ns))


def _file(spec):
    return export.build(spec)


def _pow_file(lo: float, hi: float):
    m = lobes.get("blinn_phong")
    return _file(export.ExportSpec("blinn_phong", (m.name,), lobes.Delivery(
        mode=lobes.default_mode(m), n_range=(lo, hi))))


def flip_of(ref: scene.Image, test: scene.Image, stat: str) -> float:
    return stats(flip(ldr(ref), ldr(test), False), ref.mask | test.mask)[stat]


def judge(candidates, lo: float, hi: float, spec: SceneSpec, export_spec, stat: str = "p99",
          size: int = 256, samples: int = scene.TOTAL_SAMPLES, max_flip=None,
          progress=None) -> None:
    """Set each live candidate's max_error to its worst scene FLIP over scene_ns and
    worst_n to where; extra["scene_flip"] holds each n's value. export_spec(variant,
    lo, hi) is the ExportSpec of a candidate's file (choose.export_spec). With max_flip, a
    candidate over it at one n is not rendered at the others (it cannot win; its
    error is then the FLIP where it failed, at least its worst)."""
    if stat not in FLIP_STATS:
        raise BrdfxError(f"--flip-stat must be {' or '.join(FLIP_STATS)}, not {stat!r}")
    sc = scene.Scene(object=spec.object, env=spec.env, light=spec.light, size=size,
                     samples=samples)
    ref_file = _pow_file(lo, hi)
    live = [c for c in candidates if c.variant is not None]
    files = {id(c): _file(export_spec(c.variant, lo, hi)) for c in live}
    flips = {id(c): {} for c in live}
    failed = set()
    for n in scene_ns(lo, hi):
        # pow and every candidate still in the running, in one pass: shared samples
        batch = [c for c in live if id(c) not in failed and _serves(c, n)]
        if progress:
            progress(f"scene {spec.describe()} at n = {n:g}: pow and {len(batch)} "
                     "candidates in one pass")
        setting = (lambda bf: {"n": n} if _has_n(bf) else None)   # noqa: E731
        ref_key = scene.key(ref_file, sc, setting(ref_file))
        keys = {id(c): (ref_key, scene.key(files[id(c)], sc, setting(files[id(c)])),
                        stat, flip_version()) for c in batch}
        store = cache.store()
        for c in batch:                # a FLIP is a pure function of its two images
            hit = store.get("scene-flip", keys[id(c)])
            if hit is not None:
                flips[id(c)][n] = hit
        todo = [c for c in batch if n not in flips[id(c)]]
        if todo:
            bfs = [ref_file] + [files[id(c)] for c in todo]
            imgs = scene.render_many(bfs, sc, [setting(bf) for bf in bfs])
            for c, img in zip(todo, imgs[1:]):
                flips[id(c)][n] = flip_of(imgs[0], img, stat)
                store.put("scene-flip", keys[id(c)], flips[id(c)][n])
        for c in batch:
            if max_flip is not None and flips[id(c)][n] > max_flip:
                failed.add(id(c))     # it cannot win: not rendered at the other n
    for c in live:
        got = flips[id(c)]
        c.extra["scene_flip"] = {f"{n:g}": v for n, v in got.items()}
        worst = max(got, key=got.get) if got else None
        c.max_error = got[worst] if worst is not None else None
        c.worst_n = worst


def flip_version() -> str:
    from importlib import metadata
    try:
        return "flip-evaluator " + metadata.version("flip-evaluator")
    except metadata.PackageNotFoundError:
        return "flip-evaluator ?"


def _serves(c, n: float) -> bool:
    """A literal candidate serves its own n alone."""
    d = c.variant.delivery
    return not (d is not None and d.mode == "literal" and abs(d.n - n) > 1e-9)


def _has_n(bf) -> bool:
    return any(p.name == "n" for p in bf.parameters)
