"""Run a .brdf file's GLSL ES translation in headless Chromium (WebGL2, SwiftShader).

    runs = evaluate_runs(brdf, L, V, [params, ...])   # [(n, 3) float32 per setting]

One page per call: the translation (glsl/emit/glsles.py) in a vertex shader run with
transform feedback, one vertex per sample, at each setting in turn; the page writes
the results into its DOM, which `chromium --dump-dom` prints. Chromium missing: a
BackendUnavailable (the caller reports the backend as skipped).
"""
from __future__ import annotations

import base64
import json
import os
import shutil
import subprocess
import tempfile

import numpy as np

from . import BackendUnavailable
from ..errors import BrdfxError

FLAGS = ["--headless", "--no-sandbox", "--enable-unsafe-swiftshader", "--use-gl=angle",
         "--use-angle=swiftshader", "--disable-background-networking",
         "--disable-component-update", "--no-first-run", "--disable-sync"]
TIMEOUT_S = 600

_PAGE = """<!doctype html><html><body><pre id="out">pending</pre><script>
const job = JSON.parse(document.getElementById("job").textContent);
function bytes(b64) { const s = atob(b64), a = new Uint8Array(s.length);
  for (let i = 0; i < s.length; i++) a[i] = s.charCodeAt(i); return a.buffer; }
function b64(buf) { const a = new Uint8Array(buf); let s = "";
  for (let i = 0; i < a.length; i += 32768)
    s += String.fromCharCode.apply(null, a.subarray(i, i + 32768));
  return btoa(s); }
const out = document.getElementById("out");
try {
  const gl = document.createElement("canvas").getContext("webgl2");
  if (!gl) throw new Error("no WebGL2 context");
  function shader(kind, text) { const s = gl.createShader(kind);
    gl.shaderSource(s, text); gl.compileShader(s);
    if (!gl.getShaderParameter(s, gl.COMPILE_STATUS)) throw new Error(gl.getShaderInfoLog(s));
    return s; }
  const prog = gl.createProgram();
  gl.attachShader(prog, shader(gl.VERTEX_SHADER, job.vs));
  gl.attachShader(prog, shader(gl.FRAGMENT_SHADER, job.fs));
  gl.transformFeedbackVaryings(prog, ["brdfx_out"], gl.SEPARATE_ATTRIBS);
  gl.linkProgram(prog);
  if (!gl.getProgramParameter(prog, gl.LINK_STATUS)) throw new Error(gl.getProgramInfoLog(prog));
  gl.useProgram(prog);
  for (const name of ["brdfx_L", "brdfx_V"]) {
    const loc = gl.getAttribLocation(prog, name);
    if (loc < 0) continue;
    const buf = gl.createBuffer(); gl.bindBuffer(gl.ARRAY_BUFFER, buf);
    gl.bufferData(gl.ARRAY_BUFFER, new Float32Array(bytes(job[name])), gl.STATIC_DRAW);
    gl.enableVertexAttribArray(loc); gl.vertexAttribPointer(loc, 3, gl.FLOAT, false, 0, 0);
  }
  const tf = gl.createBuffer();
  gl.bindBuffer(gl.TRANSFORM_FEEDBACK_BUFFER, tf);
  gl.bufferData(gl.TRANSFORM_FEEDBACK_BUFFER, job.n * 12, gl.STREAM_READ);
  gl.enable(gl.RASTERIZER_DISCARD);
  const results = [];
  for (const setting of job.settings) {
    for (const [name, kind, v] of setting) {
      const loc = gl.getUniformLocation(prog, name);
      if (kind === "float") gl.uniform1f(loc, v);
      else if (kind === "bool") gl.uniform1i(loc, v ? 1 : 0);
      else gl.uniform3f(loc, v[0], v[1], v[2]);
    }
    gl.bindBufferBase(gl.TRANSFORM_FEEDBACK_BUFFER, 0, tf);
    gl.beginTransformFeedback(gl.POINTS);
    gl.drawArrays(gl.POINTS, 0, job.n);
    gl.endTransformFeedback();
    gl.bindBufferBase(gl.TRANSFORM_FEEDBACK_BUFFER, 0, null);
    const res = new Float32Array(job.n * 3);
    gl.bindBuffer(gl.TRANSFORM_FEEDBACK_BUFFER, tf);
    gl.getBufferSubData(gl.TRANSFORM_FEEDBACK_BUFFER, 0, res);
    results.push(b64(res.buffer));
  }
  out.textContent = "ok " + results.join(" ");
} catch (e) { out.textContent = "error " + e.message; }
</script></body></html>
"""


