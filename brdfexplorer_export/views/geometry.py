"""BRDF Explorer's views as sample geometry: which (L, V, N, X, Y) each view evaluates.

Everything here reproduces BRDF Explorer's shader templates and widgets (read from
wdas/brdf: PlotPolarWidget.cpp + brdftemplate2D.vert, PlotCartesianWidget.cpp +
brdftemplateAnglePlot.vert, LitSphereWidget.cpp + brdftemplatesphere.frag,
Plot3DWidget.cpp + brdftemplate3D.vert); see shared/BRDF_EXPLORER.md. Drawing is in
plots.py; this module only computes numbers, so tests can check them directly.

- incident direction L = (sin ti cos pi, sin ti sin pi, cos ti), defaults 45, 45 deg;
- polar plot: 361 samples a = 0 .. 180 deg in 0.5 deg steps, y = a - 90 deg,
  V = (sin y cos pi, sin y sin pi, cos y); plotted at radius b in screen direction
  (cos a, sin a), so the incident side is on the left (a > 90) and the mirror side
  on the right; a negative b is drawn through the origin, as the GL template does;
- the plotted value b = dot(BRDF, mask) (luminance (0.3, 0.59, 0.11) or one channel),
  times N.L with the "multiply by N.L" option, then log10(b + 1) with "log plot";
- cartesian plot: theta_V from -90 to 90 deg (361 samples here), V = (sin(-tv) cos pv,
  sin(-tv) sin pv, cos tv) with pv locked to the incident phi by default, so positive
  theta_V is the mirror side;
- lit sphere: a unit sphere seen orthographically from +z (V = (0, 0, 1)), per-pixel
  normal N, tangent X = normalize(cross((0,1,0), N)), bitangent Y = cross(N, X); a
  directional light from L whose theta is doubled by default ("Double theta" is on in
  BRDF Explorer); pixel = clamp(pow(max(BRDF, 0) * N.L * brightness * 2^exposure,
  1/gamma), 0, 1) with gamma 2.2, exposure 0, N.L on by default; background 0.25 grey;
  the sphere fills 1/1.1 of the smaller image side. Where N.L < 0 the product is
  negative and pow() of it is undefined in GLSL; here such pixels are black (0), and
  the light direction is computed in floats as BRDF Explorer's is, so the shadow line
  (N.L = 0) has the same sign; the image is written with GL's 8-bit rounding.
- 3D lobe: V over the upper hemisphere, the surface point V * b.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..brdf.frame import (N, X, Y, direction, incident_direction,  # noqa: F401
                          mirror_direction)
from ..errors import BrdfxError

LUMINANCE = (0.3, 0.59, 0.11)
MASKS = {"lum": LUMINANCE, "r": (1.0, 0.0, 0.0), "g": (0.0, 1.0, 0.0), "b": (0.0, 0.0, 1.0)}
POLAR_SAMPLES = 361            # a = 0 .. 180 deg, 0.5 deg steps
CARTESIAN_SAMPLES = 361        # theta_V = -90 .. 90 deg, 0.5 deg steps
SPHERE_MARGIN = 1.1            # LitSphereWidget::sphereMargin
SPHERE_BACKGROUND = 0.25       # glClearColor(0.25, 0.25, 0.25)


# ---------------------------------------------------------------- directions

def polar_angles() -> np.ndarray:
    """The 361 screen angles a (radians): 0 .. pi in pi/360 steps (PlotPolarWidget)."""
    return np.arange(POLAR_SAMPLES) * (np.pi / 360.0)


def polar_view_directions(phi_deg: float = 45.0) -> np.ndarray:
    """V for each polar sample: y = a - 90 deg, V = (sin y cos phi, sin y sin phi, cos y)."""
    y = polar_angles() - np.pi / 2.0
    return direction(y, np.radians(phi_deg))


def cartesian_thetas() -> np.ndarray:
    """theta_V (radians) of the cartesian plot: -90 .. 90 deg in 0.5 deg steps."""
    return np.radians(np.linspace(-90.0, 90.0, CARTESIAN_SAMPLES))


def cartesian_view_directions(phi_v_deg: float = 45.0) -> np.ndarray:
    """V = (sin(-tv) cos pv, sin(-tv) sin pv, cos tv) (brdftemplateAnglePlot.vert)."""
    return direction(-cartesian_thetas(), np.radians(phi_v_deg))


# ---------------------------------------------------------------- plotted value

def mask_of(channel: str) -> np.ndarray:
    try:
        return np.asarray(MASKS[channel], dtype=np.float64)
    except KeyError:
        raise BrdfxError(f"unknown channel {channel!r} (choose from "
                         f"{', '.join(MASKS)})") from None


def plotted_value(rgb, L, channel: str = "lum", ndotl: bool = False,
                  log: bool = False) -> np.ndarray:
    """b = dot(rgb, mask); b *= N.L with ndotl; b = log10(b + 1) with log.

    Computed in the dtype of rgb (float32 for what BRDF Explorer shows), like the
    template: `b = dot(bRes, colorMask)`, `b *= dot(normal, L)`, `log(b+1)*0.4343`.
    """
    rgb = np.asarray(rgb)
    dtype = rgb.dtype if rgb.dtype in (np.float32, np.float64) else np.float64
    b = rgb @ mask_of(channel).astype(dtype)
    if ndotl:
        b = b * np.asarray(L, dtype=dtype)[..., 2]
    if log:
        with np.errstate(invalid="ignore", divide="ignore"):
            b = np.log10(b + 1)
    return b


# ---------------------------------------------------------------- samples of a view

@dataclass
class Curve:
    """One plotted line: the directions evaluated and the value b at each."""
    L: np.ndarray          # (3,), or (S, 3) where L moves too (theta_H, theta_D)
    V: np.ndarray          # (S, 3)
    angle: np.ndarray      # (S,) screen angle a (polar) or theta_V (cartesian), radians
    rgb: np.ndarray        # (S, 3) the BRDF's value
    b: np.ndarray          # (S,) the plotted value (mask, N.L, log applied)

    @property
    def xy(self) -> np.ndarray:
        """Polar plot points: radius b in screen direction (cos a, sin a)."""
        return np.stack([self.b * np.cos(self.angle), self.b * np.sin(self.angle)], -1)


def polar_curve(program, theta_in=45.0, phi_in=45.0, params=None, channel="lum",
                ndotl=False, log=False, precision="float32") -> Curve:
    L = incident_direction(theta_in, phi_in)
    V = polar_view_directions(phi_in)
    rgb = program.evaluate(L, V, N, X, Y, params=params, precision=precision)
    return Curve(L, V, polar_angles(), rgb, plotted_value(rgb, L, channel, ndotl, log))


def cartesian_curve(program, theta_in=45.0, phi_in=45.0, phi_v=None, params=None,
                    channel="lum", ndotl=False, log=False, precision="float32") -> Curve:
    L = incident_direction(theta_in, phi_in)
    V = cartesian_view_directions(phi_in if phi_v is None else phi_v)
    rgb = program.evaluate(L, V, N, X, Y, params=params, precision=precision)
    return Curve(L, V, cartesian_thetas(), rgb, plotted_value(rgb, L, channel, ndotl, log))


def sphere_light(theta_in=45.0, phi_in=45.0, double_theta=True) -> np.ndarray:
    """The lit sphere's light direction as BRDF Explorer computes it: in C++ floats
    (LitSphereWidget: theta in radians as a float, doubled, sin/cos rounded to float).
    This decides the shadow line: at theta 2 x 45 deg, cos is -4.4e-8 in float, not
    6e-17, so a pixel whose N.L is 0 in exact arithmetic gets N.L < 0 and is drawn
    black, as BRDF Explorer draws it."""
    f = np.float32
    t = f(np.radians(theta_in))
    if double_theta:
        t = f(t * f(2.0))
    p = f(np.radians(phi_in))
    st, ct = f(np.sin(np.float64(t))), f(np.cos(np.float64(t)))
    sp, cp = f(np.sin(np.float64(p))), f(np.cos(np.float64(p)))
    return np.array([st * cp, st * sp, ct], dtype=np.float32).astype(np.float64)


def to_8bit(image) -> np.ndarray:
    """GL's conversion of a [0, 1] colour to an 8-bit framebuffer: round(x * 255)
    (BRDF Explorer's grey 0.25 background is 64, a full 1.0 is 255)."""
    return np.round(np.clip(np.asarray(image, dtype=np.float64), 0.0, 1.0) * 255.0
                    ).astype(np.uint8)


def sphere_geometry(size: int = 256):
    """(mask, N, X, Y) for a size x size image, row 0 at the top, seen from +z."""
    px = (np.arange(size) + 0.5) / size * 2.0 - 1.0
    u = px * SPHERE_MARGIN                     # screen x = world x
    v = -px * SPHERE_MARGIN                    # row 0 is the top: world y = +margin
    xs, ys = np.meshgrid(u, v)
    r2 = xs * xs + ys * ys
    inside = r2 < 1.0
    z = np.sqrt(np.clip(1.0 - r2, 0.0, None))
    n = np.stack([xs, ys, z], axis=-1)[inside]
    t = np.cross(np.array([0.0, 1.0, 0.0]), n)
    t /= np.linalg.norm(t, axis=-1, keepdims=True)
    b = np.cross(n, t)
    return inside, n, t, b


@dataclass
class SphereImage:
    image: np.ndarray
    radiance: np.ndarray
    inside: np.ndarray
    nonfinite: int

    def __iter__(self):       # image, radiance, inside = sphere_image(...)
        return iter((self.image, self.radiance, self.inside))


def shader_dot(a, b, dtype=np.float32):
    """dot(a, b) summed in the shader's order and precision, so that a BRDF that
    divides by dot(N, L) and is then multiplied by it cancels as it does on the GPU
    (at the terminator N.L is at rounding level and any other rounding explodes)."""
    a = np.asarray(a).astype(dtype)
    b = np.asarray(b).astype(dtype)
    return (a[..., 0] * b[..., 0] + a[..., 1] * b[..., 1]) + a[..., 2] * b[..., 2]


def sphere_image(program, theta_in=45.0, phi_in=45.0, params=None, size=256,
                 exposure=0.0, gamma=2.2, brightness=1.0, ndotl=True, double_theta=True,
                 precision="float32"):
    """BRDF Explorer's lit sphere: image (size, size, 3) in [0, 1], the linear
    radiance before exposure and gamma, the inside mask, and how many pixels had a
    non-finite BRDF value on the lit side (drawn black, as are all non-finite
    pixels; e.g. 1/N.L exactly on the terminator)."""
    inside, n, t, bt = sphere_geometry(size)
    L = sphere_light(theta_in, phi_in, double_theta)
    V = np.array([0.0, 0.0, 1.0])
    rgb = program.evaluate(L, V, n, t, bt, params=params, precision=precision)
    dtype = np.float32 if precision == "float32" else np.float64
    rgb = rgb.astype(dtype)
    bad = ~np.all(np.isfinite(rgb), axis=-1)      # inf/NaN: drawn black, counted
    rgb = np.where(bad[:, None], 0, rgb)
    b = np.maximum(rgb, 0)                        # in the shader's precision, like
    if ndotl:                                     # b *= dot(normal, incidentVector)
        b = b * shader_dot(n, L, dtype)[:, None]
    b = b.astype(np.float64)
    radiance = np.zeros((size, size, 3))
    radiance[inside] = b
    with np.errstate(invalid="ignore", over="ignore"):
        scaled = b * brightness * 2.0 ** exposure
        shown = np.where(scaled > 0, np.power(np.where(scaled > 0, scaled, 1.0),
                                              1.0 / gamma), 0.0)
    shown = np.clip(np.nan_to_num(shown, nan=0.0, posinf=1.0), 0.0, 1.0)
    image = np.full((size, size, 3), SPHERE_BACKGROUND)
    image[inside] = shown
    lit = shader_dot(n, L, np.float64) > 0
    return SphereImage(image, radiance, inside, int((bad & lit).sum()))


def hemisphere_grid(n_theta: int = 46, n_phi: int = 97):
    """V over the closed upper hemisphere: theta 0 .. 90 deg, phi 0 .. 360 deg."""
    th = np.radians(np.linspace(0.0, 90.0, n_theta))
    ph = np.radians(np.linspace(0.0, 360.0, n_phi))
    tt, pp = np.meshgrid(th, ph, indexing="ij")
    return tt, pp, direction(tt, pp)


def lobe3d_surface(program, theta_in=45.0, phi_in=45.0, params=None, channel="lum",
                   ndotl=False, log=False, n_theta=46, n_phi=97, precision="float32"):
    """(points (T, P, 3) = V * b, b (T, P), L): the 3D lobe as BRDF Explorer draws it."""
    L = incident_direction(theta_in, phi_in)
    _, _, V = hemisphere_grid(n_theta, n_phi)
    rgb = program.evaluate(L, V, N, X, Y, params=params, precision=precision)
    b = plotted_value(rgb, L, channel, ndotl, log)
    return V * b[..., None], b, L


# ---------------------------------------------------------------- theta_H, theta_D
# BRDF Explorer's theta_H and theta_D plots (brdftemplateAnglePlotThetaH/D): N = z;
# L = N turned by theta_D about X, then by theta_H about Y; H = N turned by theta_H
# about Y; V = L mirrored about H. One angle sweeps 0 .. 90 deg in 0.5 deg steps, the
# other is the view's slider.
HALF_SAMPLES = 181


def half_angles() -> np.ndarray:
    """The swept angle (radians) of the theta_H and theta_D plots: 0 .. 90 deg."""
    return np.radians(np.arange(HALF_SAMPLES) * 0.5)


def _rotate(v, axis, angle):
    """v turned by angle about the unit axis (Rodrigues, as BRDF Explorer's rotate)."""
    angle = np.asarray(angle, dtype=np.float64)[..., None]
    n = axis * (v @ axis)[..., None]
    return n + np.cos(angle) * (v - n) + np.sin(angle) * np.cross(axis, v)


def half_difference_directions(theta_h, theta_d):
    """(L, V) for half and difference angles (radians, broadcast against each other)."""
    theta_h, theta_d = np.broadcast_arrays(np.asarray(theta_h, np.float64),
                                           np.asarray(theta_d, np.float64))
    N, X, Y = (np.array(a, np.float64) for a in ((0, 0, 1), (1, 0, 0), (0, 1, 0)))
    L = _rotate(_rotate(np.broadcast_to(N, theta_d.shape + (3,)), X, theta_d), Y, theta_h)
    H = _rotate(np.broadcast_to(N, theta_h.shape + (3,)), Y, theta_h)
    V = 2.0 * (L * H).sum(-1, keepdims=True) * H - L
    return L, V


def theta_h_curve(program, theta_d=0.0, params=None, channel="lum", ndotl=False,
                  log=False, precision="float32") -> Curve:
    """BRDF Explorer's theta_H plot: the value against theta_H at theta_D (degrees)."""
    a = half_angles()
    L, V = half_difference_directions(a, np.radians(theta_d))
    rgb = program.evaluate(L, V, params=params, precision=precision)
    return Curve(L, V, a, rgb, plotted_value(rgb, L, channel, ndotl, log))


def theta_d_curve(program, theta_h=0.0, params=None, channel="lum", ndotl=False,
                  log=False, precision="float32") -> Curve:
    """BRDF Explorer's theta_D plot: the value against theta_D at theta_H (degrees)."""
    a = half_angles()
    L, V = half_difference_directions(np.radians(theta_h), a)
    rgb = program.evaluate(L, V, params=params, precision=precision)
    return Curve(L, V, a, rgb, plotted_value(rgb, L, channel, ndotl, log))


# ---------------------------------------------------------------- the image slice
# BRDF Explorer's image slice (brdftemplateImageSlice): theta_H across, theta_D down,
# both 0 .. 90 deg at texel centres; H at (theta_H, phi_H = phi_in), D at (theta_D,
# phi_D), L = D turned by theta_H about Y, then by phi_H about N; V = L mirrored
# about H. Row 0 is theta_D's smallest.
SLICE = 64


def slice_directions(phi_in=45.0, phi_d=90.0, size: int = SLICE):
    """(L, V), each (size, size, 3): row = theta_D, column = theta_H."""
    a = (np.arange(size) + 0.5) / size * (np.pi / 2)
    th, td = np.meshgrid(a, a)
    ph, pd = np.radians(phi_in), np.radians(phi_d)
    H = np.stack([np.sin(th) * np.cos(ph), np.sin(th) * np.sin(ph), np.cos(th)], -1)
    D = np.stack([np.sin(td) * np.cos(pd), np.sin(td) * np.sin(pd), np.cos(td)], -1)
    L = _rotate(_rotate(D, np.array([0.0, 1.0, 0.0]), th), np.array([0.0, 0.0, 1.0]),
                np.full(th.shape, ph))
    V = 2.0 * (H * L).sum(-1, keepdims=True) * H - L
    return L, V


def slice_values(program, phi_in=45.0, phi_d=90.0, params=None, size: int = SLICE,
                 precision="float32") -> np.ndarray:
    """The BRDF over the slice, (size, size, 3), before N.L and the display."""
    L, V = slice_directions(phi_in, phi_d, size)
    return program.evaluate(L, V, params=params, precision=precision)
