"""Environments of the Lit Object view: the built-ins, lat-long images (.hdr, .exr
through OpenImageIO), BRDF Explorer's `.penv` probes (scene/ptex.py), their cube strip
and the importance-sampling tables.

Every environment is fixed to the camera (eye-space directions, y up). The cube strip
is BRDF Explorer's layout: six faces of F x F texels side by side (+X -X +Y -Y +Z -Z),
6F wide and F high; a point (u, v) of [0, 1]^2 on it is the cube point
`cube_point(u, v)` (the same formula as the shader's brdfx_cube_point).

Importance sampling (BRDF Explorer's "IBL IS"): a texel's probability is its luminance
(0.3, 0.59, 0.11) times (x^2 + y^2 + 1)^-1.5 (its solid angle), rows drawn from the
marginal CDF and columns from the row's conditional CDF, both inverted exactly
(piecewise linear: uniform within a texel), so the density of (u, v) is
6 F^2 w / sum(w). Unlike BRDF Explorer, whose unsized GL_RED CDF textures Mesa keeps in
8 bits (which makes its IS mode too dark), the tables here are float32.
"""
from __future__ import annotations

import os

import numpy as np

BUILT_IN = ("furnace", "spot", "sky")
FILE_FORMATS = (".hdr", ".exr", ".penv")
LUMINANCE = np.array([0.3, 0.59, 0.11])
FACE = 128          # texels per face side of a built-in's table
MAX_FACE = 512

_SPOT_AXIS = np.array([0.5, 0.7, 0.5]) / np.linalg.norm([0.5, 0.7, 0.5])
_SUN = np.array([-0.3, 0.8, 0.5]) / np.linalg.norm([-0.3, 0.8, 0.5])


def builtin(name: str, d: np.ndarray) -> np.ndarray:
    """(..., 3) radiance of a built-in along unit directions d (the shader's GLSL
    versions compute the same, scene/shader.py)."""
    d = np.asarray(d, np.float64)
    if name == "furnace":
        return np.ones(d.shape)
    if name == "spot":
        return np.where((d @ _SPOT_AXIS > 0.98480775)[..., None], 20.0, 0.05) * np.ones(3)
    t = np.sqrt(np.clip(d[..., 1], 0.0, None))[..., None]
    sky = (1 - t) * np.array([0.9, 0.95, 1.0]) + t * np.array([0.25, 0.45, 0.9])
    sky = np.where(d[..., 1:2] < 0, np.array([0.18, 0.17, 0.16]), sky)
    return np.where((d @ _SUN > 0.99862953)[..., None], np.array([60.0, 56.0, 48.0]), sky)


# The built-ins as GLSL functions of an eye-space direction d (the scene's shader and
# the page's both use them; builtin() above is the same in NumPy):
# - furnace: 1 everywhere (the white furnace test: a pixel shows the lobe's
#   directional albedo);
# - spot: 20 inside a cone of half-angle 10 deg around (0.5, 0.7, 0.5), else 0.05;
# - sky: a horizon-to-zenith blue gradient over the upper half (y up in eye space),
#   a dim grey ground, and a sun of radius 3 deg.
GLSL = {
    "furnace": "vec3 brdfx_env(vec3 d) { return vec3(1.0); }\n",
    "spot": """vec3 brdfx_env(vec3 d) {
    return dot(normalize(d), normalize(vec3(0.5, 0.7, 0.5))) > 0.98480775 ? vec3(20.0)
                                                                           : vec3(0.05);
}
""",
    "sky": """vec3 brdfx_env(vec3 d) {
    d = normalize(d);
    vec3 sun = normalize(vec3(-0.3, 0.8, 0.5));
    if (dot(d, sun) > 0.99862953) return vec3(60.0, 56.0, 48.0);
    if (d.y < 0.0) return vec3(0.18, 0.17, 0.16);
    float t = sqrt(d.y);
    return mix(vec3(0.9, 0.95, 1.0), vec3(0.25, 0.45, 0.9), t);
}
""",
}


def cube_point(u, v) -> np.ndarray:
    """The unnormalised cube point of (u, v) on the strip."""
    u, v = np.asarray(u, np.float64), np.asarray(v, np.float64)
    fu = u * 6.0
    face = np.minimum(fu.astype(int), 5)
    s, t = (fu - np.floor(fu)) * 2 - 1, v * 2 - 1
    one = np.ones_like(s)
    faces = [(one, t, -s), (-one, t, s), (s, one, -t), (s, -one, t), (s, t, one),
             (-s, t, -one)]
    out = np.zeros(u.shape + (3,))
    for k, f in enumerate(faces):
        m = face == k
        out[m] = np.stack(f, -1)[m]
    return out