def chromium() -> str | None:
    return os.environ.get("BRDFX_CHROMIUM") or shutil.which("chromium") \
        or shutil.which("chromium-browser")


def vertex_shader(es) -> str:
    from ..glsl.emit import glsles
    return (glsles.HEADER + es.uniform_block + es.source
            + "in vec3 brdfx_L;\nin vec3 brdfx_V;\nout vec3 brdfx_out;\nvoid main() {\n"
            f"    {glsles.INIT}();\n    brdfx_out = {es.entry}(brdfx_L, brdfx_V, "
            "vec3(0.0, 0.0, 1.0), vec3(1.0, 0.0, 0.0), vec3(0.0, 1.0, 0.0));\n"
            "    gl_Position = vec4(0.0);\n}\n")


FRAGMENT = ("#version 300 es\nprecision highp float;\nout vec4 brdfx_color;\n"
            "void main() { brdfx_color = vec4(0.0); }\n")


def evaluate_runs(brdf, L, V, settings) -> list[np.ndarray]:
    """BRDF(L, V) with N, X, Y = BRDF Explorer's frame at each setting (a dict of
    parameter values; missing ones at their defaults): [(n, 3) float32]."""
    exe = chromium()
    if exe is None:
        raise BackendUnavailable("no chromium on PATH (Debian: apt-get install chromium)")
    from ..glsl.emit import glsles
    es = glsles.emit(brdf)
    L = np.ascontiguousarray(L, dtype=np.float32)
    V = np.ascontiguousarray(V, dtype=np.float32)
    jobs = []
    for s in settings:
        row = []
        for p in brdf.parameters:
            v = s.get(p.name, p.default)
            row.append([es.uniforms[p.name], p.kind,
                        [float(x) for x in v] if p.kind == "color" else
                        (bool(v) if p.kind == "bool" else float(v))])
        jobs.append(row)
    job = {"vs": vertex_shader(es), "fs": FRAGMENT, "n": len(L), "settings": jobs,
           "brdfx_L": base64.b64encode(L.tobytes()).decode(),
           "brdfx_V": base64.b64encode(V.tobytes()).decode()}
    text = _PAGE.replace('<script>', '<script type="application/json" id="job">'
                         + json.dumps(job).replace("</", "<\\/") + "</script><script>", 1)
    with tempfile.TemporaryDirectory(prefix="brdfx-browser-") as tmp:
        page = os.path.join(tmp, "run.html")
        with open(page, "w", encoding="utf-8") as fh:
            fh.write(text)
        try:
            r = subprocess.run([exe, *FLAGS, f"--user-data-dir={tmp}/profile",
                                "--virtual-time-budget=600000", "--dump-dom",
                                "file://" + page], capture_output=True, text=True,
                               timeout=TIMEOUT_S)
        except (OSError, subprocess.TimeoutExpired) as exc:
            raise BackendUnavailable(f"chromium did not run: {exc}") from None
    start = r.stdout.find('<pre id="out">')
    if r.returncode != 0 or start < 0:
        raise BackendUnavailable(f"chromium failed (exit {r.returncode}): "
                                 f"{r.stderr.strip()[-300:]}")
    body = r.stdout[start + len('<pre id="out">'): r.stdout.find("</pre>", start)]
    if body.startswith("error "):
        raise BrdfxError(f"WebGL2: {body[6:].strip()[:300]}", brdf.path)
    if not body.startswith("ok"):
        raise BackendUnavailable(f"the page did not finish ({body[:80]!r})")
    parts = body.split()[1:]
    return [np.frombuffer(base64.b64decode(b), np.float32).reshape(-1, 3).copy()
            for b in parts]
