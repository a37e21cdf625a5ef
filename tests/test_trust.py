"""Trust: nothing runs that brdfx did not build, the cache never answers wrongly nor
touches a file that is not its own, hostile input gets one line and exit 2.

Each test reproduces a case that once failed (a planted shared object ran inside
`check --portability`, an out-of-range index crashed it, ACO_DEBUG's counts were
served to a plain run, `cache info` dropped a user's table, ...) and checks it now
holds."""
import json
import os
import shutil
import sqlite3
import stat
import subprocess
import sys

import numpy as np
import pytest

from brdfexplorer_export import cache
from brdfexplorer_export.backends import host

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BLINN = os.path.join(ROOT, "brdfs", "blinn_phong.brdf")


def brdfx(*args, env=None, **kw):
    return subprocess.run([sys.executable, "-m", "brdfexplorer_export", *args],
                          capture_output=True, text=True,
                          env={**os.environ, "PYTHONPATH": ROOT, **(env or {})}, **kw)


def one_line_error(r, *words):
    assert r.returncode == 2, (r.returncode, r.stdout, r.stderr)
    assert r.stderr.startswith("brdfx: error: ") and r.stderr.count("\n") == 1, r.stderr
    assert "Traceback" not in r.stderr
    for w in words:
        assert w in r.stderr, r.stderr


def brdf_file(tmp_path, name, body, params="float n 1 200 100\n"):
    path = tmp_path / name
    path.write_text(f"analytic\n::begin parameters\n{params}::end parameters\n"
                    f"::begin shader\n{body}::end shader\n")
    return str(path)


def need_cxx():
    if host.compiler() is None:
        pytest.skip("no C++ compiler (clang++ or g++)")


# ------------------------------------------------------------- 1. planted code
PLANT = r"""
#include <cstdio>
__attribute__((constructor)) static void planted() {
    FILE *f = std::fopen("%s", "w");
    if (f) { std::fputs("ran", f); std::fclose(f); }
}
extern "C" void brdfx_eval(int count, const float *, const float *, float *out) {
    for (int i = 0; i < 3 * count; ++i) out[i] = 0.0f;
}
"""


def planted_object(tmp_path, path):
    """A shared object whose constructor writes tmp_path/ran (it must never run)."""
    src = tmp_path / "plant.cpp"
    src.write_text(PLANT % (tmp_path / "ran"))
    subprocess.run([host.compiler(), "-shared", "-fPIC", "-o", str(path), str(src)],
                   check=True)


@pytest.mark.parametrize("how", ["mode 777", "another owner", "a symbolic link"])
def test_a_folder_another_user_controls_is_refused_and_nothing_planted_runs(tmp_path, how):
    need_cxx()
    folder = tmp_path / "cache"
    hostdir = folder / "host"
    folder.mkdir()
    if how == "a symbolic link":
        (tmp_path / "elsewhere").mkdir(mode=0o700)
        hostdir.symlink_to(tmp_path / "elsewhere")
    else:
        hostdir.mkdir()
        os.chmod(hostdir, 0o777 if how == "mode 777" else 0o700)
    if how == "another owner":
        if os.geteuid() != 0:
            pytest.skip("making a folder of another owner needs root")
        os.chown(hostdir, 54321, 54321)
    # a planted object under every name the attacker could guess
    for name in ("x.so", "0" * 32 + ".so"):
        planted_object(tmp_path, hostdir / name)
    r = brdfx("check", BLINN, "--portability", "--quick", "--skip-backend", "browser",
              "--skip-backend", "gl", env={"BRDFX_CACHE_DIR": str(folder)})
    assert not (tmp_path / "ran").exists()
    assert r.returncode == 1, r.stderr            # a backend failed: no verdict of "portable"
    row = next(ln for ln in r.stdout.splitlines() if "CUDA as host C++" in ln)
    assert "FAILED" in row and "refusing to build or load compiled code" in row, row
    assert r.stdout.strip().splitlines()[-1].startswith("not judged portable")


