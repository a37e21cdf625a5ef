"""BRDF Explorer in a browser: one self-contained HTML page that runs each file's own
GLSL, printed as GLSL ES 3.00 (glsl/emit/glsles.py), on the GPU through WebGL2.

    write_view(["a.brdf", "b.brdf"], "view.html", force=False)

The page (page.html, page.js, view.frag next to this module) holds everything: the
files' data as JSON in a <script type="application/json"> (with `<`, `>` and `&`
escaped, so no file text can close the element), the script, and a Content-Security-
Policy that allows only that script (by hash) and no network access at all. The
view geometry is geometry.py's: BRDF Explorer's polar plot, lit sphere and 3D lobe.
"""
from __future__ import annotations

import base64
import hashlib
import json
import os
import re
from importlib import resources

from ... import cache, outputs, parallel
from ...version import __version__
from ...brdf.file import read_bytes
from ...errors import BrdfxError
from ...glsl import program as glsl_program
from ...glsl.emit import glsles
from .. import geometry
from ..plots import COLORS

GENERATOR = f"brdfx {__version__} (brdfexplorer_export)"
LOBE_GRID = (46, 97)       # theta x phi samples of the 3D lobe (geometry.hemisphere_grid)


def _asset(name: str) -> str:
    return resources.files(__package__).joinpath(name).read_text(encoding="utf-8")


def scene_glsl() -> str:
    """The lit object's environments and sample sequence, as the scene renders them."""
    from ...scene import env, shader
    envs = "".join(env.GLSL[k].replace("brdfx_env(", f"brdfx_env_{k}(") for k in
                   ("furnace", "spot", "sky"))
    return envs + shader.SEQUENCE


def fragment_shader(es: glsles.Emitted) -> str:
    """The complete WebGL2 fragment shader of one file: its printed code + view.frag."""
    main = (_asset("view.frag").replace("BRDFX_INIT", glsles.INIT)
            .replace("BRDFX_SCENE_GLSL", scene_glsl())
            .replace("BRDFX_FLAGS", f"({es.looped()} ? 1.0 : 0.0) + 2.0 * float({glsles.SITE})")
            .replace("BRDFX_ENTRY", es.entry))
    return glsles.HEADER + es.uniform_block + es.source + main


def display_names(paths) -> list[str]:
    """Each file's name on the page: its base name, or as many trailing folders as it
    takes to tell files with the same base name apart (brdfs/phong.brdf)."""
    parts = [os.path.abspath(os.fspath(p)).split(os.sep) for p in paths]
    depth = [1] * len(parts)
    while True:
        names = ["/".join(q[-d:]) for q, d in zip(parts, depth)]
        clash = [i for i, n in enumerate(names) if names.count(n) > 1]
        if not clash:
            return names
        if all(depth[i] >= len(parts[i]) for i in clash):
            raise BrdfxError(f"{names[clash[0]]} is given twice")
        for i in clash:
            depth[i] = min(depth[i] + 1, len(parts[i]))


def file_data(path, name: str) -> dict:
    """What the page needs of one .brdf: parameters, comments, the shader (which
    page_data has glslang check); a pure function of the file's text, kept in the
    result cache."""
    path = os.fspath(path)
    try:
        text = read_bytes(path)
    except BrdfxError:                # the loader says what is wrong with the path
        return {"name": name, **_translated(path)}
    got = cache.get_or_compute("page-file", (hashlib.sha256(text).hexdigest(),),
                               lambda: _translated(path))
    return {"name": name, **got}


def _translated(path: str) -> dict:
    brdf = glsl_program.load(path)
    es = glsles.emit(brdf)
    params = []
    for p in brdf.parameters:
        params.append({"kind": p.kind, "name": p.name, "min": p.min, "max": p.max,
                       "default": list(p.default) if p.kind == "color" else p.default,
                       "uniform": es.uniforms[p.name]})
    shader = fragment_shader(es)
    return {"params": params, "comments": list(brdf.file.comments), "shader": shader,
            "loopCap": es.loop_cap,
            "sites": [{"line": line, "column": col, "what": what}
                      for line, col, what in es.sites]}


