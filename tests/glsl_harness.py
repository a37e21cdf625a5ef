"""Shared pieces of the GLSL evaluator tests: random inputs and the Mesa comparison.

Tolerance policy (evaluator float32 `ev` vs Mesa llvmpipe float32 `gl`, per lane and
channel):
    |gl - ev| <= ATOL + RTOL * max(|gl|, |ev|) + SPREAD * |ev - ev64| + PERT * dev
- ATOL = 1e-6, RTOL = 1e-5: a few float32 ulps (llvmpipe may fuse a*b+c, reorder).
- |ev - ev64|: how far float32 rounding alone moves this lane (cancellation,
  ill-conditioned formulas); SPREAD = 4.
- dev: the largest change of the float64 result when every float operation is nudged
  by one float32 rounding and every transcendental built-in (acos, pow, exp, ...) by
  the error Mesa's implementation has (measured; OP_ERROR, GPU_ERROR below: e.g.
  acos +-4e-4 absolute, pow (3e-6 + 1.4e-7 |y|) relative), over NPERT runs: all
  nudges up, all down, then random signs per call site; PERT = 2. The nudges go in
  through the compiler's instrument hook (Perturbation). This lets a shader that amplifies acos'
  error (pow(cos(acos(x) - ...), 100)) differ as much as the error model explains,
  and no more.
Non-finite results must match in kind (NaN / +inf / -inf) on every random lane.
On the few fixed edge lanes (L = V = N, grazing, L = -V so that H = normalize(0))
a non-finite value on one side may meet anything on the other, because GLSL leaves
those results undefined and llvmpipe's pow differs there from IEEE and GPUs (it
returns 0 for pow(0, -4.0) and pow(NaN, 5.0), measured); finite results on the edge
lanes must still agree. No fraction of lanes is excused: one lane outside fails.
"""
from __future__ import annotations

import functools

import numpy as np

ATOL = 1e-6
RTOL = 1e-5
SPREAD = 4.0
PERT = 2.0
NPERT = 6

# Relative size of one float32 rounding (2^-23, an ulp at the bottom of a binade).
OP_ERROR = 2.0 ** -23

# (relative, absolute) error of float32 built-ins in Mesa llvmpipe, measured against
# float64 over their domains (llvmpipe's acos/asin are polynomial approximations,
# about 4e-4 off; its exp2/log2 about 2 ulp; the hyperbolic functions are built from
# exp, which loses about 1e-4 relative near 0).
GPU_ERROR = {
    "acos": (0.0, 4e-4), "asin": (0.0, 4e-4), "atan": (3e-5, 4e-6),
    "log": (1e-6, 5e-7), "log2": (1e-6, 5e-7), "exp": (2e-6, 0.0), "exp2": (2e-6, 0.0),
    "pow": (3e-6, 0.0), "sin": (3e-7, 1e-7), "cos": (3e-7, 1e-7), "tan": (3e-7, 1e-7),
    "sqrt": (2e-7, 0.0), "inversesqrt": (2e-7, 0.0), "sinh": (1e-4, 1e-7),
    "cosh": (1e-4, 1e-7), "tanh": (1e-4, 1e-7), "asinh": (1e-4, 1e-7),
    "acosh": (1e-4, 1e-7), "atanh": (1e-4, 1e-7),
}


class Perturbation:
    """The compiler's instrument hook for the error-bound runs (use with float64):
    every float operation's result is nudged by OP_ERROR relative and every built-in
    of GPU_ERROR by its error bound, all up (seed 0), all down (seed 1) or with a
    random sign per call site (other seeds)."""

    def __init__(self, seed):
        self.rng = np.random.default_rng(seed)
        self.sign = {0: 1.0, 1: -1.0}.get(seed)

    def wrap(self, f, op):
        rel, absolute = GPU_ERROR.get(op, (0.0, 0.0))
        rel += OP_ERROR
        sign = self.sign if self.sign is not None else float(self.rng.choice((-1.0, 1.0)))

        def nudged(*a):
            r = f(*a)
            if r.dtype.kind != "f":
                return r
            err = absolute + rel * np.abs(r)
            if op == "pow":   # exp2(y * log2(x)): log2's error near 1 times |y|
                err = err + (1.4e-7 * np.abs(a[1])
                             + 2e-8 * np.abs(a[1] * np.log2(np.abs(a[0])))) * np.abs(r)
            return r + sign * err
        return nudged


# one factory per seed, the same objects every time, so each file compiles each once
PERTURBATIONS = [functools.partial(Perturbation, seed) for seed in range(NPERT)]


