"use strict";
// brdfx view: BRDF Explorer's polar plot, lit sphere and 3D lobe of each .brdf file,
// computed by the file's own GLSL (printed as GLSL ES 3.00 by brdfx) in one shared
// WebGL2 context. Everything taken from a file is shown with textContent.
(function () {
  const DATA = JSON.parse(document.getElementById("brdfx-data").textContent);
  const GEO = DATA.geometry;
  const COLORS = DATA.colors;
  const RESERVED = new Set(["file", "view", "theta_in", "phi_in", "channel", "log",
    "ndotl", "exposure", "gamma", "size", "dump", "lose", "overlay", "thetaD",
    "thetaH", "phiD", "object", "light", "env"]);    // (no parameter has BRDF Explorer's names thetaD, thetaH: file.py)
  const VIEWS = ["all", "polar", "cartesian", "theta_h", "theta_d", "sphere", "lobe",
    "albedo", "slice", "object", "overlay"];
  const TITLES = { polar: "polar plot", cartesian: "cartesian plot (theta_V)",
    theta_h: "theta_H plot (at theta_D)", theta_d: "theta_D plot (at theta_H)",
    slice: "image slice (theta_H across, theta_D down, at phi_D)",
    sphere: "lit sphere", lobe: "3D lobe (drag to turn)",
    albedo: "albedo (against theta_L)",
    object: "lit object (image-based light, BRDF Explorer's samples)" };
  const hash = new URLSearchParams(location.hash.slice(1));
  const DUMP = hash.get("dump") === "1";
  let VIEW = VIEWS.includes(hash.get("view")) ? hash.get("view") : "all";
  // sphere pixels per side: #size=N, else as large as view=sphere shows it, else 256
  const SHOWN = Math.round(Math.min(window.innerWidth - 44, window.innerHeight - 220));
  const SIZE = Math.max(8, Math.min(1024, parseInt(hash.get("size"), 10) ||
    (VIEW === "sphere" ? Math.max(256, SHOWN) : 256)));
  const pageStatus = document.getElementById("brdfx-status");
  const main = document.getElementById("brdfx-main");
  const overlayPanel = document.getElementById("overlay");

  // ---------------------------------------------------------------- DOM helpers
  function el(tag, attrs, text) {
    const e = document.createElement(tag);
    for (const [k, v] of Object.entries(attrs || {})) e.setAttribute(k, v);
    if (text !== undefined) e.textContent = text;
    return e;
  }
  function num(x) { return Number.isInteger(x) ? String(x) : String(+x.toPrecision(6)); }
  function hex(rgb) {
    return "#" + rgb.map(v => Math.round(Math.min(1, Math.max(0, v)) * 255)
      .toString(16).padStart(2, "0")).join("");
  }
  function deg(x) { return x * Math.PI / 180; }
  function dir(t, p) {
    return [Math.sin(t) * Math.cos(p), Math.sin(t) * Math.sin(p), Math.cos(t)];
  }

  const own = (o, k) => Object.prototype.hasOwnProperty.call(o, k);

  // ---------------------------------------------------------------- state
  // A file's values are keyed by parameter name in an object without a prototype:
  // no name (__proto__, constructor, toString ...) can reach Object.prototype.
  const files = DATA.files.map((d, i) => ({
    d, i, color: COLORS[i % COLORS.length], values: Object.create(null), program: null,
    uniforms: null, status: "pending", theta: 45, phi: 45, channel: "lum", log: false,
    ndotl: false, exposure: 0, gamma: 2.2, sphereNdotl: true, doubleTheta: true,
    overlay: false, polar: null, lobe: null, yaw: deg(-60), pitch: deg(25), queued: false,
    thetaD: 0, thetaH: 0, half: null, phiD: 90, slice: null,
  }));
  const chosen = hash.get("file");
  const byName = new Map(files.map(f => [f.d.name, f]));
  // the file in focus: its panel's values go into the URL, its scale frames the overlay
  let focus = byName.get(chosen) || files[0];
  const ticked = new Set((hash.get("overlay") || "").split(",").filter(n => byName.has(n)));
  for (const f of files) {
    for (const p of f.d.params) f.values[p.name] = p.default;
    f.shown = chosen === null || f.d.name === chosen;
    f.overlay = ticked.size ? ticked.has(f.d.name) : f === focus;
    if (f === focus || chosen === null) applyHash(f);
  }

  function applyHash(f) {
    const th = parseFloat(hash.get("theta_in")), ph = parseFloat(hash.get("phi_in"));
    if (isFinite(th)) f.theta = Math.max(0, Math.min(90, th));
    if (isFinite(ph)) f.phi = ph;
    if (own(GEO.masks, hash.get("channel"))) f.channel = hash.get("channel");
    if (hash.has("log")) f.log = hash.get("log") === "1";
    if (hash.has("ndotl")) f.ndotl = hash.get("ndotl") === "1";
    const pd = parseFloat(hash.get("phiD"));
    if (isFinite(pd)) f.phiD = pd;
    const td = parseFloat(hash.get("thetaD")), tH = parseFloat(hash.get("thetaH"));
    if (isFinite(td)) f.thetaD = Math.max(0, Math.min(90, td));
    if (isFinite(tH)) f.thetaH = Math.max(0, Math.min(90, tH));
    const ex = parseFloat(hash.get("exposure")), ga = parseFloat(hash.get("gamma"));
    if (isFinite(ex)) f.exposure = ex;
    if (isFinite(ga) && ga > 0) f.gamma = ga;
    for (const p of f.d.params) {
      if (RESERVED.has(p.name) || !hash.has(p.name)) continue;
      const text = hash.get(p.name);
      if (p.kind === "float" && isFinite(parseFloat(text))) f.values[p.name] = parseFloat(text);
      if (p.kind === "bool") f.values[p.name] = text === "1" || text === "true";
      if (p.kind === "color") {
        const c = text.split(",").map(parseFloat);
        if (c.length === 3 && c.every(isFinite)) f.values[p.name] = c;
      }
    }
  }

  // ---------------------------------------------------------------- WebGL
  const glCanvas = document.createElement("canvas");
  let gl = null, shared = null;
  const VERTEX = "#version 300 es\nvoid main() {\n" +
    "    vec2 p = vec2(float((gl_VertexID & 1) << 2) - 1.0, float((gl_VertexID & 2) << 1) - 1.0);\n" +
    "    gl_Position = vec4(p, 0.0, 1.0);\n}\n";

  function initGL() {
    gl = glCanvas.getContext("webgl2", { antialias: false, depth: false, alpha: false });
    if (!gl) return "WebGL2 is not available in this browser";
    if (!gl.getExtension("EXT_color_buffer_float")) {
      return "WebGL2 without EXT_color_buffer_float: cannot read values back";
    }
    const vs = gl.createShader(gl.VERTEX_SHADER);
    gl.shaderSource(vs, VERTEX);
    gl.compileShader(vs);
    shared = { vs, fbo: gl.createFramebuffer(), target: gl.createTexture(),
      dirs: gl.createTexture(), size: [0, 0] };
    return null;
  }

  // A lost context (a GPU reset, or #lose=NAME, which simulates one while NAME is
  // drawn) fails only the file being drawn; the others are drawn again once the
  // browser gives the context back.
  let simulated = null;
  glCanvas.addEventListener("webglcontextlost", e => {
    e.preventDefault();       // ask for the context back
    for (const f of files) { f.program = null; }
    pageStatus.textContent = "WebGL context lost; waiting for it to be restored";
    if (simulated) setTimeout(() => simulated.restoreContext(), 0);
  });
  glCanvas.addEventListener("webglcontextrestored", () => {
    simulated = null;
    const err = initGL();
    if (err) { pageStatus.textContent = err; return; }
    if (SCENE.strip) uploadStrip(SCENE.strip);
    pending.length = 0;
    for (const f of files) f.queued = false;
    for (const f of files) if (f.shown && f.status !== "failed") queue(f);
  });

  function compile(f) {
    const fs = gl.createShader(gl.FRAGMENT_SHADER);
    gl.shaderSource(fs, f.d.shader);
    gl.compileShader(fs);
    if (gl.isContextLost()) throw new Error("context lost");
    if (!gl.getShaderParameter(fs, gl.COMPILE_STATUS)) {
      return "fragment shader did not compile:\n" + (gl.getShaderInfoLog(fs) || "(no log)");
    }
    const prog = gl.createProgram();
    gl.attachShader(prog, shared.vs);
    gl.attachShader(prog, fs);
    gl.linkProgram(prog);
    if (!gl.getProgramParameter(prog, gl.LINK_STATUS)) {
      return "program did not link:\n" + (gl.getProgramInfoLog(prog) || "(no log)");
    }
    f.program = prog;
    f.uniforms = Object.create(null);
    const n = gl.getProgramParameter(prog, gl.ACTIVE_UNIFORMS);
    for (let k = 0; k < n; k++) {
      const name = gl.getActiveUniform(prog, k).name;
      f.uniforms[name] = gl.getUniformLocation(prog, name);
    }
    return null;
  }

  function setUniforms(f, extra) {
    gl.useProgram(f.program);
    const u = f.uniforms;
    for (const p of f.d.params) {
      const loc = u[p.uniform], v = f.values[p.name];
      if (!loc) continue;    // a parameter the shader never reads is optimised out
      if (p.kind === "float") gl.uniform1f(loc, v);
      else if (p.kind === "bool") gl.uniform1i(loc, v ? 1 : 0);
      else gl.uniform3f(loc, v[0], v[1], v[2]);
    }
    for (const [name, [kind, v]] of Object.entries(extra)) {
      const loc = u[name];
      if (!loc) continue;
      if (kind === "i") gl.uniform1i(loc, v);
      else if (kind === "f") gl.uniform1f(loc, v);
      else gl.uniform3f(loc, v[0], v[1], v[2]);
    }
  }

  // One draw of w x h lanes into an RGBA32F target; returns the floats (row 0 = bottom).
  function run(f, w, h, extra, dirs) {
    if (shared.size[0] !== w || shared.size[1] !== h) {
      gl.bindTexture(gl.TEXTURE_2D, shared.target);
      gl.texImage2D(gl.TEXTURE_2D, 0, gl.RGBA32F, w, h, 0, gl.RGBA, gl.FLOAT, null);
      gl.bindFramebuffer(gl.FRAMEBUFFER, shared.fbo);
      gl.framebufferTexture2D(gl.FRAMEBUFFER, gl.COLOR_ATTACHMENT0, gl.TEXTURE_2D,
        shared.target, 0);
      shared.size = [w, h];
    }
    gl.bindFramebuffer(gl.FRAMEBUFFER, shared.fbo);
    gl.activeTexture(gl.TEXTURE0);
    gl.bindTexture(gl.TEXTURE_2D, shared.dirs);
    if (dirs) {
      gl.texImage2D(gl.TEXTURE_2D, 0, gl.RGBA32F, w, h, 0, gl.RGBA, gl.FLOAT, dirs);
      gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MIN_FILTER, gl.NEAREST);
      gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MAG_FILTER, gl.NEAREST);
    }
    setUniforms(f, Object.assign({ brdfx_dirs: ["i", 0] }, extra));
    gl.viewport(0, 0, w, h);
    gl.drawArrays(gl.TRIANGLES, 0, 3);
    const out = new Float32Array(w * h * 4);
    gl.readPixels(0, 0, w, h, gl.RGBA, gl.FLOAT, out);
    if (gl.isContextLost()) throw new Error("context lost");
    const err = gl.getError();
    if (err !== gl.NO_ERROR) throw new Error("WebGL error 0x" + err.toString(16));
    return out;
  }

  // a = 1 where a loop was cut, + 2 x the first undefined site (glsles.py: brdfx_site)
  function looped(out) {
    for (let k = 3; k < out.length; k += 4) if (out[k] % 2 === 1) return true;
    return false;
  }
  function sitesOf(out, n) {          // each sample's undefined site, 0 where defined
    const s = new Int32Array(n);
    for (let k = 0; k < n; k++) s[k] = Math.floor(out[4 * k + 3] / 2);
    return s;
  }

  // ---------------------------------------------------------------- the views
  function plotted(f, r, g, b, Lz) {   // geometry.plotted_value
    const m = GEO.masks[f.channel];
    let v = r * m[0] + g * m[1] + b * m[2];
    if (f.ndotl) v *= Lz;
    if (f.log) v = Math.log10(v + 1);
    return v;
  }

  function computePolar(f) {
    const n = GEO.polarSamples, p = deg(f.phi);
    const L = dir(deg(f.theta), p);
    const dirs = new Float32Array(n * 4);
    for (let k = 0; k < n; k++) {       // a = k * pi / 360, y = a - 90 deg
      const V = dir(k * Math.PI / 360 - Math.PI / 2, p);
      dirs.set(V, 4 * k);
    }
    const out = run(f, n, 1, { brdfx_mode: ["i", 0], brdfx_L: ["v", L] }, dirs);
    const rgb = [], b = [], xy = [];
    for (let k = 0; k < n; k++) {
      const v = out.subarray(4 * k, 4 * k + 3);
      rgb.push([v[0], v[1], v[2]]);
      const bk = plotted(f, v[0], v[1], v[2], Math.fround(L[2]));
      const a = k * Math.PI / 360;
      b.push(bk);
      xy.push([bk * Math.cos(a), bk * Math.sin(a)]);
    }
    f.polar = { rgb, b, xy, looped: looped(out), site: sitesOf(out, n) };
  }

  // BRDF Explorer's theta_H / theta_D plots (geometry.half_difference_directions):
  // L = N turned by theta_D about X, then by theta_H about Y; V = L mirrored about H
  function rotate(v, a, t) {
    const d = v[0] * a[0] + v[1] * a[1] + v[2] * a[2], c = Math.cos(t), s = Math.sin(t);
    const n = [a[0] * d, a[1] * d, a[2] * d];
    const x = [a[1] * v[2] - a[2] * v[1], a[2] * v[0] - a[0] * v[2], a[0] * v[1] - a[1] * v[0]];
    return [0, 1, 2].map(k => n[k] + c * (v[k] - n[k]) + s * x[k]);
  }
  function halfDirections(th, td) {
    const L = rotate(rotate([0, 0, 1], [1, 0, 0], td), [0, 1, 0], th);
    const H = rotate([0, 0, 1], [0, 1, 0], th);
    const d = 2 * (L[0] * H[0] + L[1] * H[1] + L[2] * H[2]);
    return [L, [d * H[0] - L[0], d * H[1] - L[1], d * H[2] - L[2]]];
  }
  function computeHalf(f) {
    const n = GEO.halfSamples, out = {};
    for (const which of ["theta_h", "theta_d"]) {
      const dirs = new Float32Array(n * 2 * 4), Lz = [];
      for (let k = 0; k < n; k++) {       // the swept angle: k / 2 deg
        const a = deg(k / 2);
        const [L, V] = which === "theta_h" ? halfDirections(a, deg(f.thetaD))
          : halfDirections(deg(f.thetaH), a);
        dirs.set(V, 4 * k);
        dirs.set(L, 4 * (n + k));
        Lz.push(Math.fround(L[2]));
      }
      const res = run(f, n, 2, { brdfx_mode: ["i", 2], brdfx_rows: ["i", 1] }, dirs);
      const rgb = [], b = [];
      for (let k = 0; k < n; k++) {
        const v = res.subarray(4 * k, 4 * k + 3);
        rgb.push([v[0], v[1], v[2]]);
        b.push(plotted(f, v[0], v[1], v[2], Lz[k]));
      }
      out[which] = { rgb, b, looped: looped(res.subarray(0, 4 * n)), site: sitesOf(res, n) };
    }
    f.half = out;
  }

  // BRDF Explorer's image slice (geometry.slice_directions): theta_H across, theta_D
  // down (texel centres of 0 .. 90 deg), H at phi_in, D at phi_D
  function computeSlice(f) {
    const S = GEO.slice, ph = deg(f.phi), pd = deg(f.phiD);
    const dirs = new Float32Array(S * 2 * S * 4), Lz = new Float32Array(S * S);
    for (let r = 0; r < S; r++) {
      const td = (r + 0.5) / S * Math.PI / 2;
      const D = [Math.sin(td) * Math.cos(pd), Math.sin(td) * Math.sin(pd), Math.cos(td)];
      for (let c = 0; c < S; c++) {
        const th = (c + 0.5) / S * Math.PI / 2;
        const H = [Math.sin(th) * Math.cos(ph), Math.sin(th) * Math.sin(ph), Math.cos(th)];
        const L = rotate(rotate(D, [0, 1, 0], th), [0, 0, 1], ph);
        const d = 2 * (H[0] * L[0] + H[1] * L[1] + H[2] * L[2]);
        dirs.set([d * H[0] - L[0], d * H[1] - L[1], d * H[2] - L[2]], 4 * (r * S + c));
        dirs.set(L, 4 * ((S + r) * S + c));
        Lz[r * S + c] = L[2];
      }
    }
    const res = run(f, S, 2 * S, { brdfx_mode: ["i", 2], brdfx_rows: ["i", S] }, dirs);
    f.slice = { rgb: res.slice(0, 4 * S * S), Lz, looped: looped(res.subarray(0, 4 * S * S)),
      site: sitesOf(res, S * S) };
  }
  function drawSlice(canvas, f) {
    const S = GEO.slice, ctx = canvas.getContext("2d"), img = ctx.createImageData(S, S);
    const k = Math.pow(2, f.exposure);
    for (let r = 0; r < S; r++) {       // row 0 of the canvas: theta_D = 90 deg
      for (let c = 0; c < S; c++) {
        const i = r * S + c, o = 4 * ((S - 1 - r) * S + c);
        const w = f.ndotl ? Math.max(0, Math.min(1, f.slice.Lz[i])) : 1;
        for (let ch = 0; ch < 3; ch++) {
          const v = f.slice.rgb[4 * i + ch] * w * k;
          img.data[o + ch] = isFinite(v) ? Math.round(255 * Math.min(1,
            Math.pow(Math.max(v, 0), 1 / f.gamma))) : 0;
        }
        img.data[o + 3] = 255;
      }
    }
    markPixels(img.data, f.slice.site, p => (S - 1 - Math.floor(p / S)) * S + p % S);
    canvas.width = S; canvas.height = S;
    ctx.putImageData(img, 0, 0);
  }

  function sphereLight(f) {    // geometry.sphere_light: in floats, as BRDF Explorer
    const r = Math.fround, t0 = r(deg(f.theta)), t = f.doubleTheta ? r(t0 * 2) : t0;
    const p = r(deg(f.phi)), st = r(Math.sin(t));
    return [r(st * r(Math.cos(p))), r(st * r(Math.sin(p))), r(Math.cos(t))];
  }

  function computeSphere(f) {
    const L = sphereLight(f);
    const out = run(f, SIZE, SIZE, {
      brdfx_mode: ["i", 1], brdfx_L: ["v", L], brdfx_size: ["f", SIZE],
      brdfx_margin: ["f", GEO.sphereMargin], brdfx_background: ["f", GEO.sphereBackground],
      brdfx_ndotl: ["i", f.sphereNdotl ? 1 : 0], brdfx_exposure: ["f", f.exposure],
      brdfx_gamma: ["f", f.gamma] }, null);
    const ctx = f.dom.sphere.getContext("2d");
    const img = ctx.createImageData(SIZE, SIZE);
    for (let row = 0; row < SIZE; row++) {     // GL row 0 is the bottom
      const src = (SIZE - 1 - row) * SIZE * 4, dst = row * SIZE * 4;
      for (let k = 0; k < SIZE * 4; k += 4) {
        for (let c = 0; c < 3; c++) img.data[dst + k + c] = Math.round(out[src + k + c] * 255);
        img.data[dst + k + 3] = 255;
      }
    }
    ctx.putImageData(img, 0, 0);
    f.sphereLooped = looped(out);
    f.sphereSite = sitesOf(out, SIZE * SIZE);
    if (DUMP) {
      const rgb = new Uint8Array(SIZE * SIZE * 3);
      for (let k = 0; k < SIZE * SIZE; k++) {
        for (let c = 0; c < 3; c++) rgb[3 * k + c] = img.data[4 * k + c];
      }
      let s = "";
      for (let k = 0; k < rgb.length; k += 8192) {
        s += String.fromCharCode.apply(null, rgb.subarray(k, k + 8192));
      }
      f.dom.root.setAttribute("data-sphere", btoa(s));
      f.dom.root.setAttribute("data-sphere-size", String(SIZE));
    }
    markPixels(img.data, f.sphereSite, p => (SIZE - 1 - Math.floor(p / SIZE)) * SIZE + p % SIZE);
    ctx.putImageData(img, 0, 0);
  }

  function computeLobe(f) {
    const [nt, np] = GEO.lobeGrid;
    const L = dir(deg(f.theta), deg(f.phi));
    const dirs = new Float32Array(nt * np * 4), V = [];
    for (let i = 0; i < nt; i++) {
      for (let j = 0; j < np; j++) {
        const v = dir(deg(90 * i / (nt - 1)), deg(360 * j / (np - 1)));
        dirs.set(v, 4 * (i * np + j));
        V.push(v);
      }
    }
    const out = run(f, np, nt, { brdfx_mode: ["i", 0], brdfx_L: ["v", L] }, dirs);
    const pts = V.map((v, k) => {
      const b = plotted(f, out[4 * k], out[4 * k + 1], out[4 * k + 2], Math.fround(L[2]));
      return [v[0] * b, v[1] * b, v[2] * b];
    });
    f.lobe = { pts, nt, np, L, looped: looped(out), site: sitesOf(out, nt * np) };
  }

  // Directional albedo rho(L) = integral of BRDF * cos theta_V over V, at theta_L =
  // 0, 5 .. 85 deg (phi = phi_in): analysis/checks.albedo's quadrature, centred on the
  // mirror direction (alpha = pi u^2, midpoints in u and beta), at 48 x 32 (check: 96 x 64).
  const ALBEDO = { thetas: Array.from({ length: 18 }, (_, k) => 5 * k), na: 48, nb: 32 };
  function rotationTo(z) {          // columns x, y, z: a frame around z
    const h = Math.abs(z[0]) < 0.9 ? [1, 0, 0] : [0, 1, 0];
    const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
      a[0] * b[1] - a[1] * b[0]];
    let x = cross(h, z);
    const n = Math.hypot(x[0], x[1], x[2]);
    x = x.map(v => v / n);
    return [x, cross(z, x), z];
  }
  function computeAlbedo(f) {
    const { na, nb } = ALBEDO, m = GEO.masks[f.channel], rho = [], site = [];
    const dirs = new Float32Array(na * nb * 4), cosv = new Float64Array(na * nb),
      w = new Float64Array(na * nb);
    let cut = false;
    for (const th of ALBEDO.thetas) {
      const L = dir(deg(th), deg(f.phi)), [ex, ey, ez] = rotationTo([-L[0], -L[1], L[2]]);
      for (let i = 0; i < na; i++) {
        const u = (i + 0.5) / na, a = Math.PI * u * u, da = 2 * Math.PI * u / na;
        for (let j = 0; j < nb; j++) {
          const b = (j + 0.5) * 2 * Math.PI / nb, q = dir(a, b), k = i * nb + j;
          const V = [0, 1, 2].map(c => q[0] * ex[c] + q[1] * ey[c] + q[2] * ez[c]);
          dirs.set(V, 4 * k);
          cosv[k] = V[2];
          w[k] = Math.sin(a) * da * (2 * Math.PI / nb);
        }
      }
      const out = run(f, nb, na, { brdfx_mode: ["i", 0], brdfx_L: ["v", L] }, dirs);
      cut = cut || looped(out);
      site.push(sitesOf(out, na * nb).find(x => x > 0) || 0);
      let sum = 0;
      for (let k = 0; k < na * nb; k++) {
        if (cosv[k] <= 0) continue;
        const v = out[4 * k] * m[0] + out[4 * k + 1] * m[1] + out[4 * k + 2] * m[2];
        sum += v * cosv[k] * w[k];
      }
      rho.push(sum);
    }
    f.albedo = { rho, looped: cut, site };
  }

  function drawAlbedo(canvas, f) {
    const ctx = canvas.getContext("2d"), W = canvas.width, H = canvas.height;
    const rho = f.albedo.rho, th = ALBEDO.thetas;
    const top = Math.max(1, ...rho.filter(isFinite)) * 1.08;
    const X = t => 30 + t / 90 * (W - 40), Y = v => 8 + (top - v) / top * (H - 28);
    ctx.clearRect(0, 0, W, H);
    ctx.strokeStyle = "#bbb"; ctx.lineWidth = 1; ctx.setLineDash([4, 3]);
    ctx.beginPath(); ctx.moveTo(X(0), Y(1)); ctx.lineTo(X(90), Y(1)); ctx.stroke();
    ctx.setLineDash([]);
    ctx.strokeStyle = "#999";
    ctx.beginPath(); ctx.moveTo(X(0), Y(0)); ctx.lineTo(X(90), Y(0)); ctx.stroke();
    ctx.strokeStyle = f.color; ctx.lineWidth = 2; ctx.beginPath();
    let pen = false;
    th.forEach((t, k) => {
      if (!isFinite(rho[k])) { pen = false; return; }
      const x = X(t), y = Y(Math.min(top, rho[k]));
      if (pen) ctx.lineTo(x, y); else ctx.moveTo(x, y);
      pen = true;
    });
    ctx.stroke();
    ctx.fillStyle = "#555"; ctx.font = "11px sans-serif"; ctx.textAlign = "center";
    for (const t of [0, 30, 60, 90]) ctx.fillText(String(t), X(t), H - 6);
    ctx.textAlign = "left";
    ctx.fillText("1", 4, Y(1) + 4);
    ctx.fillText(num(+top.toPrecision(3)), 4, 14);
    ctx.textAlign = "start";
  }

  // ---------------------------------------------------------------- drawing (2D)
  function finite(p) { return isFinite(p[0]) && isFinite(p[1]); }

  // Undefined samples: a band behind a plot's curve, magenta pixels in an image
  const UNDEFINED_FILL = "rgba(235, 120, 0, 0.28)", UNDEFINED_RGB = [255, 0, 255];
  function band(ctx, site, x, top, bottom) {
    if (!site) return;
    ctx.fillStyle = UNDEFINED_FILL;
    for (let k = 0; k < site.length; k++) {
      if (!site[k]) continue;
      let j = k;
      while (j + 1 < site.length && site[j + 1]) j++;
      const a = x(k - 0.5), b = x(j + 0.5);
      ctx.fillRect(Math.min(a, b), top, Math.abs(b - a), bottom - top);
      k = j;
    }
  }
  function markPixels(data, site, index) {   // index(p): the site of image pixel p
    for (let p = 0; p < data.length / 4; p++) {
      if (site[index(p)]) data.set(UNDEFINED_RGB, 4 * p);
    }
  }
  // Where each view met an undefined operation, and which: for the status line and
  // data-undefined ("undefined at theta_V = 41 .. 90 deg: log of a number <= 0 (line 9)")
  function runsText(site, at) {
    const runs = [];
    for (let k = 0; k < site.length; k++) {
      if (!site[k]) continue;
      const v = at(k), last = runs[runs.length - 1];
      if (last && last[2] === k - 1) { last[1] = v; last[2] = k; } else runs.push([v, v, k]);
    }
    return runs.slice(0, 3).map(r => r[0] === r[1] ? num(r[0]) : num(Math.min(r[0], r[1])) +
      " .. " + num(Math.max(r[0], r[1]))).join(", ") + (runs.length > 3 ? ", ..." : "");
  }
  function undefinedReport(f) {
    const views = [];
    const add = (view, site, where) => {
      const ks = [...new Set(Array.from(site).filter(x => x > 0))];
      if (ks.length) views.push({ view, where: where(), sites: ks.map(k => f.d.sites[k - 1]) });
    };
    const pixels = (site, what) => () => {
      let c = 0;
      for (const x of site) if (x) c++;
      return c + " of " + site.length + " " + what;
    };
    add("polar", f.polar.site, () => "theta_V = " + runsText(f.polar.site, k => 90 - k / 2) + " deg");
    for (const which of ["theta_h", "theta_d"]) {
      if (f.half) add(which, f.half[which].site, () => (which === "theta_h" ? "theta_H" :
        "theta_D") + " = " + runsText(f.half[which].site, k => k / 2) + " deg");
    }
    if (f.slice) add("slice", f.slice.site, pixels(f.slice.site, "slice texels"));
    if (f.sphereSite) add("sphere", f.sphereSite, pixels(f.sphereSite, "sphere pixels"));
    if (f.lobe) add("lobe", f.lobe.site, pixels(f.lobe.site, "3D lobe directions"));
    if (f.albedo) add("albedo", f.albedo.site, () => "theta_L = " +
      runsText(f.albedo.site, k => ALBEDO.thetas[k]) + " deg");
    if (f.obj) add("object", f.obj.site, pixels(f.obj.site, "lit object pixels"));
    return views;
  }
  function siteText(s) {
    return s.what + " (line " + s.line + (s.column ? ", column " + s.column : "") + ")";
  }
  function showStatus(f) {
    const nan = nonfiniteWords(f), undef = undefinedReport(f);
    const words = undef.length ? "undefined at " + undef[0].where + " (" + undef[0].view + ")" +
      ": " + [...new Set(undef.flatMap(u => u.sites).map(siteText))].slice(0, 3).join("; ") +
      (undef.length > 1 ? "; also in " + undef.slice(1).map(u => u.view).join(", ") : "") : "";
    const text = ["ok"].concat(nan ? [nan] : [], words ? [words] : []).join("; ");
    f.dom.status.textContent = text;
    f.dom.status.classList.toggle("nonfinite", !!nan || !!words);
    f.dom.root.setAttribute("data-nonfinite", nan);
    f.dom.root.setAttribute("data-undefined", JSON.stringify(undef));
  }

  // BRDF Explorer's guide colours (plots.BX_*)
  const GUIDE = { N: "rgb(173,255,173)", L: "rgb(173,255,255)", R: "rgb(255,173,255)",
    hemi: "rgb(226,226,173)", surface: "rgb(99,99,99)" };
  const LABEL = { N: "#4d8a4d", L: "#3f8290", R: "#8f4f8f" };

  // The fit rule (framing.robust_extent): max |value| over finite samples with
  // theta_V <= 85 deg, at least 1 (the unit hemisphere), times 1.08.
  function polarExtent(xy) {
    let e = 0;
    for (const p of xy.slice(10, xy.length - 10)) {
      if (finite(p)) e = Math.max(e, Math.hypot(p[0], p[1]));
    }
    return e;
  }

  // curves: [{xy, color, theta}]; R: the frame's radius. Each curve's L and R guides
  // come from its own incident theta; one set is drawn where they agree.
  function drawPolar(canvas, curves, R) {   // plots.polar_axes
    const ctx = canvas.getContext("2d"), W = canvas.width, H = canvas.height;
    const y0 = -0.06 * R;
    const s = Math.min(W / (2 * R), (H - 4) / (R - y0));
    const X = x => W / 2 + x * s, Y = y => H - 2 - (y - y0) * s - (H - 4 - (R - y0) * s) / 2;
    ctx.clearRect(0, 0, W, H);
    // a data sample beyond the frame ends the line there (framing.clip_polyline):
    // no segment runs towards a far, often singular, grazing value
    const inFrame = p => Math.abs(p[0]) <= R && p[1] <= R && p[1] >= y0;
    // an undefined sample (site) is no part of the curve: a gap over its wedge
    const line = (pts, color, width, clip, site) => {
      ctx.strokeStyle = color; ctx.lineWidth = width; ctx.beginPath();
      let pen = false;
      for (let k = 0; k < pts.length; k++) {
        const p = pts[k];
        if (!finite(p) || (clip && !inFrame(p)) || (site && site[k])) { pen = false; continue; }
        const x = X(Math.max(-1e4 * R, Math.min(1e4 * R, p[0])));
        const y = Y(Math.max(-1e4 * R, Math.min(1e4 * R, p[1])));
        if (pen) ctx.lineTo(x, y); else ctx.moveTo(x, y);
        pen = true;
      }
      ctx.stroke();
    };
    line([[-R, 0], [R, 0]], GUIDE.surface, 2);
    line([[0, 0], [0, R]], GUIDE.N, 2);
    const thetas = [...new Set(curves.map(c => c.theta))];
    if (!thetas.length) thetas.push(45);
    for (const c of thetas.length > 1 ? curves : [{ theta: thetas[0] }]) {
      const t = deg(c.theta);
      line([[0, 0], [-R * Math.sin(t), R * Math.cos(t)]], c.color || GUIDE.L, thetas.length > 1 ? 1 : 2);
      line([[0, 0], [R * Math.sin(t), R * Math.cos(t)]], c.color || GUIDE.R, thetas.length > 1 ? 1 : 2);
    }
    const arc = [];
    for (let k = 0; k <= 180; k++) arc.push([Math.cos(deg(k)), Math.sin(deg(k))]);
    line(arc, GUIDE.hemi, 2);
    ctx.save();
    ctx.beginPath(); ctx.rect(0, 0, W, H); ctx.clip();
    // where a sample is undefined (GLSL leaves its value to the GPU): a shaded wedge
    ctx.fillStyle = UNDEFINED_FILL;
    for (const c of curves) {
      if (!c.site) continue;
      c.site.forEach((v, k) => {
        if (!v) return;
        const a0 = (k - 0.5) * Math.PI / 360, a1 = (k + 0.5) * Math.PI / 360;
        ctx.beginPath(); ctx.moveTo(X(0), Y(0));
        ctx.lineTo(X(R * Math.cos(a0)), Y(R * Math.sin(a0)));
        ctx.lineTo(X(R * Math.cos(a1)), Y(R * Math.sin(a1))); ctx.fill();
      });
    }
    // earlier curves wider underneath, so that identical curves stay visible
    curves.forEach((c, k) => line(c.xy, c.color, 2 + 1.4 * (curves.length - 1 - k), true,
      c.site));
    // a non-finite sample is a gap, marked by a cross on the unit circle
    ctx.strokeStyle = "#c00"; ctx.lineWidth = 1.5;
    for (const c of curves) {
      c.xy.forEach((p, k) => {
        if (finite(p)) return;
        const a = k * Math.PI / 360, x = X(Math.cos(a)), y = Y(Math.sin(a));
        ctx.beginPath(); ctx.moveTo(x - 3, y - 3); ctx.lineTo(x + 3, y + 3);
        ctx.moveTo(x - 3, y + 3); ctx.lineTo(x + 3, y - 3); ctx.stroke();
      });
    }
    ctx.restore();
    // labels below-left of L's tip, below-right of R's, right of N's: off the guides
    const t = deg(thetas[0]);
    ctx.font = "bold 12px sans-serif";
    ctx.fillStyle = LABEL.L; ctx.textAlign = "right"; ctx.textBaseline = "top";
    ctx.fillText("L", X(-0.9 * R * Math.sin(t)) - 4, Y(0.9 * R * Math.cos(t)) + 2);
    ctx.fillStyle = LABEL.R; ctx.textAlign = "left";
    ctx.fillText("R", X(0.9 * R * Math.sin(t)) + 4, Y(0.9 * R * Math.cos(t)) + 2);
    ctx.fillStyle = LABEL.N;
    ctx.fillText("N", X(0) + 4, Y(0.95 * R));
    ctx.textAlign = "start"; ctx.textBaseline = "alphabetic";
  }

  // value against theta_V (+ = mirror side), from the polar samples (plots.cartesian_axes)
  function drawCartesian(canvas, f) {
    const ctx = canvas.getContext("2d"), W = canvas.width, H = canvas.height;
    const b = f.polar.b, n = b.length;
    let top = 0, low = 0;
    for (let k = 10; k < n - 10; k++) {
      if (isFinite(b[k])) { top = Math.max(top, b[k]); low = Math.min(low, b[k]); }
    }
    top = (top || 1) * 1.08; low = Math.min(-0.03 * top, low * 1.08);
    const X = tv => 30 + (tv + 90) / 180 * (W - 40), Y = v => 8 + (top - v) / (top - low) * (H - 28);
    ctx.clearRect(0, 0, W, H);
    ctx.strokeStyle = "#999"; ctx.lineWidth = 1;
    ctx.beginPath(); ctx.moveTo(X(-90), Y(0)); ctx.lineTo(X(90), Y(0)); ctx.stroke();
    ctx.strokeStyle = GUIDE.R; ctx.lineWidth = 2;
    ctx.beginPath(); ctx.moveTo(X(f.theta), Y(low)); ctx.lineTo(X(f.theta), Y(top)); ctx.stroke();
    ctx.strokeStyle = GUIDE.L;
    ctx.beginPath(); ctx.moveTo(X(-f.theta), Y(low)); ctx.lineTo(X(-f.theta), Y(top)); ctx.stroke();
    band(ctx, f.polar.site, k => X(90 - k / 2), Y(top), Y(low));
    ctx.strokeStyle = f.color; ctx.lineWidth = 2; ctx.beginPath();
    let pen = false;
    for (let k = 0; k < n; k++) {     // sample k: y = k/2 - 90 deg, theta_V = -y
      if (!isFinite(b[k]) || f.polar.site[k]) { pen = false; continue; }
      const x = X(90 - k / 2), y = Y(Math.max(low, Math.min(top, b[k])));
      if (pen) ctx.lineTo(x, y); else ctx.moveTo(x, y);
      pen = true;
    }
    ctx.stroke();
    ctx.fillStyle = "#555"; ctx.font = "11px sans-serif";
    ctx.textAlign = "center";
    for (const tv of [-90, -45, 0, 45, 90]) ctx.fillText(String(tv), X(tv), H - 6);
    ctx.textAlign = "left";
    ctx.fillText(num(+top.toPrecision(3)), 2, 14);
    ctx.textAlign = "start";
  }

  // the value against the swept angle of the theta_H or theta_D plot, 0 .. 90 deg
  function drawHalf(canvas, f, which) {
    const ctx = canvas.getContext("2d"), W = canvas.width, H = canvas.height;
    const b = f.half[which].b, n = b.length;
    let top = 0, low = 0;    // scaled to 85 deg: grazing 1/N.L must not flatten the curve
    for (let k = 0; k <= 170 && k < n; k++) {
      if (isFinite(b[k])) { top = Math.max(top, b[k]); low = Math.min(low, b[k]); }
    }
    top = (top || 1) * 1.08; low = Math.min(-0.03 * top, low * 1.08);
    const X = t => 30 + t / 90 * (W - 40), Y = v => 8 + (top - v) / (top - low) * (H - 28);
    ctx.clearRect(0, 0, W, H);
    ctx.strokeStyle = "#999"; ctx.lineWidth = 1;
    ctx.beginPath(); ctx.moveTo(X(0), Y(0)); ctx.lineTo(X(90), Y(0)); ctx.stroke();
    band(ctx, f.half[which].site, k => X(k / 2), Y(top), Y(low));
    ctx.strokeStyle = f.color; ctx.lineWidth = 2; ctx.beginPath();
    let pen = false;
    for (let k = 0; k < n; k++) {
      if (!isFinite(b[k]) || f.half[which].site[k]) { pen = false; continue; }
      const x = X(k / 2), y = Y(Math.max(low, Math.min(top, b[k])));
      if (pen) ctx.lineTo(x, y); else ctx.moveTo(x, y);
      pen = true;
    }
    ctx.stroke();
    ctx.fillStyle = "#555"; ctx.font = "11px sans-serif";
    ctx.textAlign = "center";
    for (const t of [0, 30, 60, 90]) ctx.fillText(String(t), X(t), H - 6);
    ctx.textAlign = "left";
    ctx.fillText(num(+top.toPrecision(3)), 2, 14);
    ctx.textAlign = "start";
  }

  // "NaN at theta_V = -90 .. -30 deg (121 of 361)" for the non-finite polar samples
  function nonfiniteWords(f) {
    const b = f.polar.b, runs = [];
    let count = 0;
    for (let k = 0; k < b.length; k++) {
      if (isFinite(b[k])) continue;
      count++;
      const tv = 90 - k / 2;
      if (runs.length && runs[runs.length - 1][2] === k - 1) {
        runs[runs.length - 1][1] = tv; runs[runs.length - 1][2] = k;
      } else runs.push([tv, tv, k]);
    }
    if (!count) return "";
    const kinds = [...new Set(b.filter(v => !isFinite(v)).map(String))].join("/");
    return kinds + " at theta_V = " + runs.slice(0, 3).map(r => r[0] === r[1] ? num(r[0]) :
      num(r[0]) + " .. " + num(r[1])).join(", ") + (runs.length > 3 ? ", ..." : "") +
      " deg (" + count + " of " + b.length + " samples; + = mirror side)";
  }

  function drawLobe(f) {    // plots.lobe3d_axes, as a wireframe with a turnable view
    const canvas = f.dom.lobe, ctx = canvas.getContext("2d");
    const W = canvas.width, H = canvas.height, { pts, nt, np, L } = f.lobe;
    let extent = 1e-6;
    const core = Math.max(1, Math.floor(nt * 85 / 90));
    for (let i = 0; i < core; i++) for (let j = 0; j < np; j++) {
      const p = pts[i * np + j], r = Math.hypot(p[0], p[1], p[2]);
      if (isFinite(r)) extent = Math.max(extent, r);
    }
    const Rm = extent * 1.1;
    f.dom.figs.lobe.querySelector(".words").textContent = "scale: the guides are " +
      num(+Rm.toPrecision(4)) + " long = 1.1 \u00D7 its largest value with theta_V " +
      "\u2264 85\u00B0 (the surface is cut there)";
    const cy = Math.cos(f.yaw), sy = Math.sin(f.yaw), cp = Math.cos(f.pitch), sp = Math.sin(f.pitch);
    const scale = Math.min(W, H) / (1.7 * Rm);
    const proj = p => {
      let [x, y, z] = p.map(v => isFinite(v) ? v : 0);
      const r = Math.hypot(x, y, z);
      if (r > Rm) { x *= Rm / r; y *= Rm / r; z *= Rm / r; }
      const u = x * cy - y * sy, w = x * sy + y * cy;   // turn about z, then tilt
      return [W / 2 + u * scale, H * 0.62 - (z * cp - w * sp) * scale];
    };
    ctx.clearRect(0, 0, W, H);
    const seg = (a, b, color, width) => {
      ctx.strokeStyle = color; ctx.lineWidth = width; ctx.beginPath();
      const p = proj(a), q = proj(b); ctx.moveTo(p[0], p[1]); ctx.lineTo(q[0], q[1]); ctx.stroke();
    };
    for (const [a, b] of [[[-Rm, -Rm, 0], [Rm, -Rm, 0]], [[Rm, -Rm, 0], [Rm, Rm, 0]],
      [[Rm, Rm, 0], [-Rm, Rm, 0]], [[-Rm, Rm, 0], [-Rm, -Rm, 0]]]) seg(a, b, "#ccc", 1);
    ctx.globalAlpha = 0.8;
    for (let i = 0; i < nt; i += 3) for (let j = 0; j + 1 < np; j++) {
      seg(pts[i * np + j], pts[i * np + j + 1], f.color, 0.7);
    }
    for (let j = 0; j < np; j += 4) for (let i = 0; i + 1 < nt; i++) {
      seg(pts[i * np + j], pts[(i + 1) * np + j], f.color, 0.7);
    }
    ctx.globalAlpha = 1;
    ctx.font = "bold 12px sans-serif";
    for (const [name, d] of [["L", [L[0], L[1], L[2]]], ["R", [-L[0], -L[1], L[2]]],
      ["N", [0, 0, 1]]]) {
      seg([0, 0, 0], [d[0] * Rm, d[1] * Rm, d[2] * Rm], LABEL[name], 2);
      const q = proj([d[0] * Rm * 1.08, d[1] * Rm * 1.08, d[2] * Rm * 1.08]);
      ctx.fillStyle = LABEL[name];
      ctx.fillText(name, q[0] + 3, q[1]);
    }
  }

  // The overlay: the ticked files' polar plots at the scale of the file in focus.
  function drawOverlay() {
    const shown = files.filter(f => f.overlay && f.polar && f.status === "ok");
    const canvas = overlayPanel.querySelector("canvas");
    const base = focus.polar && focus.status === "ok" ? focus : shown[0];
    const e = base ? polarExtent(base.polar.xy) : 0;
    const R = Math.max(1, e) * 1.08;
    drawPolar(canvas, shown.map(f => ({ xy: f.polar.xy, color: f.color, theta: f.theta,
      site: f.polar.site })), R);
    const words = overlayPanel.querySelector(".scale");
    words.textContent = base ? "scale: the frame's radius is " + num(+R.toPrecision(4)) +
      " = 1.08 \u00D7 " + (e > 1 ? "the largest value of " + base.d.name +
      " (the file in focus) with theta_V \u2264 85\u00B0" : "the unit hemisphere (" +
      base.d.name + ", in focus, stays inside it)") + "; every ticked file is drawn " +
      "to this scale and cut at the frame" : "tick files below to overlay them";
    overlayPanel.setAttribute("data-overlaid", shown.map(f => f.d.name).join(","));
  }

  // a tick in or out of the overlay: the focus stays, the URL follows
  function tickChanged(f) {
    writeHash();
    if (f.overlay && !f.polar) queue(f); else drawOverlay();
  }

  function buildOverlayLegend() {
    const legend = overlayPanel.querySelector(".legend");
    for (const f of files) {
      const lab = check(f, legend, f.d.name, () => f.overlay, v => {
        f.overlay = v; f.dom_overlay.checked = v;
      }, tickChanged);
      lab.style.color = f.color;
      lab.setAttribute("data-file", f.d.name);
      lab.classList.add("tick");
      f.dom.tick = lab.querySelector("input");
    }
  }

  // The URL fragment follows the controls: a link reproduces the view.
  function writeHash() {
    const h = new URLSearchParams();
    if (chosen !== null || files.length > 1) h.set("file", focus.d.name);
    if (VIEW !== "all") h.set("view", VIEW);
    h.set("theta_in", num(focus.theta));
    h.set("phi_in", num(focus.phi));
    if (focus.channel !== "lum") h.set("channel", focus.channel);
    if (focus.log) h.set("log", "1");
    if (focus.ndotl) h.set("ndotl", "1");
    if (focus.phiD !== 90) h.set("phiD", num(focus.phiD));
    if (focus.thetaD !== 0) h.set("thetaD", num(focus.thetaD));
    if (focus.thetaH !== 0) h.set("thetaH", num(focus.thetaH));
    if (focus.exposure !== 0) h.set("exposure", num(focus.exposure));
    if (focus.gamma !== 2.2) h.set("gamma", num(focus.gamma));
    for (const p of focus.d.params) {
      if (RESERVED.has(p.name)) continue;
      const v = focus.values[p.name];
      h.set(p.name, p.kind === "color" ? v.map(num).join(",") :
        p.kind === "bool" ? (v ? "1" : "0") : num(v));
    }
    const over = files.filter(f => f.overlay).map(f => f.d.name);
    if (!(over.length === 1 && over[0] === focus.d.name)) h.set("overlay", over.join(","));
    if (SCENE.object !== "sphere") h.set("object", SCENE.object);
    if (SCENE.light !== "ibl") h.set("light", SCENE.light);
    if (SCENE.env !== "furnace" && SCENE.env !== "file") h.set("env", SCENE.env);
    for (const k of ["dump", "size"]) if (hash.has(k)) h.set(k, hash.get(k));
    history.replaceState(null, "", "#" + h.toString());
  }

  // ---------------------------------------------------------------- a file's panel
  function fail(f, message) {
    f.status = "failed";
    f.dom.root.classList.add("failed");
    f.dom.root.setAttribute("data-status", message);
    f.dom.status.textContent = "failed";
    f.dom.log.textContent = message;
    f.dom.log.classList.remove("hidden");
  }

  // a control of f moved: f comes into focus, the URL follows, f is drawn again
  function moved(f) {
    if (focus !== f) { focus = f; markFocus(); }
    writeHash();
    queue(f);
  }

  function markFocus() {
    for (const g of files) if (g.dom) g.dom.root.classList.toggle("focus", g === focus);
  }

  function slider(f, grid, label, lo, hi, get, set) {
    grid.appendChild(el("label", { title: label }, label));
    const range = el("input", { type: "range", min: "0", max: "1000", step: "1",
      "data-param": label });
    const box = el("input", { type: "text" });
    const show = () => {
      const v = get();
      range.value = String(Math.round((v - lo) / (hi - lo) * 1000));
      box.value = num(v);
    };
    range.addEventListener("input", () => {   // BRDF Explorer: MIN + k/1000 (MAX - MIN)
      set(lo + (parseInt(range.value, 10) / 1000) * (hi - lo)); show(); moved(f);
    });
    box.addEventListener("change", () => {
      const v = parseFloat(box.value);
      if (isFinite(v)) { set(v); moved(f); }
      show();
    });
    show();
    grid.appendChild(range);
    grid.appendChild(box);
  }

  function check(f, parent, label, get, set, after) {
    const box = el("input", { type: "checkbox" });
    box.checked = get();
    box.addEventListener("change", () => { set(box.checked); (after || moved)(f); });
    const lab = el("label", {});
    lab.appendChild(box);
    lab.appendChild(document.createTextNode(" " + label));
    parent.appendChild(lab);
    return lab;
  }

  function build(f) {
    const root = el("section", { class: "file panel", "data-file": f.d.name,
      "data-status": "pending" });
    const h2 = el("h2");
    const sw = el("span", { class: "swatch" });
    sw.style.background = f.color;
    h2.appendChild(sw);
    h2.appendChild(el("span", { class: "name" }, f.d.name));
    const fb = el("button", { type: "button", class: "focus-button",
      title: "put this file in focus: the overlay takes its scale, the URL its values" },
    "focus");
    fb.addEventListener("click", () => { focus = f; markFocus(); writeHash(); drawOverlay(); });
    h2.appendChild(fb);
    const status = el("span", { class: "status" }, "compiling");
    h2.appendChild(status);
    root.appendChild(h2);
    const log = el("pre", { class: "log hidden" });
    root.appendChild(log);
    if (f.d.comments.length) {
      const det = el("details");
      det.appendChild(el("summary", {}, "comments"));
      det.appendChild(el("pre", {}, f.d.comments.join("\n")));
      root.appendChild(det);
    }
    const views = el("div", { class: "views" });
    const polar = el("canvas", { class: "polar" });
    const cartesian = el("canvas", { class: "cartesian" });
    const thetaH = el("canvas", { class: "theta_h" });
    const thetaD = el("canvas", { class: "theta_d" });
    const slice = el("canvas", { class: "slice" });
    const sphere = el("canvas", { class: "sphere", width: String(SIZE), height: String(SIZE) });
    const lobe = el("canvas", { class: "lobe" });
    const figs = {};
    const albedo = el("canvas", { class: "albedo" });
    const object = el("canvas", { class: "object", width: String(SIZE), height: String(SIZE) });
    for (const [name, c] of [["polar", polar], ["cartesian", cartesian],
      ["theta_h", thetaH], ["theta_d", thetaD], ["sphere", sphere], ["lobe", lobe],
      ["albedo", albedo], ["slice", slice], ["object", object]]) {
      const fig = el("figure", { class: "view", "data-view": name });
      fig.appendChild(el("figcaption", {}, TITLES[name]));
      fig.appendChild(c);
      const words = el("div", { class: "words" });
      fig.appendChild(words);
      views.appendChild(fig);
      figs[name] = fig;
    }
    root.appendChild(views);
    const grid = el("div", { class: "controls" });
    slider(f, grid, "theta_in (deg)", 0, 90, () => f.theta, v => { f.theta = v; });
    slider(f, grid, "phi_in (deg)", 0, 360, () => f.phi, v => { f.phi = v; });
    slider(f, grid, "theta_D (deg)", 0, 90, () => f.thetaD, v => { f.thetaD = v; });
    slider(f, grid, "theta_H (deg)", 0, 90, () => f.thetaH, v => { f.thetaH = v; });
    slider(f, grid, "phi_D (deg)", 0, 360, () => f.phiD, v => { f.phiD = v; });
    for (const p of f.d.params) {
      if (p.kind === "float") {
        slider(f, grid, p.name, p.min, p.max, () => f.values[p.name], v => { f.values[p.name] = v; });
      } else if (p.kind === "bool") {
        grid.appendChild(el("label", { title: p.name }, p.name));
        const cell = el("div");
        check(f, cell, "", () => f.values[p.name], v => { f.values[p.name] = v; });
        grid.appendChild(cell);
        grid.appendChild(el("span"));
      } else {
        grid.appendChild(el("label", { title: p.name }, p.name));
        const pick = el("input", { type: "color" });
        pick.value = hex(f.values[p.name]);
        const text = el("span", {}, f.values[p.name].map(num).join(", "));
        pick.addEventListener("input", () => {
          const v = [1, 3, 5].map(k => parseInt(pick.value.slice(k, k + 2), 16) / 255);
          f.values[p.name] = v;
          text.textContent = v.map(num).join(", ");
          moved(f);
        });
        grid.appendChild(pick);
        grid.appendChild(text);
      }
    }
    root.appendChild(grid);
    const opts = el("div", { class: "options" });
    const chan = el("select");
    for (const c of Object.keys(GEO.masks)) chan.appendChild(el("option", { value: c }, c));
    chan.value = f.channel;
    chan.addEventListener("change", () => { f.channel = chan.value; moved(f); });
    const cl = el("label", {}, "plot ");
    cl.appendChild(chan);
    opts.appendChild(cl);
    check(f, opts, "log", () => f.log, v => { f.log = v; });
    check(f, opts, "\u00D7N\u00B7L", () => f.ndotl, v => { f.ndotl = v; });
    const ov = check(f, opts, "overlay", () => f.overlay, v => {
      f.overlay = v; if (f.dom.tick) f.dom.tick.checked = v;
    }, tickChanged).querySelector("input");
    f.dom_overlay = ov;
    check(f, opts, "sphere \u00D7N\u00B7L", () => f.sphereNdotl, v => { f.sphereNdotl = v; });
    check(f, opts, "double theta", () => f.doubleTheta, v => { f.doubleTheta = v; });
    root.appendChild(opts);
    const grid2 = el("div", { class: "controls" });
    slider(f, grid2, "exposure", -10, 10, () => f.exposure, v => { f.exposure = v; });
    slider(f, grid2, "gamma", 0.1, 5, () => f.gamma, v => { f.gamma = Math.max(v, 1e-3); });
    root.appendChild(grid2);
    f.dom_grid2 = grid2;
    let drag = null;
    lobe.addEventListener("pointerdown", e => { drag = [e.clientX, e.clientY]; lobe.setPointerCapture(e.pointerId); });
    lobe.addEventListener("pointerup", () => { drag = null; });
    lobe.addEventListener("pointermove", e => {
      if (!drag || !f.lobe) return;
      f.yaw += (e.clientX - drag[0]) * 0.01;
      f.pitch = Math.max(-1.5, Math.min(1.5, f.pitch + (e.clientY - drag[1]) * 0.01));
      drag = [e.clientX, e.clientY];
      drawLobe(f);
    });
    f.dom = { root, status, log, polar, cartesian, thetaH, thetaD, sphere, lobe, albedo,
      slice, object, figs };
    if (!f.shown) root.classList.add("hidden");
    main.appendChild(root);
  }

  function needs(view) { return VIEW === "all" || VIEW === view; }

  // ---------------------------------------------------------------- scheduling
  const pending = [];
  let timer = null;
  function queue(f) {
    if (f.queued || f.status === "failed") return;
    f.queued = true;
    pending.push(f);
    if (timer === null) timer = setTimeout(step, 0);
  }

  function draw(f) {
    if (hash.get("lose") === f.d.name && !f.lostOnce) {
      f.lostOnce = true;
      simulated = gl.getExtension("WEBGL_lose_context");
      simulated.loseContext();
    }
    if (!f.program) {
      const err = compile(f);
      if (err) { fail(f, err); return; }
    }
    computePolar(f);
    if (f.polar.looped) {
      fail(f, "a loop did not finish within " + f.d.loopCap + " iterations " +
        "(GLSL loops must end); the printed loops stop there");
      return;
    }
    // only the views shown are computed (all of them in "all"): a slider moves at the
    // speed of the view in front; a switch of view draws what it shows (layout)
    f.half = f.slice = f.lobe = f.albedo = f.sphereSite = null;
    f.sphereLooped = false;
    f.computedFor = VIEW;
    if (needs("theta_h") || needs("theta_d")) computeHalf(f);
    if (needs("slice")) computeSlice(f);
    drawOwn(f);
    if (!f.dom.root.hasAttribute("data-first-ms")) {   // when its first panel showed
      f.dom.root.setAttribute("data-first-ms", performance.now().toFixed(1));
    }
    if (needs("sphere")) computeSphere(f);
    if (needs("lobe")) { computeLobe(f); drawLobe(f); }
    if (needs("albedo")) { computeAlbedo(f); drawAlbedoOf(f); }
    const parts = [f.lobe, f.albedo, f.slice].concat(f.half ? [f.half.theta_h, f.half.theta_d] : []);
    if (f.sphereLooped || parts.some(x => x && x.looped)) {
      fail(f, "a loop did not finish within " + f.d.loopCap + " iterations on the " +
        "sphere, the 3D lobe, the theta_H/theta_D plots or the slice (GLSL loops must " +
      "end)");
      return;
    }
    if (DUMP) dump(f);
    f.status = "ok";
    f.obj = null;
    showStatus(f);
    f.dom.root.setAttribute("data-status", "ok");
    f.draws = (f.draws || 0) + 1;
    f.dom.root.setAttribute("data-draws", String(f.draws));
    resetObject(f);
    if (objectWanted(f)) refineObject(f);      // its first picture now, the rest later
  }

  // what the tests read (#dump=1): the values of every view computed
  function dump(f) {
    const root = f.dom.root, nums = v => v.map(x => isFinite(x) ? x : String(x));
    const at = site => Array.from(site).flatMap((v, k) => v ? [k] : []);
    const where = { polar: at(f.polar.site) };
    root.setAttribute("data-polar", JSON.stringify(f.polar.rgb.map(nums)));
    if (f.albedo) root.setAttribute("data-albedo", JSON.stringify(nums(f.albedo.rho)));
    if (f.slice) {
      const rgb = new Float32Array(3 * GEO.slice * GEO.slice);
      for (let i = 0; i < GEO.slice * GEO.slice; i++) {
        rgb.set(f.slice.rgb.subarray(4 * i, 4 * i + 3), 3 * i);
      }
      let bin = "";
      const bytes = new Uint8Array(rgb.buffer);
      for (let i = 0; i < bytes.length; i++) bin += String.fromCharCode(bytes[i]);
      root.setAttribute("data-slice", btoa(bin));
      where.slice = at(f.slice.site);
    }
    if (f.half) {
      for (const which of ["theta_h", "theta_d"]) {
        root.setAttribute("data-" + which.replace("_", "-"),
          JSON.stringify(f.half[which].rgb.map(nums)));
        where[which] = at(f.half[which].site);
      }
    }
    if (f.sphereSite) where.sphere = at(f.sphereSite);
    // the samples where GLSL leaves the value undefined, per view
    root.setAttribute("data-undefined-at", JSON.stringify(where));
  }

  function step() {
    timer = null;
    const f = pending.shift();
    if (!f) return;
    f.queued = false;
    if (!gl || gl.isContextLost()) return;
    try {
      draw(f);
    } catch (e) {
      if (gl.isContextLost()) {
        fail(f, "the WebGL context was lost while this file was drawn (a shader too " +
          "slow for the GPU's watchdog?); the other files are drawn again");
        return;              // webglcontextrestored queues the others
      }
      if (f.status !== "failed") fail(f, "drawing failed: " + e.message);
    }
    drawOverlay();
    if (pending.length) timer = setTimeout(step, 0);
    else { report(); refineSoon(); }
  }

  function drawAlbedoOf(f) {
    drawAlbedo(f.dom.albedo, f);
    f.dom.figs.albedo.querySelector(".words").textContent = "x: theta_L in degrees; " +
      "the integral of the plotted value \u00D7 cos theta_V over V (dashed: 1, " +
      "energy kept)";
  }

  // ---------------------------------------------------------------- the lit object
  // BRDF Explorer's Lit Object view as `brdfx scene` renders it (scene/): the object's
  // eye-space normals (the sphere exact, the teapot rasterized here from brdfx's
  // tessellation), then BRDF Explorer's 271 passes of 15 samples, a few passes per
  // draw (1, 2, 4 .. 32), summed here, so the picture refines and the page stays live.
  const OBJECTS = ["sphere", "teapot"], LIGHTS = ["ibl", "directional"],
    ENVS = ["furnace", "spot", "sky"], PASSES = 271, PER_PASS = 15;
  const SCENE = {
    object: OBJECTS.includes(hash.get("object")) ? hash.get("object") : "sphere",
    light: LIGHTS.includes(hash.get("light")) ? hash.get("light") : "ibl",
    env: ENVS.includes(hash.get("env")) ? hash.get("env") : "furnace",
    strip: null, stripName: null };
  let gbuffers = new Map();

  function bytesOf(text, T) {
    const bin = atob(text), u = new Uint8Array(bin.length);
    for (let i = 0; i < bin.length; i++) u[i] = bin.charCodeAt(i);
    return new T(u.buffer);
  }
  function gbuffer() {       // RGBA32F: the normal, w = 1 where covered; GL row 0 at the bottom
    const key = SCENE.object + ":" + SIZE;
    if (!gbuffers.has(key)) {
      gbuffers.set(key, SCENE.object === "sphere" ? sphereNormals(SIZE) : rasterTeapot(SIZE));
    }
    return gbuffers.get(key);
  }
  function sphereNormals(n) {        // objects.sphere
    const out = new Float32Array(n * n * 4);
    for (let y = 0; y < n; y++) {
      for (let x = 0; x < n; x++) {
        const px = (x + 0.5) / n * 2 - 1, py = (y + 0.5) / n * 2 - 1, r2 = px * px + py * py;
        if (r2 < 1) out.set([px, py, Math.sqrt(1 - r2), 1], 4 * (y * n + x));
      }
    }
    return out;
  }
  const TEAPOT_VS = "#version 300 es\nlayout(location = 0) in vec3 p;\n" +
    "layout(location = 1) in vec3 nrm;\nout vec3 v_n;\nvoid main() {\n    v_n = nrm;\n" +
    "    gl_Position = vec4(p.xy, (-p.z - " + GEO.teapot.eyeDistance.toFixed(1) +
    ") / 2.0, 1.0);\n}\n";
  // a triangle seen from behind shows the side that faces the eye (objects.mesh)
  const TEAPOT_FS = "#version 300 es\nprecision highp float;\nin vec3 v_n;\nout vec4 c;\n" +
    "void main() {\n    vec3 n = normalize(v_n);\n    c = vec4(gl_FrontFacing ? n : -n, 1.0);\n}\n";
  function rasterTeapot(n) {         // objects.mesh: the nearest surface's normal
    const T = GEO.teapot, made = [];
    const shader = (kind, text) => {
      const s = gl.createShader(kind);
      gl.shaderSource(s, text);
      gl.compileShader(s);
      made.push(() => gl.deleteShader(s));
      return s;
    };
    const prog = gl.createProgram();
    gl.attachShader(prog, shader(gl.VERTEX_SHADER, TEAPOT_VS));
    gl.attachShader(prog, shader(gl.FRAGMENT_SHADER, TEAPOT_FS));
    gl.linkProgram(prog);
    if (!gl.getProgramParameter(prog, gl.LINK_STATUS)) {
      throw new Error("the teapot's shader did not link: " + gl.getProgramInfoLog(prog));
    }
    const vao = gl.createVertexArray();
    gl.bindVertexArray(vao);
    for (const [loc, data] of [[0, T.positions], [1, T.normals]]) {
      const buf = gl.createBuffer();
      gl.bindBuffer(gl.ARRAY_BUFFER, buf);
      gl.bufferData(gl.ARRAY_BUFFER, bytesOf(data, Float32Array), gl.STATIC_DRAW);
      gl.enableVertexAttribArray(loc);
      gl.vertexAttribPointer(loc, 3, gl.FLOAT, false, 0, 0);
      made.push(() => gl.deleteBuffer(buf));
    }
    const tris = bytesOf(T.triangles, Uint16Array), ibo = gl.createBuffer();
    gl.bindBuffer(gl.ELEMENT_ARRAY_BUFFER, ibo);
    gl.bufferData(gl.ELEMENT_ARRAY_BUFFER, tris, gl.STATIC_DRAW);
    const tex = gl.createTexture(), depth = gl.createRenderbuffer(),
      fbo = gl.createFramebuffer();
    gl.bindTexture(gl.TEXTURE_2D, tex);
    gl.texImage2D(gl.TEXTURE_2D, 0, gl.RGBA32F, n, n, 0, gl.RGBA, gl.FLOAT, null);
    gl.bindRenderbuffer(gl.RENDERBUFFER, depth);
    gl.renderbufferStorage(gl.RENDERBUFFER, gl.DEPTH_COMPONENT24, n, n);
    gl.bindFramebuffer(gl.FRAMEBUFFER, fbo);
    gl.framebufferTexture2D(gl.FRAMEBUFFER, gl.COLOR_ATTACHMENT0, gl.TEXTURE_2D, tex, 0);
    gl.framebufferRenderbuffer(gl.FRAMEBUFFER, gl.DEPTH_ATTACHMENT, gl.RENDERBUFFER, depth);
    gl.viewport(0, 0, n, n);
    gl.clearColor(0, 0, 0, 0);
    gl.clearDepth(1);
    gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);
    gl.enable(gl.DEPTH_TEST);
    gl.depthFunc(gl.LESS);
    gl.useProgram(prog);
    gl.drawElements(gl.TRIANGLES, tris.length, gl.UNSIGNED_SHORT, 0);
    gl.disable(gl.DEPTH_TEST);
    const out = new Float32Array(n * n * 4);
    gl.readPixels(0, 0, n, n, gl.RGBA, gl.FLOAT, out);
    gl.bindVertexArray(null);
    gl.bindFramebuffer(gl.FRAMEBUFFER, null);
    for (const k of made) k();
    gl.deleteBuffer(ibo);
    gl.deleteVertexArray(vao);
    gl.deleteProgram(prog);
    gl.deleteTexture(tex);
    gl.deleteRenderbuffer(depth);
    gl.deleteFramebuffer(fbo);
    for (let k = 0; k < n * n; k++) {
      const o = 4 * k;
      if (out[o + 3] > 0.5) {
        const len = Math.hypot(out[o], out[o + 1], out[o + 2]) || 1;
        out[o] /= len; out[o + 1] /= len; out[o + 2] /= len; out[o + 3] = 1;
      } else {
        out[o] = out[o + 1] = out[o + 2] = out[o + 3] = 0;
      }
    }
    return out;
  }

  // A Radiance .hdr (RGBE, flat or run-length encoded, -Y H +X W), as OpenImageIO reads it
  function parseHDR(buf) {
    const b = new Uint8Array(buf);
    let i = 0;
    const line = () => {
      let s = "";
      while (i < b.length && b[i] !== 10 && s.length < 4096) s += String.fromCharCode(b[i++]);
      i++;
      return s;
    };
    if (!line().startsWith("#?")) throw new Error("not a Radiance .hdr file");
    for (;;) {
      if (i >= b.length) throw new Error("the .hdr header does not end");
      const l = line();
      if (l === "") break;
      if (l.startsWith("FORMAT=") && l !== "FORMAT=32-bit_rle_rgbe") {
        throw new Error("unsupported .hdr " + l);
      }
    }
    const m = /^-Y (\d+) \+X (\d+)$/.exec(line());
    if (!m) throw new Error("unsupported .hdr orientation (only -Y H +X W)");
    const h = +m[1], w = +m[2];
    if (!(w > 0 && h > 0 && w * h <= (1 << 24))) throw new Error("the .hdr is empty or too large");
    const out = new Float32Array(w * h * 3), scan = new Uint8Array(w * 4);
    const damaged = () => new Error("the .hdr file is damaged or cut short");
    for (let y = 0; y < h; y++) {
      if (w >= 8 && w < 32768 && b[i] === 2 && b[i + 1] === 2 && ((b[i + 2] << 8) | b[i + 3]) === w) {
        i += 4;
        for (let c = 0; c < 4; c++) {
          for (let x = 0; x < w;) {
            let n = b[i++];
            if (n > 128) {
              n -= 128;
              if (x + n > w || i >= b.length) throw damaged();
              const v = b[i++];
              for (let k = 0; k < n; k++) scan[4 * (x++) + c] = v;
            } else {
              if (n === 0 || x + n > w || i + n > b.length) throw damaged();
              for (let k = 0; k < n; k++) scan[4 * (x++) + c] = b[i++];
            }
          }
        }
      } else {
        if (i + 4 * w > b.length) throw damaged();
        scan.set(b.subarray(i, i + 4 * w));
        i += 4 * w;
      }
      for (let x = 0; x < w; x++) {
        const e = scan[4 * x + 3], f = e ? Math.pow(2, e - 136) : 0;
        for (let c = 0; c < 3; c++) out[3 * (y * w + x) + c] = scan[4 * x + c] * f;
      }
    }
    return { w, h, data: out };
  }
  function cubePoint(u, v) {         // env.cube_point
    const fu = u * 6, face = Math.min(Math.floor(fu), 5), s = (fu - Math.floor(fu)) * 2 - 1,
      t = v * 2 - 1;
    return [[1, t, -s], [-1, t, s], [s, 1, -t], [s, -1, t], [s, t, 1], [-s, t, -1]][face];
  }
  function latlongStrip(img) {        // env.Environment.strip of a lat-long image
    const F = Math.max(16, Math.min(512, Math.floor(img.w / 4))), W = 6 * F;
    const out = new Float32Array(W * F * 4), { w, h, data } = img;
    for (let r = 0; r < F; r++) {
      for (let c = 0; c < W; c++) {
        const p = cubePoint((c + 0.5) / W, (r + 0.5) / F), len = Math.hypot(p[0], p[1], p[2]);
        const d = p.map(x => x / len);
        const u = (0.5 + Math.atan2(d[0], -d[2]) / (2 * Math.PI)) * w - 0.5;
        const v = Math.acos(Math.max(-1, Math.min(1, d[1]))) / Math.PI * h - 0.5;
        const x0 = Math.floor(u), y0 = Math.floor(v), fx = u - x0, fy = v - y0;
        const ya = Math.max(0, Math.min(h - 1, y0)), yb = Math.max(0, Math.min(h - 1, y0 + 1));
        const xa = ((x0 % w) + w) % w, xb = (((x0 + 1) % w) + w) % w;
        for (let ch = 0; ch < 3; ch++) {
          const at = (yy, xx) => data[3 * (yy * w + xx) + ch];
          const top = at(ya, xa) * (1 - fx) + at(ya, xb) * fx;
          const bottom = at(yb, xa) * (1 - fx) + at(yb, xb) * fx;
          out[4 * (r * W + c) + ch] = top * (1 - fy) + bottom * fy;
        }
        out[4 * (r * W + c) + 3] = 1;
      }
    }
    return { W, F, data: out };
  }
  function uploadStrip(strip) {
    if (!shared.strip) shared.strip = gl.createTexture();
    gl.activeTexture(gl.TEXTURE1);
    gl.bindTexture(gl.TEXTURE_2D, shared.strip);
    gl.texImage2D(gl.TEXTURE_2D, 0, gl.RGBA32F, strip.W, strip.F, 0, gl.RGBA, gl.FLOAT,
      strip.data);
    gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MIN_FILTER, gl.NEAREST);
    gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MAG_FILTER, gl.NEAREST);
    gl.activeTexture(gl.TEXTURE0);
  }

  function objectWanted(f) {
    return f.shown && f.status === "ok" && (VIEW === "all" || VIEW === "object");
  }
  function resetObject(f) {
    f.obj = null;
    f.dom.root.setAttribute("data-object-done", "0");
  }
  // One more draw of f's lit object; true when it has all its samples.
  function refineObject(f) {
    const n = SIZE, ibl = SCENE.light === "ibl";
    if (!f.obj) {
      f.obj = { sum: new Float64Array(n * n * 3), site: new Int32Array(n * n), passes: 0,
        chunk: 1, n, done: false };
    }
    const o = f.obj, todo = ibl ? Math.min(o.chunk, PASSES - o.passes) : 1;
    if (SCENE.env === "file" && shared.strip) {
      gl.activeTexture(gl.TEXTURE1);
      gl.bindTexture(gl.TEXTURE_2D, shared.strip);
      gl.activeTexture(gl.TEXTURE0);
    }
    const out = run(f, n, n, { brdfx_mode: ["i", ibl ? 3 : 4], brdfx_size: ["f", n],
      brdfx_first: ["i", o.passes], brdfx_passes: ["i", todo],
      brdfx_env: ["i", SCENE.env === "file" ? 3 : ENVS.indexOf(SCENE.env)],
      brdfx_strip: ["i", 1], brdfx_L: ["v", dir(deg(f.theta), deg(f.phi))] }, gbuffer());
    if (looped(out)) {
      fail(f, "a loop did not finish within " + f.d.loopCap + " iterations on the lit " +
        "object (GLSL loops must end)");
      return true;
    }
    const site = sitesOf(out, n * n);
    for (let k = 0; k < n * n; k++) {
      for (let c = 0; c < 3; c++) o.sum[3 * k + c] += out[4 * k + c];
      if (!o.site[k]) o.site[k] = site[k];
    }
    o.passes += todo;
    o.chunk = Math.min(2 * o.chunk, 32);
    o.done = !ibl || o.passes >= PASSES;
    o.samples = ibl ? o.passes * PER_PASS : 1;
    drawObject(f);
    return o.done;
  }
  function objectLinear(f) {        // (n x n x 3) linear light, row 0 at the top
    const o = f.obj, n = o.n, lin = new Float32Array(n * n * 3);
    for (let r = 0; r < n; r++) {
      for (let x = 0; x < n; x++) {
        const src = 3 * ((n - 1 - r) * n + x), dst = 3 * (r * n + x);
        for (let c = 0; c < 3; c++) lin[dst + c] = o.sum[src + c] / o.samples;
      }
    }
    return lin;
  }
  function drawObject(f) {          // scene.to_display: x 2^exposure, ^(1/gamma)
    const o = f.obj, n = o.n, lin = objectLinear(f), canvas = f.dom.object;
    canvas.width = n; canvas.height = n;
    const ctx = canvas.getContext("2d"), img = ctx.createImageData(n, n), k = Math.pow(2, f.exposure);
    for (let p = 0; p < n * n; p++) {
      for (let c = 0; c < 3; c++) {
        const v = lin[3 * p + c] * k;
        img.data[4 * p + c] = Math.round(255 * Math.pow(Math.min(1, Math.max(0,
          isNaN(v) ? 0 : v)), 1 / f.gamma));
      }
      img.data[4 * p + 3] = 255;
    }
    markPixels(img.data, o.site, p => (n - 1 - Math.floor(p / n)) * n + p % n);
    ctx.putImageData(img, 0, 0);
    const what = SCENE.light === "ibl" ? (SCENE.env === "file" ? SCENE.stripName : SCENE.env) +
      " environment, " + o.samples + " of " + PASSES * PER_PASS + " samples" :
      "directional light at theta " + num(f.theta) + ", phi " + num(f.phi) + " deg";
    f.dom.figs.object.querySelector(".words").textContent = SCENE.object + ", " + what +
      ", " + n + " \u00D7 " + n + "; exposure and gamma as the sphere's";
    f.dom.root.setAttribute("data-object-samples", String(o.samples));
    if (!f.dom.root.hasAttribute("data-object-first-ms")) {
      f.dom.root.setAttribute("data-object-first-ms", performance.now().toFixed(1));
    }
    if (o.done) {
      if (DUMP) {
        let bin = "";
        const bytes = new Uint8Array(lin.buffer);
        for (let i = 0; i < bytes.length; i += 8192) {
          bin += String.fromCharCode.apply(null, bytes.subarray(i, i + 8192));
        }
        f.dom.root.setAttribute("data-object", btoa(bin));
        f.dom.root.setAttribute("data-object-size", String(n));
      }
      f.dom.root.setAttribute("data-object-done", "1");
      if (!f.dom.root.hasAttribute("data-object-done-ms")) {
        f.dom.root.setAttribute("data-object-done-ms", performance.now().toFixed(1));
      }
      showStatus(f);
    }
  }
  let refineTimer = null;
  function refineSoon() {
    if (refineTimer === null) refineTimer = setTimeout(refineStep, 0);
  }
  function refineStep() {            // the least refined shown file first
    refineTimer = null;
    if (pending.length || !gl || gl.isContextLost()) return;   // step() comes back here
    const todo = files.filter(f => objectWanted(f) && !(f.obj && f.obj.done));
    if (!todo.length) return;
    const f = todo.reduce((a, b) => ((a.obj ? a.obj.passes : 0) <= (b.obj ? b.obj.passes : 0)
      ? a : b));
    try {
      refineObject(f);
    } catch (e) {
      if (!gl.isContextLost() && f.status !== "failed") fail(f, "the lit object failed: " + e.message);
    }
    refineSoon();
  }
  function sceneChanged() {
    for (const f of files) if (f.dom) resetObject(f);
    writeHash();
    for (const f of files) if (objectWanted(f)) { try { refineObject(f); } catch (e) { fail(f, e.message); } }
    refineSoon();
  }
  function buildSceneControls() {
    const header = document.querySelector("header");
    const box = el("span", { id: "brdfx-scene" });
    const pick = (label, options, key) => {
      const lab = el("label", {}, label + " ");
      const s = el("select", { "data-scene": key });
      for (const o of options) s.appendChild(el("option", { value: o }, o));
      s.value = SCENE[key];
      s.addEventListener("change", () => {
        if (s.value === "file\u2026") { s.value = SCENE[key]; file.click(); return; }
        SCENE[key] = s.value;
        sceneChanged();
      });
      lab.appendChild(s);
      box.appendChild(lab);
      box.appendChild(document.createTextNode(" "));
      return s;
    };
    pick("object", OBJECTS, "object");
    pick("light", LIGHTS, "light");
    const envSelect = pick("env", ENVS.concat(["file\u2026"]), "env");
    const file = el("input", { type: "file", accept: ".hdr", class: "hidden", id: "brdfx-env-file" });
    file.addEventListener("change", () => {
      const got = file.files && file.files[0];
      if (!got) return;
      got.arrayBuffer().then(buf => {
        const strip = latlongStrip(parseHDR(buf));
        uploadStrip(strip);
        SCENE.strip = strip;
        SCENE.stripName = got.name;
        SCENE.env = "file";
        if (![...envSelect.options].some(o => o.value === "file")) {
          envSelect.insertBefore(el("option", { value: "file" }, got.name), envSelect.lastChild);
        } else {
          envSelect.querySelector("option[value='file']").textContent = got.name;
        }
        envSelect.value = "file";
        pageStatus.textContent = "environment " + got.name + ": " + strip.F + " texels a face side";
        sceneChanged();
      }).catch(e => { pageStatus.textContent = got.name + ": " + e.message; });
    });
    box.appendChild(file);
    header.appendChild(box);
  }

  // a file's own views, each at its own scale
  function drawOwn(f) {
    const e = polarExtent(f.polar.xy), R = Math.max(1, e) * 1.08;
    drawPolar(f.dom.polar, [{ xy: f.polar.xy, color: f.color, theta: f.theta,
      site: f.polar.site }], R);
    f.dom.figs.polar.querySelector(".words").textContent = "scale " +
      num(+R.toPrecision(4)) + " = 1.08 \u00D7 " + (e > 1 ? "its largest value with " +
      "theta_V \u2264 85\u00B0" : "the unit hemisphere");
    drawCartesian(f.dom.cartesian, f);
    f.dom.figs.cartesian.querySelector(".words").textContent =
      "x: theta_V in degrees (+ = mirror side), plane phi_V = phi_in";
    if (f.slice) {
      drawSlice(f.dom.slice, f);
      f.dom.figs.slice.querySelector(".words").textContent = "theta_H 0 .. 90 deg left " +
        "to right, theta_D 0 .. 90 deg bottom to top; phi_H = phi_in, phi_D = " +
        num(f.phiD) + " deg; exposure and gamma as the sphere's";
    }
    if (f.half) {
      drawHalf(f.dom.thetaH, f, "theta_h");
      f.dom.figs.theta_h.querySelector(".words").textContent = "x: theta_H in degrees; " +
        "theta_D = " + num(f.thetaD) + " deg (BRDF Explorer's half/difference angles)";
      drawHalf(f.dom.thetaD, f, "theta_d");
      f.dom.figs.theta_d.querySelector(".words").textContent = "x: theta_D in degrees; " +
        "theta_H = " + num(f.thetaH) + " deg";
    }
  }

  // Views sized to the window; a switch of view needs no reload.
  function layout() {
    const single = VIEW !== "all" && VIEW !== "overlay";
    const wide = Math.max(320, Math.min(window.innerWidth - 24, single ? 1600 : 760));
    document.documentElement.style.setProperty("--panel", wide + "px");
    const w = single ? wide - 20 : Math.floor((wide - 34) / 2);
    const tall = Math.max(160, window.innerHeight - 220);
    for (const f of files) {
      for (const [name, fig] of Object.entries(f.dom.figs)) {
        fig.classList.toggle("hidden", !(VIEW === "all" || VIEW === name));
      }
      const h = single ? Math.min(Math.round(w * 0.58), tall) : Math.round(w * 0.6);
      for (const c of [f.dom.polar, f.dom.cartesian, f.dom.thetaH, f.dom.thetaD,
        f.dom.lobe, f.dom.albedo]) {
        c.width = w; c.height = c === f.dom.lobe && single ? Math.min(w, tall) : h;
      }
      const side = single ? Math.min(w, tall) : w;
      f.dom.sphere.style.width = f.dom.sphere.style.height = side + "px";
      f.dom.slice.style.width = f.dom.slice.style.height = side + "px";   // scaled up
      f.dom.object.style.width = f.dom.object.style.height = side + "px";
      f.dom.slice.style.imageRendering = "pixelated";
      for (const fig of Object.values(f.dom.figs)) fig.style.width = (w + 2) + "px";
      f.dom_grid2.classList.toggle("hidden", VIEW !== "all" && VIEW !== "sphere" &&
        VIEW !== "slice" && VIEW !== "object");
      f.dom.root.classList.toggle("hidden", !f.shown || VIEW === "overlay");
      if (f.polar && f.status === "ok") {
        drawOwn(f);
        if (f.lobe) drawLobe(f);
        if (f.albedo) drawAlbedoOf(f);
        // a view this file's last draw did not compute: drawn now
        if (f.computedFor !== "all" && f.computedFor !== VIEW && VIEW !== "overlay" &&
            VIEW !== "object" && VIEW !== "polar" && VIEW !== "cartesian") queue(f);
      }
    }
    overlayPanel.classList.toggle("hidden", !(VIEW === "all" || VIEW === "overlay"));
    const oc = overlayPanel.querySelector("canvas");
    oc.width = VIEW === "overlay" ? wide - 20 : Math.min(470, wide - 20);
    oc.height = Math.round(oc.width * 0.6);
    drawOverlay();
    refineSoon();
  }

  function report() {
    const shown = files.filter(f => f.shown);
    const ok = shown.filter(f => f.status === "ok").length;
    pageStatus.textContent = ok + " of " + shown.length + " files drawn" +
      (ok < shown.length ? "; " + (shown.length - ok) + " failed (see their panels)" : "");
    pageStatus.setAttribute("data-done", "1");
    if (!pageStatus.hasAttribute("data-done-ms")) {
      pageStatus.setAttribute("data-done-ms", performance.now().toFixed(1));
    }
  }

  // ---------------------------------------------------------------- start
  for (const f of files) build(f);
  buildSceneControls();
  buildOverlayLegend();
  markFocus();
  const viewSelect = document.getElementById("brdfx-view");
  for (const v of VIEWS) viewSelect.appendChild(el("option", { value: v }, v));
  viewSelect.value = VIEW;
  viewSelect.addEventListener("change", () => { VIEW = viewSelect.value; layout(); writeHash(); });
  layout();
  window.addEventListener("resize", layout);
  // a fragment typed or pasted by the user (not the ones writeHash writes) reloads
  window.addEventListener("hashchange", () => location.reload());
  const err = initGL();
  if (err) {
    for (const f of files) if (f.shown) fail(f, err);
    report();
  } else {
    for (const f of files) if (f.shown || f.overlay) queue(f);
    if (!pending.length) report();
  }
})();
