"""BRDF Explorer's Lit Object view, headless: a .brdf file's own GLSL lighting an
object under a directional light or an environment, rendered in Mesa.

    img = scene.render(bf, Scene(object="sphere", light="ibl", env="furnace"))
    img.linear      # (size, size, 3) float64: colour / samples, before exposure
    img.mask        # (size, size) bool: pixels the object covers
    img.display()   # BRDF Explorer's display: x 2^exposure, ^(1/gamma), 8-bit

The renderer follows shared/BRDF_EXPLORER.md ("The Lit Object view"): an orthographic
camera on [-1, 1]^2, the view vector (0, 0, 1) in eye space, the environment fixed to
the camera; per pixel and sample, BRDF Explorer's sample sequence (stepSize 271,
totalSamples 4065: u = fract(hash(x, y) / 2^32 + i / 4065), v = the radical inverse of
i XOR hash(hash(x, y), 1000)) picks a point p on the unit cube's six faces, and the
sample adds env(p) * max(BRDF(L, V, +Z, +X, +Y), 0) * max(L.z, 0) * 24 |p|^-3 with L
and V in the pixel's tangent frame. Each pixel's samples run in one GL invocation
(scene/shader.py), so only the pixel's normal crosses to Mesa, never the samples.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import numpy as np

from . import env, objects, shader

OBJECTS = objects.BUILT_IN
LIGHTS = ("ibl", "directional")
ENVS = env.BUILT_IN
SAMPLINGS = ("uniform", "importance")
TOTAL_SAMPLES = 4065       # BRDF Explorer's totalSamples (15 samples x 271 passes)
STEP = 271                 # its stepSize: pass p takes samples p, p + 271, ...


@dataclass(frozen=True)
class Scene:
    object: str = "sphere"
    light: str = "ibl"
    env: str = "furnace"
    samples: int = TOTAL_SAMPLES
    size: int = 512
    theta_in: float = 45.0     # the directional light, in eye space
    phi_in: float = 45.0
    exposure: float = 0.0
    gamma: float = 2.2
    scramble: int = 0          # 0: BRDF Explorer's sequence; k: another (noise floor)
    sampling: str = "uniform"  # or "importance" (of the environment, as "IBL IS")

    def describe(self) -> str:
        light = ("directional light at theta %g, phi %g deg" % (self.theta_in, self.phi_in)
                 if self.light == "directional" else
                 f"{self.env} environment, {self.samples} samples per pixel"
                 + (", importance-sampled" if self.sampling == "importance" else ""))
        return f"{self.object}, {light}, {self.size} x {self.size}"


@dataclass
class Image:
    scene: Scene
    linear: np.ndarray         # (size, size, 3): the object's colour / samples
    mask: np.ndarray           # (size, size): covered pixels
    background: np.ndarray     # (size, size, 3): what BRDF Explorer shows behind it
    nonfinite: int = 0         # samples whose BRDF was inf or NaN (counted as 0)
    extra: dict = field(default_factory=dict)

    def shown_linear(self) -> np.ndarray:
        """The whole image in linear light: the object over its background."""
        return np.where(self.mask[..., None], self.linear, self.background)

    def display(self) -> np.ndarray:
        """8-bit RGB as BRDF Explorer shows it: x 2^exposure, ^(1/gamma), rounded."""
        return to_display(self.shown_linear(), self.scene.exposure, self.scene.gamma)

    def centre(self) -> np.ndarray:
        """The linear colour of the pixel at the image's centre (just right of and below
        it for an even size, as the framebuffer has no centre pixel)."""
        c = self.scene.size // 2
        return self.linear[c, c]


def to_display(linear, exposure: float = 0.0, gamma: float = 2.2) -> np.ndarray:
    x = np.nan_to_num(np.asarray(linear, np.float64) * 2.0 ** exposure, nan=0.0,
                      posinf=1.0, neginf=0.0)
    x = np.clip(x, 0.0, 1.0) ** (1.0 / gamma)
    return np.round(x * 255.0).astype(np.uint8)


def render(bf, scene: Scene, params=None, progress=None) -> Image:
    """The Lit Object image of BrdfFile bf (its defaults, overridden by params): a
    pure function of the file's text, the scene, the code and Mesa, kept in the
    result cache."""
    return render_many([bf], scene, [params], progress)[0]


def render_many(bfs, scene: Scene, params=None, progress=None) -> list[Image]:
    """render() of several files: those not in the result cache in one pass that shares
    every sample direction and environment lookup (shader.shade_many); each image the
    same as its own render()'s, bit for bit."""
    from .. import cache
    params = list(params or [None] * len(bfs))
    gbuf = objects.gbuffer(scene.object, scene.size)
    store = cache.store()
    keys = [_parts(bf, scene, p) for bf, p in zip(bfs, params)]
    got = [store.get("scene", k) for k in keys]
    todo = [i for i, g in enumerate(got) if g is None]
    # the same text with the same settings renders once
    unique = list({cache.key("scene", keys[i]): i for i in todo}.values())
    if unique:
        shaded = shader.shade_many([bfs[i] for i in unique], gbuf, scene,
                                   [params[i] for i in unique], progress)
        for i, (linear, bad) in zip(unique, shaded):
            value = (linear.astype(np.float32), bad)
            store.put("scene", keys[i], value)
        for i in todo:
            got[i] = store.get("scene", keys[i])
    return [_image(scene, gbuf, linear, bad) for linear, bad in got]


def _image(scene: Scene, gbuf, linear, bad) -> Image:
    out = np.zeros((scene.size, scene.size, 3))
    out[gbuf.mask] = linear
    if scene.light == "directional":
        background = np.full_like(out, 0.1)          # BRDF Explorer's "No IBL" grey
    else:
        background = shader.background(scene.env, scene.size)
    return Image(scene, out, gbuf.mask, background, bad)


def key(bf, scene: Scene, params=None) -> str:
    """The result cache's key of an image (what it is a pure function of)."""
    from .. import cache
    return cache.key("scene", _parts(bf, scene, params))


def _parts(bf, scene: Scene, params) -> tuple:
    """What an image depends on: the file's text as inserted, the settings, the scene,
    the object's and environment's identity, and Mesa (its renderer, its driver's
    files, the variables that steer it)."""
    from ..backends import gl, identity
    info = gl.context().info
    return (bf.uniform_declarations() + bf.shader, sorted((params or {}).items()),
            dataclasses.astuple(scene), objects.identity(scene.object),
            env.identity(scene.env), info.get("GL_RENDERER"), info.get("GL_VERSION"),
            identity.loaded(("libgallium", "_dri.so", "libLLVM")),
            identity.environment(identity.GL_PREFIXES))


def albedo(bf, params=None, samples: int = 16 * TOTAL_SAMPLES) -> np.ndarray:
    """The furnace albedo at normal view, integral of max(f, 0) N.L over the sphere of
    directions with V = N: what one pixel facing the camera shows under the furnace."""
    from .. import cache
    gbuf = objects.GBuffer(np.ones((1, 1), bool), np.array([[0.0, 0.0, 1.0]], np.float32),
                           np.array([[0, 0]], np.int32))
    sc = Scene(samples=samples, size=1)
    return cache.get_or_compute("albedo", _parts(bf, sc, params),
                                lambda: shader.shade(bf, gbuf, sc, params)[0][0])
