"""What the camera sees of an object: per pixel, whether it is covered and the
eye-space normal there (a G-buffer), for BRDF Explorer's orthographic camera.

The sphere is exact (a unit sphere fills [-1, 1]^2, as BRDF Explorer's unitized
sphere.obj does; seen along the view axis, its look angles do not matter). The torus
and the teapot (scene/teapot.py) are meshes, scaled to fit [-1, 1] as `unitize` scales
every mesh, seen from BRDF Explorer's eye (lookTheta 1.57, lookPhi -0.85, at distance
25) and rasterized by Mesa with a depth test; normals are interpolated vertex normals.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

BUILT_IN = ("sphere", "teapot", "torus")
LOOK_THETA, LOOK_PHI, EYE_DISTANCE = 1.57, -0.85, 25.0


@dataclass
class GBuffer:
    mask: np.ndarray       # (size, size) bool, row 0 at the top
    normal: np.ndarray     # (count, 3) float32 eye-space normals of the covered pixels
    pixel: np.ndarray      # (count, 2) int32 (x, y) of each, y = row from the bottom


MESH_FORMATS = (".obj", ".ply", ".stl", ".off", ".glb", ".gltf")


def gbuffer(name: str, size: int) -> GBuffer:
    """The G-buffer of a built-in object or of a mesh file (read with trimesh)."""
    if name == "sphere":
        return sphere(size)
    if name == "torus":
        return mesh(*torus(), size)
    if name == "teapot":
        from .teapot import teapot
        return mesh(*teapot(), size)
    return mesh(*read_mesh(name), size)


def identity(name: str) -> str:
    """What an object's pictures depend on: its name, or a mesh file's SHA-256
    (BrdfxError for a name that is neither a built-in nor a readable mesh file)."""
    if name in BUILT_IN:
        return name
    import hashlib
    import os
    from ..brdf.file import read_bytes
    from ..errors import BrdfxError
    if os.path.splitext(name)[1].lower() not in MESH_FORMATS:
        raise BrdfxError(f"--object: not {', '.join(BUILT_IN)} or a mesh file "
                         f"({', '.join(MESH_FORMATS)})", name)
    return "sha256:" + hashlib.sha256(read_bytes(name, 256 << 20)).hexdigest()


def read_mesh(path: str):
    """(vertices, smooth vertex normals, triangles) of a mesh file, through trimesh
    (BRDF Explorer's own teapot.obj opens in it); BrdfxError naming the file."""
    import io
    import os
    from ..brdf.file import read_bytes
    from ..errors import BrdfxError
    ext = os.path.splitext(path)[1].lower()
    if ext not in MESH_FORMATS:
        raise BrdfxError(f"--object: not {', '.join(BUILT_IN)} or a mesh file "
                         f"({', '.join(MESH_FORMATS)})", path)
    data = read_bytes(path, 256 << 20)
    try:
        import trimesh
    except ImportError:
        raise BrdfxError("reading a mesh needs trimesh (pip install trimesh, or the "
                         "extra .[scene])", path) from None
    import logging
    logging.getLogger("trimesh").setLevel(logging.CRITICAL)   # its fallbacks are not ours
    try:
        m = trimesh.load(io.BytesIO(data), file_type=ext[1:], force="mesh", process=True)
    except Exception as exc:     # trimesh raises many kinds for a malformed file
        raise BrdfxError(f"not a readable mesh: {str(exc).splitlines()[0][:160]}",
                         path) from None
    if not hasattr(m, "faces") or len(m.faces) == 0:
        raise BrdfxError("the mesh has no triangles", path)
    verts, faces = np.asarray(m.vertices, np.float64), np.asarray(m.faces, np.int64)
    return verts, vertex_normals(verts, faces), faces


def vertex_normals(verts, faces) -> np.ndarray:
    """Smooth normals: each vertex's sum of its triangles' area-weighted normals."""
    a, b, c = (verts[faces[:, k]] for k in range(3))
    fn = np.cross(b - a, c - a)
    out = np.zeros_like(verts)
    for k in range(3):
        np.add.at(out, faces[:, k], fn)
    length = np.linalg.norm(out, axis=-1, keepdims=True)
    return out / np.where(length > 0, length, 1.0)


def pixel_centres(size: int) -> np.ndarray:
    return (np.arange(size) + 0.5) / size * 2.0 - 1.0


def sphere(size: int) -> GBuffer:
    c = pixel_centres(size)
    x, y = np.meshgrid(c, -c)            # row 0 is the top: y = +1 there
    r2 = x * x + y * y
    mask = r2 < 1.0
    n = np.stack([x, y, np.sqrt(np.clip(1.0 - r2, 0.0, None))], -1)[mask]
    return GBuffer(mask, n.astype(np.float32), _pixels(mask))


def _pixels(mask) -> np.ndarray:
    rows, cols = np.nonzero(mask)
    size = mask.shape[0]
    return np.stack([cols, size - 1 - rows], -1).astype(np.int32)


def torus(major: float = 1.0, minor: float = 0.45, nu: int = 96, nv: int = 48):
    """(vertices, normals, triangles) of a torus around the y axis."""
    u = np.linspace(0.0, 2.0 * math.pi, nu, endpoint=False)
    v = np.linspace(0.0, 2.0 * math.pi, nv, endpoint=False)
    uu, vv = np.meshgrid(u, v, indexing="ij")
    ring = np.stack([np.cos(uu), np.zeros_like(uu), np.sin(uu)], -1)
    normal = ring * np.cos(vv)[..., None] + np.array([0.0, 1.0, 0.0]) * np.sin(vv)[..., None]
    verts = major * ring + minor * normal
    i, j = np.meshgrid(np.arange(nu), np.arange(nv), indexing="ij")
    a = i * nv + j
    b = ((i + 1) % nu) * nv + j
    c = ((i + 1) % nu) * nv + (j + 1) % nv
    d = i * nv + (j + 1) % nv
    # wound counter-clockwise about the outward normal, as objects.mesh expects
    tris = np.concatenate([np.stack([a, c, b], -1).reshape(-1, 3),
                           np.stack([a, d, c], -1).reshape(-1, 3)])
    # tilted 60 deg about x, so the camera (nearly level) sees its hole
    c, s = math.cos(math.radians(60)), math.sin(math.radians(60))
    tilt = np.array([[1, 0, 0], [0, c, -s], [0, s, c]])
    return verts.reshape(-1, 3) @ tilt.T, normal.reshape(-1, 3) @ tilt.T, tris


def unitize(verts: np.ndarray) -> np.ndarray:
    """Centred on its bounding box and scaled so that its largest extent spans 2, as
    BRDF Explorer's `unitize` does."""
    lo, hi = verts.min(0), verts.max(0)
    return (verts - (lo + hi) / 2.0) * (2.0 / float(np.max(hi - lo)))


def view_matrix() -> np.ndarray:
    """World to eye: the eye at 25 (sin t cos p, cos t, sin t sin p) looking at the
    origin, y up."""
    t, p = LOOK_THETA, LOOK_PHI
    eye = EYE_DISTANCE * np.array([math.sin(t) * math.cos(p), math.cos(t),
                                   math.sin(t) * math.sin(p)])
    f = -eye / np.linalg.norm(eye)
    s = np.cross(f, [0.0, 1.0, 0.0])
    s /= np.linalg.norm(s)
    u = np.cross(s, f)
    m = np.identity(4)
    m[0, :3], m[1, :3], m[2, :3] = s, u, -f
    m[:3, 3] = -m[:3, :3] @ eye
    return m


_VERT = """#version 330
uniform mat4 brdfx_view;
in vec3 in_pos;
in vec3 in_normal;
out vec3 v_normal;
void main() {
    vec4 e = brdfx_view * vec4(in_pos, 1.0);
    v_normal = mat3(brdfx_view) * in_normal;
    // orthographic [-1, 1]^2; depth over the eye's distance +- 2
    gl_Position = vec4(e.xy, (-e.z - 25.0) / 2.0, 1.0);
}
"""
_FRAG = """#version 330
in vec3 v_normal;
out vec4 colour;
// A triangle seen from behind shows its other side: the normal turned to the eye
// (a mesh's normals agree with its winding: read_mesh computes them from it).
void main() {
    vec3 n = normalize(v_normal);
    colour = vec4(gl_FrontFacing ? n : -n, 1.0);
}
"""


def mesh(verts, normals, tris, size: int) -> GBuffer:
    """Rasterize a mesh with Mesa: the normal of the nearest surface per pixel."""
    from ..backends import gl
    ctx = gl.context()
    ctx.__enter__()
    verts = unitize(np.asarray(verts, np.float64))
    prog = ctx.program(vertex_shader=_VERT, fragment_shader=_FRAG)
    prog["brdfx_view"].write(view_matrix().T.astype("f4").tobytes())
    data = np.concatenate([verts, normals], 1).astype("f4")
    vbo = ctx.buffer(data.tobytes())
    ibo = ctx.buffer(np.asarray(tris, "i4").tobytes())
    vao = ctx.vertex_array(prog, [(vbo, "3f 3f", "in_pos", "in_normal")], ibo)
    colour = ctx.texture((size, size), 4, dtype="f4")
    depth = ctx.depth_texture((size, size))
    fbo = ctx.framebuffer([colour], depth)
    try:
        fbo.use()
        ctx.viewport = (0, 0, size, size)
        fbo.clear(0.0, 0.0, 0.0, 0.0, depth=1.0)
        import moderngl
        ctx.enable(moderngl.DEPTH_TEST)
        vao.render()
        ctx.disable(moderngl.DEPTH_TEST)
        img = np.frombuffer(fbo.read(components=4, dtype="f4"), "f4").reshape(size, size, 4)
    finally:
        for o in (vao, fbo, colour, depth, vbo, ibo, prog):
            o.release()
    img = img[::-1]                        # GL's row 0 is the bottom
    mask = img[..., 3] > 0.5
    n = img[..., :3][mask]
    n /= np.linalg.norm(n, axis=-1, keepdims=True)
    return GBuffer(mask, n.astype(np.float32), _pixels(mask))
