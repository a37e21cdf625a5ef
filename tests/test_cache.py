"""The result cache (brdfexplorer_export/cache.py): exact hits, misses on every input
that changes a result, concurrent writers, broken files and folders bypassed."""
import json
import math
import os
import shutil
import sqlite3
import subprocess
import sys
import textwrap

import numpy as np
import pytest

from brdfexplorer_export import cache
from brdfexplorer_export.lobes import fitted

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def counter(value):
    calls = []

    def compute():
        calls.append(1)
        return value
    return compute, calls


def get(store, kind, parts, compute):
    missing = object()
    v = store.get(kind, parts, missing)
    if v is missing:
        v = compute()
        store.put(kind, parts, v)
    return v


VALUE = {"counts": {"alu": 3, "total": 7}, "cycles": (4.0, 1.5, math.inf),
         "rows": [{"n": 1.0, "err": 1e-300, "nan": math.nan}], "flag": True, "none": None,
         "coeffs": ((-1.4426950408889634, 0.1), 2.7e-05),
         "table": np.arange(12, dtype=np.float64).reshape(3, 4) / 7.0,
         "f32": np.array([0.1, 0.2], dtype=np.float32), "text": "v_exp_f32 v1, v2\n"}


def same(a, b) -> bool:
    if isinstance(a, np.ndarray):
        return isinstance(b, np.ndarray) and a.dtype == b.dtype and a.shape == b.shape \
            and a.tobytes() == b.tobytes()
    if isinstance(a, float) and math.isnan(a):
        return isinstance(b, float) and math.isnan(b)
    if type(a) is not type(b):
        return False
    if isinstance(a, dict):
        return a.keys() == b.keys() and all(same(a[k], b[k]) for k in a)
    if isinstance(a, (list, tuple)):
        return len(a) == len(b) and all(same(x, y) for x, y in zip(a, b))
    return a == b


def test_a_hit_returns_exactly_what_the_miss_computed(tmp_path):
    compute, calls = counter(VALUE)
    first = get(cache.Store(str(tmp_path)), "isa", ("gfx1100", "text"), compute)
    again = get(cache.Store(str(tmp_path)), "isa", ("gfx1100", "text"), compute)  # a new run
    assert calls == [1]
    assert same(first, VALUE) and same(again, VALUE)
    assert not same({"x": (1.0,)}, {"x": [1.0]})    # the comparison itself tells tuples


def test_a_hit_is_a_copy(tmp_path):
    store = cache.Store(str(tmp_path))
    store.put("fit", ("a",), {"x": [1.0]})
    store.get("fit", ("a",))["x"].append(2.0)
    assert store.get("fit", ("a",)) == {"x": [1.0]}


@pytest.mark.parametrize("change", ["text", "target", "compiler", "package"])
def test_a_change_of_any_input_misses(tmp_path, monkeypatch, change):
    base = ("gfx1100", "glslang 11 + Mesa 22.3.6", "void main() {}")
    store = cache.Store(str(tmp_path))
    store.put("isa", base, {"total": 1})
    parts = {"text": base[:2] + ("void main() { }",),
             "target": ("gfx1030",) + base[1:],
             "compiler": (base[0], "glslang 11 + Mesa 23.0.0", base[2]),
             "package": base}[change]
    if change == "package":
        monkeypatch.setattr(cache, "_CODE", ["0.2.0+0000"])
    fresh = cache.Store(str(tmp_path))
    assert fresh.get("isa", parts) is None and fresh.misses == 1
    monkeypatch.undo()
    assert cache.Store(str(tmp_path)).get("isa", base) == {"total": 1}


def test_the_code_identity_names_the_version_and_the_source():
    ident = cache.code_identity()
    assert ident.startswith(cache.__version__ + "+") and len(ident.split("+")[1]) == 16


def test_fits_come_from_the_cache(tmp_path, monkeypatch):
    member = fitted.Member("exp2", 2)
    store = cache.Store(str(tmp_path))
    monkeypatch.setattr(cache, "_STORE", store)
    fitted.fit_at.cache_clear()
    calls = []
    real = fitted._fit_at
    monkeypatch.setattr(fitted, "_fit_at", lambda m, n: calls.append(n) or real(m, n))
    miss = fitted.fit_at(member, 37.0)
    fitted.fit_at.cache_clear()
    monkeypatch.setattr(cache, "_STORE", cache.Store(str(tmp_path)))  # a new run
    hit = fitted.fit_at(member, 37.0)
    fitted.fit_at.cache_clear()
    assert calls == [37.0] and hit == miss and isinstance(hit[0], tuple)


def test_timings_are_not_reused_across_runs_unless_asked(tmp_path):
    cache.Store(str(tmp_path)).put(cache.TIMING, ("llvmpipe", "lobe"), {"ns": 1.25})
    assert cache.Store(str(tmp_path)).get(cache.TIMING, ("llvmpipe", "lobe")) is None
    reuse = cache.Store(str(tmp_path), reuse_timings=True)
    assert reuse.get(cache.TIMING, ("llvmpipe", "lobe")) == {"ns": 1.25}