def test_an_object_brdfx_did_not_write_is_rebuilt_not_loaded(tmp_path, monkeypatch):
    """The private folder is right, but the object at the predictable path is not the
    one brdfx built (its SHA-256 differs from the recorded one): built again."""
    need_cxx()
    monkeypatch.setenv("BRDFX_CACHE_DIR", str(tmp_path / "cache"))
    monkeypatch.setattr(cache, "_STORE", cache.Store(str(tmp_path / "cache")))
    from brdfexplorer_export.glsl import emit, program
    brdf = program.load(BLINN)
    source = emit.translate(brdf, "cuda", host=True)
    lib = host.build([source])
    planted_object(tmp_path, lib.path)             # replaced under the same name
    again = host.build([source])
    assert again.path == lib.path and again.digest == lib.digest
    L = np.array([[0.0, 0.6, 0.8]])
    out = host.call(again, "brdfx_eval", host.directions(L, L),
                    host.parameter_values(brdf.parameters))
    assert not (tmp_path / "ran").exists()
    assert np.allclose(out, brdf.evaluate(L, L), rtol=1e-6)
    # and a swap after the check is caught by the child itself, before it loads
    planted_object(tmp_path, lib.path)
    with pytest.raises(host.Crashed, match="changed after it was built"):
        host.call(again, "brdfx_eval", host.directions(L, L),
                  host.parameter_values(brdf.parameters))
    assert not (tmp_path / "ran").exists()


def test_the_private_folder_is_made_0700(tmp_path, monkeypatch):
    monkeypatch.setenv("BRDFX_CACHE_DIR", str(tmp_path / "c"))
    folder = host.private_folder()
    st = os.lstat(folder)
    assert stat.S_IMODE(st.st_mode) == 0o700 and st.st_uid == os.getuid()


# ------------------------------------------------------------- 2. crashes in C++
OOB = ("vec3 BRDF(vec3 L, vec3 V, vec3 N, vec3 X, vec3 Y)\n{\n    float a[4];\n"
       "    a[0] = 1.0; a[1] = 2.0; a[2] = 3.0; a[3] = 4.0;\n    int i = int(n);\n"
       "    a[i] = 5.0;\n    return vec3(a[0] + a[3] * L.z + a[i]);\n}\n")


def test_an_out_of_range_index_is_reported_at_its_place_not_a_crash(tmp_path):
    need_cxx()
    path = brdf_file(tmp_path, "oob.brdf", OOB)
    r = brdfx("check", path, "--portability", "--quick", "--json",
              "--skip-backend", "browser")
    assert r.returncode == 0, r.stderr
    report = json.loads(r.stdout)
    where = {f["where"].rsplit("/", 1)[-1]: f["operation"] for f in report["findings"]}
    assert where.get("oob.brdf:11:5") == "index", where        # the write a[i] = 5.0
    rows = {b["backend"]: b for b in report["backends"]}
    assert "failed" not in rows["CUDA as host C++"], rows["CUDA as host C++"]
    # the host build reads the nearest element and drops the write, as the evaluator
    assert rows["CUDA as host C++"]["disagree_in_undefined"] == 0
    assert report["verdict"].startswith("undefined at")


def test_a_crash_of_compiled_code_is_an_error_naming_the_signal(tmp_path, monkeypatch):
    need_cxx()
    monkeypatch.setenv("BRDFX_CACHE_DIR", str(tmp_path / "c"))
    monkeypatch.setattr(cache, "_STORE", cache.Store(str(tmp_path / "c")))
    lib = host.build(['extern "C" void brdfx_eval(int, const float *, const float *, '
                      'float *) { *(volatile int *)0 = 1; }\n'])
    with pytest.raises(host.Crashed, match="crashed: SIGSEGV"):
        host.call(lib, "brdfx_eval", np.zeros((4, 15)), [1.0])
    # and brdfx goes on: the same process builds and runs another object
    ok = host.build(['extern "C" void brdfx_eval(int c, const float *, const float *p, '
                     'float *o) { for (int i = 0; i < 3 * c; ++i) o[i] = p[0]; }\n'])
    assert (host.call(ok, "brdfx_eval", np.zeros((2, 15)), [2.5]) == 2.5).all()


# ------------------------------------------------------------- 3. cache keys
def need_amd():
    from brdfexplorer_export.backends.isa import amd
    why = amd.missing()
    if why:
        if os.environ.get("BRDFX_REQUIRE_ISA", "") not in ("", "0"):
            pytest.fail(why)
        pytest.skip(why)