def unit_vectors(rng, n, hemisphere=True):
    v = rng.normal(size=(n, 3))
    v /= np.linalg.norm(v, axis=1, keepdims=True)
    if hemisphere:
        v[:, 2] = np.abs(v[:, 2])
    return v.astype(np.float32)


def random_params(rng, parameters):
    """Random slider values: floats on BRDF Explorer's 1000-step grid, bools, colours."""
    out = {}
    for p in parameters:
        if p.kind == "float":
            k = rng.integers(0, 1001)
            out[p.name] = float(np.float32(p.min + (k / 1000) * (p.max - p.min)))
        elif p.kind == "bool":
            out[p.name] = bool(rng.integers(0, 2))
        else:
            out[p.name] = tuple(float(x) for x in rng.random(3).astype(np.float32))
    return out


def compare(ev32, ev64, gl, dev=0.0, edge=None):
    """Indices of lanes that break the tolerance policy (edge: bool mask of the
    edge lanes, where undefined non-finite results need not match)."""
    ev32 = np.asarray(ev32, np.float64)
    ev64 = np.asarray(ev64, np.float64)
    gl = np.asarray(gl, np.float64)
    dev = np.nan_to_num(np.asarray(dev, np.float64), nan=0.0, posinf=np.inf)
    fin = np.isfinite(ev32) & np.isfinite(gl)
    kind_ok = np.where(fin, True, (np.isnan(ev32) & np.isnan(gl)) | (ev32 == gl))
    if edge is not None:
        kind_ok |= np.asarray(edge)[:, None] & ~fin
    with np.errstate(invalid="ignore"):
        spread = np.where(np.isfinite(ev64), np.abs(ev32 - ev64), np.inf)
        tol = (ATOL + RTOL * np.maximum(np.abs(gl), np.abs(ev32)) + SPREAD * spread
               + PERT * dev)
        err = np.abs(gl - ev32)
        bad = ~kind_ok | (fin & (err > tol))
    lanes = np.nonzero(bad.any(axis=-1))[0]
    return lanes


# edge directions appended to every run: normal incidence, grazing, L = V, L = -V
# (H = normalize(0) is NaN), and directions just below the surface
_EDGE = np.array([
    [[0, 0, 1], [0, 0, 1]], [[1, 0, 0], [-1, 0, 0]], [[1, 0, 0], [1, 0, 0]],
    [[0.6, 0, 0.8], [-0.6, 0, -0.8]], [[0, 1, 0], [0, 0, 1]], [[0.6, 0, 0.8], [0.6, 0, 0.8]],
    [[0.6, 0, -0.8], [0, 0.6, 0.8]], [[0, 0, -1], [0, 0, 1]], [[0.8, 0.6, 0], [0, 0, 1]],
], dtype=np.float32)


def crosscheck(brdf, glprog, rng, n=2000, hemisphere=True, params=None, frame=False):
    """Run both backends on the same random inputs; return (lanes that fail, inputs)."""
    L = np.concatenate([unit_vectors(rng, n - len(_EDGE), hemisphere), _EDGE[:, 0]])
    V = np.concatenate([unit_vectors(rng, n - len(_EDGE), hemisphere), _EDGE[:, 1]])
    if frame:   # random orthonormal frames too, for test shaders that use N, X, Y
        N = unit_vectors(rng, n, False)
        X = np.cross(N, unit_vectors(rng, n, False))
        X /= np.linalg.norm(X, axis=1, keepdims=True)
        Y = np.cross(N, X)
        dirs = (L, V, N.astype(np.float32), X.astype(np.float32), Y.astype(np.float32))
    else:
        dirs = (L, V, (0, 0, 1), (1, 0, 0), (0, 1, 0))
    params = random_params(rng, brdf.parameters) if params is None else params
    ev32 = brdf.evaluate(*dirs, params=params)
    ev64 = brdf.evaluate(*dirs, params=params, precision="float64")
    dev = 0.0
    with np.errstate(invalid="ignore"):
        for perturbation in PERTURBATIONS:
            pert = brdf.evaluate(*dirs, params=params, precision="float64",
                                 instrument=perturbation)
            dev = np.fmax(dev, np.abs(pert - ev64))
    full = [np.broadcast_to(np.asarray(d, np.float32), (n, 3)) for d in dirs]
    gl = glprog.evaluate(*full, params=params)
    edge = np.zeros(n, dtype=bool)
    edge[n - len(_EDGE):] = True
    return compare(ev32, ev64, gl, dev, edge), (full, params, ev32, ev64, gl)