def strip_coordinates(d: np.ndarray):
    """(u, v) on the strip of directions d: the inverse of cube_point."""
    d = np.asarray(d, np.float64)
    a = np.abs(d)
    x, y, z = d[..., 0], d[..., 1], d[..., 2]
    on_x = (a[..., 0] >= a[..., 1]) & (a[..., 0] >= a[..., 2])
    on_y = ~on_x & (a[..., 1] >= a[..., 2])
    with np.errstate(divide="ignore", invalid="ignore"):
        face = np.where(on_x, np.where(x > 0, 0, 1), np.where(on_y, np.where(y > 0, 2, 3),
                                                             np.where(z > 0, 4, 5)))
        m = np.where(on_x, a[..., 0], np.where(on_y, a[..., 1], a[..., 2]))
        px, py, pz = x / m, y / m, z / m
    s = np.choose(face, [-pz, pz, px, px, px, -px])
    t = np.choose(face, [py, py, -pz, pz, py, py])
    return (face + (s + 1) / 2) / 6, (t + 1) / 2


def texel_points(face: int) -> np.ndarray:
    """(F, 6F, 3) cube points of the strip's texel centres, row 0 at v = 0."""
    u = (np.arange(6 * face) + 0.5) / (6 * face)
    v = (np.arange(face) + 0.5) / face
    uu, vv = np.meshgrid(u, v)
    return cube_point(uu, vv)