def test_the_compilers_environment_is_part_of_the_key(tmp_path):
    need_amd()
    env = {"BRDFX_CACHE_DIR": str(tmp_path)}

    def counts(**more):
        r = brdfx("isa", BLINN, "--target", "gfx1100", "--json", env={**env, **more})
        assert r.returncode == 0, r.stderr
        report = json.loads(r.stdout)
        return report["files"][0]["counts"]["total"], report["compiler"]
    plain, said = counts()
    noopt, said_noopt = counts(ACO_DEBUG="noopt")
    assert "ACO_DEBUG=noopt" in said_noopt and "ACO_DEBUG" not in said
    assert noopt > plain            # ACO unoptimised: more instructions
    assert counts()[0] == plain     # a plain run after it is not served noopt's counts
    assert counts(ACO_DEBUG="noopt")[0] == noopt


def test_the_driver_files_identity_is_part_of_the_key(tmp_path, monkeypatch):
    need_amd()
    from brdfexplorer_export.backends.isa import amd
    with open(amd.ICD) as f:
        icd = json.load(f)
    driver = tmp_path / "libvulkan_other.so"
    shutil.copyfile(icd["ICD"]["library_path"], driver)
    with open(driver, "ab") as f:
        f.write(b"\0")                       # another build of the same version
    icd["ICD"]["library_path"] = str(driver)
    other = tmp_path / "other_icd.json"
    other.write_text(json.dumps(icd))
    before = amd.compiler_identity()
    monkeypatch.setenv("BRDFX_RADV_ICD", str(other))
    assert amd.compiler_identity() != before
    assert amd.compiler_version().split(" (null")[0] in amd.compiler_identity()


# ------------------------------------------------------------- 4. other files kept
def user_table(path, rows=1000):
    db = sqlite3.connect(path)
    db.execute("CREATE TABLE results (key TEXT PRIMARY KEY, kind TEXT NOT NULL, "
               "value TEXT NOT NULL)")
    db.executemany("INSERT INTO results VALUES (?, ?, ?)",
                   [(f"k{i}", "mine", str(i)) for i in range(rows)])
    db.commit()
    db.close()


def digest(path):
    with open(path, "rb") as f:
        return f.read()


def test_a_users_database_is_never_opened_changed_or_removed(tmp_path):
    path = tmp_path / cache.FILE
    user_table(path)
    before = digest(path)
    env = {"BRDFX_CACHE_DIR": str(tmp_path)}
    one_line_error(brdfx("cache", "info", env=env), "not a brdfx cache", "left alone")
    one_line_error(brdfx("cache", "clear", env=env), "not a brdfx cache")
    r = brdfx("coefficients", "25", env=env)          # a command that reads the cache
    assert r.returncode == 0
    s = cache.Store(str(tmp_path))
    assert s.get("fit", ("a",)) is None
    s.put("fit", ("a",), 1.0)
    assert s.broken and "not a brdfx cache" in s.broken
    assert digest(path) == before and not os.path.exists(str(path) + "-wal")
    db = sqlite3.connect(path)
    assert db.execute("SELECT count(*) FROM results").fetchone()[0] == 1000
    db.close()


def test_a_text_file_in_the_caches_place_is_kept(tmp_path):
    path = tmp_path / cache.FILE
    path.write_text("my notes\n" * 100)
    env = {"BRDFX_CACHE_DIR": str(tmp_path)}
    one_line_error(brdfx("cache", "clear", env=env), "not a brdfx cache", "left alone")
    assert path.read_text() == "my notes\n" * 100


def test_a_read_only_cache_is_said_as_such_and_kept(tmp_path):
    store = cache.Store(str(tmp_path))
    store.put("fit", ("a",), 1.0)
    store._close()
    path = tmp_path / cache.FILE
    os.chmod(path, 0o444)
    env = {"BRDFX_CACHE_DIR": str(tmp_path)}
    r = brdfx("cache", "clear", env=env)
    one_line_error(r, "read-only")
    assert "`brdfx cache clear`" not in r.stderr   # not a remedy that then fails
    os.chmod(path, 0o644)
    assert cache.Store(str(tmp_path)).get("fit", ("a",)) == 1.0