def assert_agrees(brdf, prog, name, trials, n, hemisphere, frame, seed, who="mesa"):
    """crosscheck() trials times (the first at the file's defaults, the others at random
    slider values); pytest.fail naming the first lane that disagrees."""
    import pytest
    rng = np.random.default_rng(seed)
    for trial in range(trials):
        params = {p.name: p.default for p in brdf.parameters} if trial == 0 else None
        bad, (dirs, params, e32, e64, got) = crosscheck(
            brdf, prog, rng, n=n, hemisphere=hemisphere and trial % 2 == 0,
            params=params, frame=frame)
        if len(bad):
            i = bad[0]
            pytest.fail(f"{name}: {len(bad)} of {n} lanes disagree (trial {trial}, params "
                        f"{params}); first: L={dirs[0][i]} V={dirs[1][i]} N={dirs[2][i]} "
                        f"evaluator={e32[i]} float64={e64[i]} {who}={got[i]}")


# ---------------------------------------------------------------- loader fuzzing
FUZZ_TOKENS = ["(", ")", "{", "}", "[", "]", ";", ",", ".", "=", "+=", "*=", "++", "--",
               "?", ":", "&&", "||", "!", "-", "*", "/", "%", "<<", "<", "==", "0", "1.5",
               "1e40", "0x7", "float", "int", "vec3", "mat2", "bool", "return", "if",
               "else", "for", "while", "do", "break", "continue", "const", "out",
               "inout", "L", "x", "BRDF", "dot", "pow", "switch", "struct", "uint", "3u",
               "/*", "*/", "//", "\n", " ", "#", "::end shader", "::begin shader",
               "float[2]", ".xyz", "true", "1.0x", "08", "1.2.3", "gl_Foo"]
_HUGE = ["9" * 400, "1e99999", "0x" + "f" * 300, "1." + "0" * 5000, "4294967296",
         "-2147483649", "1e-99999", "3.4028236e38"]


def mutate(text, rng, count=None):
    """text with 1-4 (or count) random edits: insert, delete or duplicate characters
    or tokens, truncate, a huge number, a very long line."""
    for _ in range(count or int(rng.integers(1, 5))):
        n = len(text)
        pos = int(rng.integers(0, n + 1))
        kind = int(rng.integers(0, 9))
        if kind == 0:      # delete a span
            text = text[:pos] + text[pos + int(rng.integers(1, 12)):]
        elif kind == 1:    # insert a token
            text = text[:pos] + str(rng.choice(FUZZ_TOKENS)) + text[pos:]
        elif kind == 2:    # duplicate a span
            text = text[:pos] + text[pos:pos + int(rng.integers(1, 200))] + text[pos:]
        elif kind == 3:    # replace a character (ASCII or not)
            ch = chr(int(rng.choice([rng.integers(32, 127), rng.integers(128, 0x3000)])))
            text = text[:pos] + ch + text[pos + 1:]
        elif kind == 4:    # insert a character
            text = text[:pos] + chr(int(rng.integers(32, 127))) + text[pos:]
        elif kind == 5:    # truncate
            text = text[:pos]
        elif kind == 6:    # a huge number
            text = text[:pos] + str(rng.choice(_HUGE)) + text[pos:]
        elif kind == 7:    # a very long line: one token repeated
            tok = str(rng.choice(["(", "-", "n + ", "1.0, ", "x", "{", "[0]", ".x"]))
            text = text[:pos] + tok * int(rng.integers(100, 20000)) + text[pos:]
        else:              # delete a token (a run of word characters or one symbol)
            m = _TOKEN.search(text, pos)
            if m:
                text = text[:m.start()] + text[m.end():]
    return text


_TOKEN = __import__("re").compile(r"\w+|[^\w\s]")
FUZZ_L = np.array([[0.6, 0.0, 0.8], [0.0, 0.0, 1.0], [1.0, 0.0, 0.0]])
FUZZ_V = np.array([[0.0, 0.6, 0.8], [0.0, 0.0, 1.0], [-1.0, 0.0, 0.0]])


def load_and_run(text, path="fuzz.brdf"):
    """'loaded' or 'refused'; anything but BrdfxError propagates. A small loop cap
    keeps mutated endless loops cheap (the cap raises BrdfxError)."""
    from brdfexplorer_export import BrdfxError, loads
    try:
        brdf = loads(text, path)
        brdf.evaluate(FUZZ_L, FUZZ_V, loop_cap=200, chunk=2)
    except BrdfxError as e:
        assert e.file == path or e.file is None, str(e)
        assert "\n" not in str(e), str(e)
        return "refused"
    return "loaded"