def teapot_data() -> dict:
    """The built-in teapot for the page's lit object, as brdfx scene draws it: eye-space
    positions (unitized, seen from BRDF Explorer's eye), eye-space normals, triangles
    (base64 float32, float32, uint16)."""
    import numpy as np
    from ...scene import objects, teapot
    verts, normals, tris = teapot.teapot()
    view = objects.view_matrix()
    eye = objects.unitize(verts) @ view[:3, :3].T + view[:3, 3]
    normals = normals @ view[:3, :3].T
    b64 = (lambda a, t: base64.b64encode(np.ascontiguousarray(a, t).tobytes()).decode())
    return {"positions": b64(eye, "<f4"), "normals": b64(normals, "<f4"),
            "triangles": b64(tris, "<u2"), "eyeDistance": objects.EYE_DISTANCE}


def page_data(paths) -> dict:
    files = [file_data(p, n) for p, n in zip(paths, display_names(paths))]
    # a page that cannot draw is an error now; glslang's checks (a process each) run
    # side by side, the first file refused in order is the one named
    parallel.map_ordered(lambda fp: glsles.check_compiles(fp[0]["shader"], fp[1]),
                         list(zip(files, paths)))
    return {
        "generator": GENERATOR,
        "files": files,
        "colors": list(COLORS),
        "geometry": {"luminance": list(geometry.LUMINANCE),
                     "masks": {k: list(v) for k, v in geometry.MASKS.items()},
                     "polarSamples": geometry.POLAR_SAMPLES,
                     "halfSamples": geometry.HALF_SAMPLES,
                     "slice": geometry.SLICE,
                     "sphereMargin": geometry.SPHERE_MARGIN,
                     "sphereBackground": geometry.SPHERE_BACKGROUND,
                     "lobeGrid": list(LOBE_GRID),
                     "teapot": teapot_data()},
    }


def json_for_script(data) -> str:
    """JSON that is inert inside <script type="application/json">: `<`, `>` and `&`
    as \\u escapes (so `</script>` or `<!--` in a file's text cannot end the element),
    and only ASCII."""
    text = json.dumps(data, ensure_ascii=True, allow_nan=False)
    return text.replace("<", "\\u003c").replace(">", "\\u003e").replace("&", "\\u0026")


def page_html(paths) -> str:
    script = _asset("page.js")
    digest = base64.b64encode(hashlib.sha256(script.encode("utf-8")).digest()).decode()
    values = {"BRDFX_GENERATOR": outputs.SEALED, "BRDFX_SCRIPT_HASH": f"sha256-{digest}",
              "BRDFX_DATA": json_for_script(page_data(paths)), "BRDFX_SCRIPT": script}
    # one pass over the template: inserted text (a file's data) is never rescanned
    page = re.sub(r"BRDFX_[A-Z_]+", lambda m: values[m.group(0)], _asset("page.html"))
    return outputs.seal(page)     # the output policy's marker (outputs.py)


# A page larger than this is refused (browsers struggle far below a gigabyte); the
# loader's limits (tokens, array elements) keep one file's part to a few MB.
MAX_PAGE_MB = 64


def write_view(files, out_path, force: bool = False, plan=None,
               max_mb: float = MAX_PAGE_MB) -> str:
    """Write the page for files (paths of analytic .brdf files) to out_path, under the
    project's output policy (outputs.py); plan: the caller's outputs.Plan, if any."""
    if not files:
        raise BrdfxError("no .brdf files to show")
    outputs.resolve(out_path, force if plan is None else plan.force)   # before the work
    text = page_html(files)
    if len(text) > max_mb * 1e6:
        raise BrdfxError(f"the page would be {len(text) / 1e6:.0f} MB, over the limit of "
                         f"{max_mb:g} MB (raise it with --max-page-mb)", out_path)
    if plan is not None:
        return plan.write(out_path, text, suffix=".html")
    return outputs.write(out_path, text, force, suffix=".html")