def test_an_earlier_schema_of_brdfxs_own_file_is_started_afresh_by_clear(tmp_path):
    store = cache.Store(str(tmp_path))
    store.put("fit", ("a",), 1.0)
    store._connect().execute("PRAGMA user_version=0")
    store._close()
    env = {"BRDFX_CACHE_DIR": str(tmp_path)}
    r = brdfx("cache", "clear", env=env)
    assert r.returncode == 0, r.stderr
    s = cache.Store(str(tmp_path))
    s.put("fit", ("b",), 2.0)
    assert cache.Store(str(tmp_path)).get("fit", ("b",)) == 2.0 and not s.broken


def test_a_file_in_the_folders_place_is_one_sentence(tmp_path):
    f = tmp_path / "notafolder"
    f.write_text("x")
    env = {"BRDFX_CACHE_DIR": str(f)}
    one_line_error(brdfx("cache", "info", env=env), "is a file, not a folder")
    r = brdfx("coefficients", "25", "--json", env=env)
    assert r.returncode == 0 and f.read_text() == "x"


def test_a_forked_child_leaves_the_warning_to_its_parent(tmp_path, capfd):
    from brdfexplorer_export import parallel
    (tmp_path / cache.FILE).write_text("not a cache")
    old = cache._STORE
    cache._STORE = cache.Store(str(tmp_path))
    try:
        def child(i):
            cache.store().put("fit", ("x", i), float(i))
            return i
        assert parallel.forked_map(child, range(3)) == [0, 1, 2]
        cache.store().put("fit", ("y",), 1.0)      # the parent meets it too: said once
    finally:
        cache._STORE = old
    assert capfd.readouterr().err.count("warning: result cache") == 1


# ------------------------------------------------------------- 5. hostile input
def test_comments_are_not_tokens(tmp_path):
    body = ("// a comment\n" * 400001
            + "vec3 BRDF(vec3 L, vec3 V, vec3 N, vec3 X, vec3 Y) { return vec3(L.z); }\n")
    path = brdf_file(tmp_path, "comments.brdf", body)
    r = brdfx("eval", path, "--json")
    assert r.returncode == 0, r.stderr[-500:]


def test_an_endless_input_is_refused_at_the_limit():
    r = brdfx("eval", "/dev/zero", timeout=120)
    one_line_error(r, "/dev/zero", "MiB")


def test_a_huge_file_is_refused_before_it_is_read(tmp_path):
    path = tmp_path / "huge.brdf"
    with open(path, "wb") as f:
        f.truncate(64 << 20)                       # sparse: no 64 MiB written
    one_line_error(brdfx("eval", str(path)), "MiB")


@pytest.mark.parametrize("args, words", [
    (("select", "--n-range", "1", "1e308", "--target", "opcount"), ["--n-range", "[1, "]),
    (("fit", "--n", "1e30", "--target", "opcount"), ["--n", "outside"]),
    (("export", "--method", "paper_combined", "--coefficients", "literal", "--n", "1e300"),
     ["--n", "outside"]),
    (("coefficients", "nan"), ["not a finite number"]),
    (("coefficients", "0.5"), ["outside [1, "]),
    (("sphere", BLINN, "--size", "1e9"), ["--size", "outside"]),
    (("sphere", BLINN, "--gamma", "0"), ["--gamma", "outside"]),
    (("sphere", BLINN, "--exposure", "1e300"), ["--exposure", "outside"]),
    (("check", BLINN, "--seed", "-1"), ["--seed", "outside"]),
    (("eval", BLINN, "--param", "n=1e39"), ["float32"]),
    (("eval", BLINN, "--samples", "hemisphere:1e7"), ["more than", "--max-samples"]),
    (("eval", BLINN, "--theta-in", "1e9"), ["--theta-in", "outside"]),
    (("demo", "-o", ""), ["empty"]),
])
def test_a_number_outside_its_range_is_one_line(args, words, tmp_path):
    r = brdfx(*args, cwd=str(tmp_path))
    one_line_error(r, *words)
    assert "array(" not in r.stderr


def test_every_numeric_option_states_its_range_in_help():
    """argparse types made by common.number carry their range, and --help says it."""
    from brdfexplorer_export.cli import build_parser
    parser = build_parser(full=True)
    missing = []
    for name, sub in parser._subparsers._group_actions[0].choices.items():
        for action in sub._actions:
            kind = getattr(action.type, "__name__", "")
            if kind == "number" and action.type.range not in (action.help or ""):
                missing.append(f"{name} {action.option_strings or action.dest}")
            if action.type in (int, float):
                missing.append(f"{name} {action.option_strings}: a bare {action.type}")
    assert not missing, missing