def test_disabled_cache_reads_and_writes_nothing_on_disk(tmp_path):
    store = cache.Store(str(tmp_path / "c"), enabled=False)
    store.put("fit", ("a",), 1.0)
    assert cache.Store(str(tmp_path / "c"), enabled=False).get("fit", ("a",)) is None
    assert not (tmp_path / "c").exists()


_WRITER = textwrap.dedent("""
    import sys
    from brdfexplorer_export import cache
    store = cache.Store(sys.argv[1])
    for i in range(150):
        store.put("fit", (sys.argv[2], i), {"i": i, "who": sys.argv[2]})
        store.put("fit", ("shared", i % 10), {"i": i % 10})
    print(store.broken)
""")


def test_two_processes_writing_at_once_lose_nothing(tmp_path):
    env = {**os.environ, "PYTHONPATH": ROOT}
    procs = [subprocess.Popen([sys.executable, "-c", _WRITER, str(tmp_path), who],
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                              env=env) for who in ("a", "b")]
    outs = [p.communicate(timeout=300) for p in procs]
    assert [p.returncode for p in procs] == [0, 0], outs
    assert [o.strip() for o, _ in outs] == ["None", "None"] and not any(e for _, e in outs)
    store = cache.Store(str(tmp_path))
    for who in ("a", "b"):
        assert [store.get("fit", (who, i)) for i in range(150)] == \
            [{"i": i, "who": who} for i in range(150)]
    assert store.info()["entries"] == 310


def _filled(folder) -> str:
    store = cache.Store(str(folder))
    for i in range(300):
        store.put("errors", ("row", i), {"rms": [float(i)] * 50})
    store._close()
    path = os.path.join(str(folder), cache.FILE)
    # fold the write-ahead log into the file, as a process that ends does
    db = sqlite3.connect(path)
    db.execute("PRAGMA wal_checkpoint(TRUNCATE)")
    db.close()
    return path