class Environment:
    """An environment: its name, a lat-long image or a built-in, and (on request) its
    cube strip and importance tables."""

    def __init__(self, spec: str):
        self.spec = spec
        self.latlong = self.cube = None
        if spec.lower().endswith(".penv"):
            self.cube = read_penv(spec)
            self.face = self.cube.shape[0]
        elif spec not in BUILT_IN:
            self.latlong = read_latlong(spec)
            self.face = int(np.clip(self.latlong.shape[1] // 4, 16, MAX_FACE))
        else:
            self.face = FACE

    @property
    def built_in(self) -> bool:
        return self.latlong is None and self.cube is None

    def radiance(self, d: np.ndarray) -> np.ndarray:
        d = np.asarray(d, np.float64)
        d = d / np.linalg.norm(d, axis=-1, keepdims=True)
        if self.cube is not None:          # the probe's texel along d
            u, v = strip_coordinates(d)
            f = self.face
            col = np.clip((u * 6 * f).astype(int), 0, 6 * f - 1)
            row = np.clip((v * f).astype(int), 0, f - 1)
            return self.cube[row, col].astype(np.float64)
        if self.latlong is None:
            return builtin(self.spec, d)
        return lookup_latlong(self.latlong, d)

    def strip(self) -> np.ndarray:
        """(F, 6F, 3) float32 radiance at the strip's texel centres."""
        if self.cube is not None:
            return self.cube
        return self.radiance(texel_points(self.face)).astype(np.float32)

    def tables(self):
        """(cdf, pdf): float32 CDFs (F + 1 over rows, then F rows of 6F + 1 over
        columns) and the (F, 6F) density of (u, v); None where the environment is
        black (sampled uniformly then)."""
        f = self.face
        p = texel_points(f)
        w = np.maximum(self.strip() @ LUMINANCE, 0.0) * np.sum(p * p, -1) ** -1.5
        total = w.sum()
        if not total > 0:
            return None
        rows = w.sum(1)
        row_cdf = np.concatenate([[0.0], np.cumsum(rows)]) / total
        safe = np.where(rows > 0, rows, 1.0)[:, None]
        col_cdf = np.concatenate([np.zeros((f, 1)), np.cumsum(w, 1)], 1) / safe
        col_cdf[:, -1] = 1.0
        row_cdf[-1] = 1.0
        pdf = 6.0 * f * f * w / total
        return (np.concatenate([row_cdf, col_cdf.reshape(-1)]).astype(np.float32),
                pdf.astype(np.float32))


def identity(spec: str) -> str:
    """What pictures under an environment depend on: a built-in's name, or the
    image file's SHA-256."""
    if spec in BUILT_IN:
        return spec
    import hashlib
    from ..brdf.file import read_bytes
    from ..errors import BrdfxError
    if os.path.splitext(spec)[1].lower() not in FILE_FORMATS:
        raise BrdfxError(f"--env: not {', '.join(BUILT_IN)}, a lat-long image (.hdr, "
                         ".exr) or a light probe (.penv)", spec)
    return "sha256:" + hashlib.sha256(read_bytes(spec, 512 << 20)).hexdigest()


def read_penv(path: str) -> np.ndarray:
    """BRDF Explorer's probe: a Ptex cube map of six equal square faces (+X -X +Y -Y +Z
    -Z), packed side by side and flipped vertically, as BRDF Explorer uploads it:
    the (F, 6F, 3) float32 strip."""
    from . import ptex
    from ..brdf.file import read_bytes
    from ..errors import BrdfxError
    faces = ptex.read(path, read_bytes(path, 512 << 20))
    f = faces[0].shape[0] if faces else 0
    if len(faces) != 6 or any(x.shape[:2] != (f, f) or x.shape[2] < 3 for x in faces) \
            or not 1 <= f <= MAX_FACE:
        raise BrdfxError("a light probe is six equal square faces of 3 channels "
                         f"(found {len(faces)} faces)", path)
    strip = np.concatenate([x[..., :3] for x in faces], axis=1)[::-1]
    if not np.isfinite(strip).all() or (strip < 0).any():
        raise BrdfxError("the probe holds negative or non-finite values", path)
    return np.ascontiguousarray(strip, np.float32)


def read_latlong(path: str) -> np.ndarray:
    """(H, W, 3) float32 of a lat-long .hdr or .exr (OpenImageIO), BrdfxError naming
    the file otherwise."""
    from ..brdf.file import read_bytes
    from ..errors import BrdfxError
    ext = os.path.splitext(path)[1].lower()
    if ext not in FILE_FORMATS:
        raise BrdfxError(f"--env: not {', '.join(BUILT_IN)}, a lat-long image (.hdr, "
                         ".exr) or a light probe (.penv)", path)
    read_bytes(path, 512 << 20)          # exists, is a file, within the limit
    try:
        import OpenImageIO as oiio
    except ImportError:
        raise BrdfxError("reading an environment image needs OpenImageIO (pip install "
                         "OpenImageIO, or the extra .[scene])", path) from None
    inp = oiio.ImageInput.open(path)
    if inp is None:
        raise BrdfxError(f"not a readable image: {oiio.geterror()[:160]}", path)
    try:
        img = inp.read_image("float")
        channels = inp.spec().nchannels
    finally:
        inp.close()
    if img is None or img.ndim != 3 or channels < 3:
        raise BrdfxError("the image needs 3 colour channels", path)
    img = np.asarray(img[..., :3], np.float32)
    if not np.isfinite(img).all() or (img < 0).any():
        raise BrdfxError("the image holds negative or non-finite values", path)
    return img


def lookup_latlong(img: np.ndarray, d: np.ndarray) -> np.ndarray:
    """Bilinear radiance of a lat-long image along unit directions (row 0 = up)."""
    h, w = img.shape[:2]
    u = (0.5 + np.arctan2(d[..., 0], -d[..., 2]) / (2 * np.pi)) * w - 0.5
    v = np.arccos(np.clip(d[..., 1], -1, 1)) / np.pi * h - 0.5
    x0, y0 = np.floor(u).astype(int), np.floor(v).astype(int)
    fx, fy = (u - x0)[..., None], (v - y0)[..., None]
    y0c, y1c = np.clip(y0, 0, h - 1), np.clip(y0 + 1, 0, h - 1)
    x0w, x1w = x0 % w, (x0 + 1) % w
    top = img[y0c, x0w] * (1 - fx) + img[y0c, x1w] * fx
    bottom = img[y1c, x0w] * (1 - fx) + img[y1c, x1w] * fx
    return (top * (1 - fy) + bottom * fy).astype(np.float64)


def exr_bytes(linear: np.ndarray) -> bytes:
    """The linear image as a float OpenEXR file (OpenImageIO), marked as brdfx's in its
    "Software" attribute (outputs.written_by_brdfx reads it)."""
    import tempfile
    import OpenImageIO as oiio
    from .. import outputs
    h, w = linear.shape[:2]
    with tempfile.TemporaryDirectory(prefix="brdfx-exr-") as d:
        path = os.path.join(d, "image.exr")
        spec = oiio.ImageSpec(w, h, 3, "float")
        spec.attribute("Software", outputs.GENERATOR)
        out = oiio.ImageOutput.create(path)
        if out is None or not out.open(path, spec):
            raise RuntimeError(f"OpenImageIO cannot write EXR: {oiio.geterror()}")
        try:
            out.write_image(np.ascontiguousarray(linear, np.float32))
        finally:
            out.close()
        with open(path, "rb") as f:
            return f.read()