def test_a_parameter_line_beyond_float32_is_refused(tmp_path):
    path = brdf_file(tmp_path, "big.brdf",
                     "vec3 BRDF(vec3 L, vec3 V, vec3 N, vec3 X, vec3 Y) { return vec3(n); }\n",
                     params="float n 1 1e39 100\n")
    one_line_error(brdfx("eval", path), "big.brdf:3:", "float32")


@pytest.mark.parametrize("args", [("coefficients", "25"), ("--help",),
                                  ("translate", BLINN, "--to", "cuda")])
def test_a_full_standard_output_fails_with_one_line(args):
    with open("/dev/full", "w") as full:
        r = subprocess.run([sys.executable, "-m", "brdfexplorer_export", *args],
                           stdout=full, stderr=subprocess.PIPE, text=True,
                           env={**os.environ, "PYTHONPATH": ROOT})
    assert r.returncode == 2 and "No space left on device" in r.stderr, r.stderr
    assert r.stderr.count("\n") == 1 and "Traceback" not in r.stderr


def test_a_closed_standard_output_fails_with_one_line():
    r = subprocess.run(f"{sys.executable} -m brdfexplorer_export translate {BLINN} "
                       "--to cuda >&-", shell=True, stderr=subprocess.PIPE, text=True,
                       env={**os.environ, "PYTHONPATH": ROOT})
    assert r.returncode == 2 and "standard output" in r.stderr, r.stderr
    assert r.stderr.count("\n") == 1 and "Traceback" not in r.stderr


# ------------------------------------------------------------- 6. translations
MACROS = """float M_PI = 3.0;
float M_E = 2.0;
float MAXFLOAT = 1.0;
float FP_INT_UPWARD = 1.0;
float M_SQRT2(float a) { return a * 1.5; }
vec3 BRDF(vec3 L, vec3 V, vec3 N, vec3 X, vec3 Y)
{
    float errno = 1.0;
    float NAN_ = M_PI + M_E + MAXFLOAT + FP_INT_UPWARD + M_SQRT2(errno);
    return vec3(NAN_ * L.z);
}
"""


def test_names_that_headers_define_as_macros_translate(tmp_path):
    need_cxx()
    path = brdf_file(tmp_path, "macros.brdf", MACROS)
    r = brdfx("check", path, "--portability", "--quick", "--json",
              "--skip-backend", "browser", "--skip-backend", "gl")
    assert r.returncode == 0, r.stderr
    report = json.loads(r.stdout)
    row = next(b for b in report["backends"] if b["backend"] == "CUDA as host C++")
    assert "failed" not in row and row["max_error_outside_undefined"] < 1e-6, row
    assert report["portable"] and report["verdict"] == "portable"


def test_a_compile_error_is_a_failed_backend_in_one_line(tmp_path):
    fake = tmp_path / "fake++"
    fake.write_text("#!/bin/sh\n" + "echo 'x.cpp:1:1: error: " + "y" * 3000 + "' >&2\n"
                    "exit 1\n")
    fake.chmod(0o755)
    r = brdfx("check", BLINN, "--portability", "--quick", "--skip-backend", "browser",
              "--skip-backend", "gl", env={"BRDFX_CXX": str(fake)})
    assert r.returncode == 1, r.stderr
    row = next(ln for ln in r.stdout.splitlines() if "CUDA as host C++" in ln)
    assert "FAILED: does not build" in row and len(row) < 220, row
    assert "portable" not in r.stdout.splitlines()[-1].replace("not judged portable", "")


def test_a_file_name_with_a_newline_stays_in_its_comment(tmp_path):
    name = tmp_path / "x\nint injected_by_filename = 1;\n.brdf"
    shutil.copyfile(BLINN, name)
    r = brdfx("translate", str(name), "--to", "cuda", "--host")
    assert r.returncode == 0, r.stderr
    assert not any(ln.startswith("int injected_by_filename") for ln in r.stdout.splitlines())
    assert r.stdout.splitlines()[0].startswith("// ")
    assert "injected_by_filename" in r.stdout.splitlines()[0]
    r = brdfx("eval", str(tmp_path / "no\nsuch.brdf"))
    one_line_error(r, "no\\nsuch.brdf")