def test_a_truncated_cache_is_said_once_and_bypassed(tmp_path, capsys):
    path = _filled(tmp_path)
    with open(path, "r+b") as f:
        f.truncate(os.path.getsize(path) // 3)
    store = cache.Store(str(tmp_path))
    computed = []

    def truth(i):
        return lambda: computed.append(i) or {"rms": [float(i)] * 50}
    # every answer is right: an entry that survived, or computed afresh
    for i in range(300):
        assert get(store, "errors", ("row", i), truth(i)) == {"rms": [float(i)] * 50}
    err = capsys.readouterr().err
    assert err.count("brdfx: warning: result cache") == 1 and "Traceback" not in err
    assert store.broken and computed


def test_a_file_that_is_not_a_database_is_said_once_and_bypassed(tmp_path, capsys):
    with open(tmp_path / cache.FILE, "wb") as f:
        f.write(b"this is not an SQLite file" * 100)
    store = cache.Store(str(tmp_path))
    compute, calls = counter(3.5)
    assert [get(store, "fit", ("a", i), compute) for i in range(3)] == [3.5] * 3
    err = capsys.readouterr().err
    assert err.count("brdfx: warning: result cache") == 1 and "not used" in err
    assert calls == [1, 1, 1] and store.broken


def test_a_value_that_does_not_decode_is_a_miss(tmp_path):
    store = cache.Store(str(tmp_path))
    store.put("fit", ("a",), 1.0)
    k = cache.key("fit", ("a",))
    store._connect().execute("UPDATE results SET value = ? WHERE key = ?", ("{not json", k))
    fresh = cache.Store(str(tmp_path))
    assert fresh.get("fit", ("a",)) is None and fresh.broken is None
    fresh.put("fit", ("a",), 2.0)
    assert cache.Store(str(tmp_path)).get("fit", ("a",)) == 2.0


def test_another_schema_starts_afresh(tmp_path):
    store = cache.Store(str(tmp_path))
    store.put("fit", ("a",), 1.0)
    store._connect().execute(f"PRAGMA user_version={cache.SCHEMA + 1}")
    store._close()
    fresh = cache.Store(str(tmp_path))
    assert fresh.get("fit", ("a",)) is None and fresh.broken is None
    assert fresh.info()["entries"] == 0


def _read_only(folder):
    """Make folder read-only (chattr +i for root, who ignores the mode bits);
    returns how to undo it, or None where this file system allows neither."""
    if os.geteuid() != 0:
        os.chmod(folder, 0o555)
        return lambda: os.chmod(folder, 0o755)
    if shutil.which("chattr") and subprocess.run(["chattr", "+i", str(folder)],
                                                 capture_output=True).returncode == 0:
        return lambda: subprocess.run(["chattr", "-i", str(folder)], check=True)
    return None


@pytest.mark.parametrize("filled", [False, True])
def test_a_read_only_folder_is_said_once_and_bypassed(tmp_path, capsys, filled):
    folder = tmp_path / "ro"
    folder.mkdir()
    if filled:
        _filled(folder)
    undo = _read_only(folder)
    if undo is None:
        pytest.skip("cannot make a folder read-only here (root without chattr)")
    try:
        store = cache.Store(str(folder))
        compute, calls = counter([1, 2])
        assert [get(store, "fit", ("new", i), compute) for i in range(3)] == [[1, 2]] * 3
    finally:
        undo()
    err = capsys.readouterr().err
    assert err.count("brdfx: warning: result cache") == 1 and "Traceback" not in err
    assert calls == [1, 1, 1]


def test_the_cache_folder_follows_the_environment(monkeypatch):
    monkeypatch.setenv("BRDFX_CACHE_DIR", "/x/brdfx")
    assert cache.directory() == "/x/brdfx"
    monkeypatch.delenv("BRDFX_CACHE_DIR")
    monkeypatch.setenv("XDG_CACHE_HOME", "/x/xdg")
    assert cache.directory() == "/x/xdg/brdfexplorer_export"
    monkeypatch.delenv("XDG_CACHE_HOME")
    monkeypatch.setenv("HOME", "/x/home")
    assert cache.directory() == "/x/home/.cache/brdfexplorer_export"


def brdfx(*args, env=None):
    return subprocess.run([sys.executable, "-m", "brdfexplorer_export", *args],
                          capture_output=True, text=True,
                          env={**os.environ, "PYTHONPATH": ROOT, **(env or {})})


def test_cache_info_and_clear(tmp_path):
    env = {"BRDFX_CACHE_DIR": str(tmp_path)}
    store = cache.Store(str(tmp_path))
    store.put("fit", ("a",), 1.0)
    store.put("isa", ("b",), 2.0)
    r = brdfx("cache", "info", "--json", env=env)
    assert r.returncode == 0, r.stderr
    info = json.loads(r.stdout)
    assert info["entries"] == 2 and info["kinds"] == {"fit": 1, "isa": 1}
    assert info["path"] == str(tmp_path / cache.FILE) and info["bytes"] > 0
    r = brdfx("cache", "clear", env=env)
    assert r.returncode == 0 and "2 entries removed" in r.stdout
    assert "entries: 0" in brdfx("cache", "info", env=env).stdout


def test_cache_info_on_a_damaged_cache_is_one_line_and_clear_removes_it(tmp_path):
    path = _filled(tmp_path)        # brdfx's own file, its header intact, the rest cut
    with open(path, "r+b") as f:
        f.truncate(4096)
        f.seek(200)
        f.write(b"garbage" * 500)
    r = brdfx("cache", "info", env={"BRDFX_CACHE_DIR": str(tmp_path)})
    assert r.returncode == 2 and r.stderr.count("\n") == 1, r.stderr
    assert r.stderr.startswith("brdfx: error: ") and "cache clear" in r.stderr
    r = brdfx("cache", "clear", env={"BRDFX_CACHE_DIR": str(tmp_path)})
    assert r.returncode == 0 and "damaged" in r.stdout, r.stderr
    assert not (tmp_path / cache.FILE).exists()


def test_no_cache_writes_no_cache(tmp_path):
    # Beaudoin and Guardado's coefficients are fitted (lobes/fitted.py): a cache entry
    env = {"BRDFX_CACHE_DIR": str(tmp_path / "c")}
    args = ("export", "--method", "beaudoin_guardado", "--n-range", "1", "40")
    r = brdfx(*args, "-o", str(tmp_path / "out"), "--no-cache", env=env)
    assert r.returncode == 0, r.stderr
    assert not (tmp_path / "c").exists()
    r = brdfx(*args, "-o", str(tmp_path / "out2"), env=env)
    assert r.returncode == 0, r.stderr
    assert cache.Store(str(tmp_path / "c")).info()["kinds"].get("fit-table") == 1
    assert sorted(os.listdir(tmp_path / "out")) == sorted(os.listdir(tmp_path / "out2"))


def test_lobe_timings_are_reused_only_when_asked(tmp_path, monkeypatch, gl_context):
    """bench/timing.time_lobes: the same run shares a timing; a later run times
    afresh unless --reuse-timings, and then returns the very same Timing."""
    from brdfexplorer_export.bench import timing
    from brdfexplorer_export.analysis.variants import Variant
    calls = []
    real = timing._time_lobes
    monkeypatch.setattr(timing, "_time_lobes", lambda *a: calls.append(1) or real(*a))
    vs = [Variant("schlick")]
    kw = dict(repeats=1, target_ms=0.5, groups=4, inner=1)
    monkeypatch.setattr(cache, "_STORE", cache.Store(str(tmp_path)))
    first, _ = timing.time_lobes(gl_context, vs, **kw)
    timing.time_lobes(gl_context, vs, **kw)
    assert len(calls) == 1                        # shared within the run
    monkeypatch.setattr(cache, "_STORE", cache.Store(str(tmp_path)))
    third, _ = timing.time_lobes(gl_context, vs, **kw)
    assert len(calls) == 2                        # a new run times again
    monkeypatch.setattr(cache, "_STORE", cache.Store(str(tmp_path), reuse_timings=True))
    again, _ = timing.time_lobes(gl_context, vs, **kw)
    assert len(calls) == 2 and again == third and set(first) == set(third)