# ------------------------------------------------------------- 7. GL's loops
@pytest.mark.parametrize("body", [
    "    float s = 0.0;\n    while (true) { s += 1.0; }\n    return vec3(s);\n",
    "    float s = 0.0;\n    int k = int(n) * 10000000;\n"
    "    for (int i = 0; i < k; i++) { s += 1.0; }\n    return vec3(s);\n",
])
def test_gl_refuses_a_loop_the_evaluator_refuses(tmp_path, body, gl_context):
    path = brdf_file(tmp_path, "loop.brdf",
                     "vec3 BRDF(vec3 L, vec3 V, vec3 N, vec3 X, vec3 Y)\n{\n" + body + "}\n")
    for backend in ("numpy", "gl"):
        one_line_error(brdfx("eval", path, "--backend", backend), "loop.brdf:", "loop")


def test_gl_still_runs_a_loop_bounded_by_a_slider(tmp_path, gl_context):
    body = ("    float s = 0.0;\n    for (int i = 0; i < int(n); i++) { s += L.z; }\n"
            "    return vec3(s);\n")
    path = brdf_file(tmp_path, "slider.brdf",
                     "vec3 BRDF(vec3 L, vec3 V, vec3 N, vec3 X, vec3 Y)\n{\n" + body + "}\n",
                     params="float n 1 20 7\n")
    out = {}
    for backend in ("numpy", "gl"):
        r = brdfx("eval", path, "--backend", backend, "--json")
        assert r.returncode == 0, r.stderr
        out[backend] = json.loads(r.stdout)
    assert out["numpy"]["rows"] == out["gl"]["rows"]


SHARED_LOCK_PROBE = """
import fcntl, os, struct, sys
fd = os.open(sys.argv[1], os.O_RDWR)
# SQLite's shared-lock byte range of the database file (os_unix.c: SHARED_FIRST)
lock = struct.pack("hhqqi", fcntl.F_WRLCK, 0, 0x40000002, 510, 0)
try:
    fcntl.fcntl(fd, fcntl.F_SETLK, lock)
except OSError:
    sys.exit(3)            # another process holds a shared lock: its connection is live
sys.exit(0)
"""


def test_looking_at_the_cache_keeps_this_processs_locks(tmp_path):
    """A second store (every in-process command run makes one) checks the file it
    opens through SQLite, never with a descriptor of its own: closing that would drop
    the live connection's POSIX locks on the file, the last other process to close
    would then believe itself alone and checkpoint and remove the write-ahead log
    under it, and the file would be corrupt (a CI run once found rows under another
    kind's keys)."""
    first = cache.Store(str(tmp_path))
    first.put("fit", ("a",), 1.0)
    assert first.get("fit", ("a",)) == 1.0
    probe = [sys.executable, "-c", SHARED_LOCK_PROBE, first.path]
    assert subprocess.run(probe).returncode == 3       # the connection holds its lock
    second = cache.Store(str(tmp_path))
    assert second.get("fit", ("a",)) == 1.0
    cache._ours(second.path)
    cache._state(second.folder, second.path)
    second._close()
    assert subprocess.run(probe).returncode == 3, "this process's lock was dropped"
    first._close()
    assert subprocess.run(probe).returncode == 0       # released when done


def test_the_child_loads_only_from_a_private_folder_even_with_the_right_digest(tmp_path):
    """host_run.py checks the folder itself: an object whose SHA-256 is right but
    whose folder others can write is not loaded (its constructor never runs)."""
    need_cxx()
    folder = tmp_path / "open"
    folder.mkdir()
    os.chmod(folder, 0o777)
    planted_object(tmp_path, folder / "x.so")
    digest = host._sha256(str(folder / "x.so"))
    r = subprocess.run([sys.executable, "-I", "-S",
                        os.path.join(ROOT, "brdfexplorer_export", "backends", "host_run.py"),
                        str(folder / "x.so"), digest, "brdfx_eval", "1", "1"],
                       input=b"\0" * 64, capture_output=True)
    assert r.returncode == 3 and b"not loaded" in r.stderr, r.stderr
    assert not (tmp_path / "ran").exists()
    os.chmod(folder, 0o700)              # the same object, its folder now private
    r = subprocess.run(r.args, input=b"\0" * 64, capture_output=True)
    assert r.returncode == 0 and len(r.stdout) == 12 and (tmp_path / "ran").exists()
