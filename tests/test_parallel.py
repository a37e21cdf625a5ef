"""Drawing side by side in forked processes (parallel.forked_map): input order, errors,
a child that dies, the result cache inside a child, and an interrupt that leaves
nothing behind."""
import os
import signal
import subprocess
import sys
import textwrap
import time

import pytest

from brdfexplorer_export import cache, parallel


@pytest.fixture
def two_jobs():
    parallel.set_jobs(2)
    yield
    parallel.set_jobs(None)


def _jobs_files(folder):
    return [f for f in os.listdir(folder) if f.startswith("brdfx-job-")]


def test_results_in_input_order_from_other_processes(two_jobs, tmp_path, monkeypatch):
    monkeypatch.setenv("TMPDIR", str(tmp_path))
    import tempfile
    monkeypatch.setattr(tempfile, "tempdir", None)
    got = parallel.forked_map(lambda x: (x * x, os.getpid()), range(7))
    assert [v for v, _ in got] == [x * x for x in range(7)]
    assert os.getpid() not in {p for _, p in got} and len({p for _, p in got}) == 7
    assert _jobs_files(tmp_path) == []


def test_the_first_items_error_is_raised_after_all_end(two_jobs, tmp_path):
    done = tmp_path / "done"

    def job(x):
        if x in (1, 3):
            raise ValueError(f"item {x}")
        with open(done, "a") as f:
            f.write(f"{x}\n")
        return x
    with pytest.raises(ValueError, match="item 1"):
        parallel.forked_map(job, range(5))
    assert sorted(done.read_text().split()) == ["0", "2", "4"]     # the others ran


def test_an_input_error_in_a_child_keeps_its_place(two_jobs):
    """A BrdfxError (file, line, column) comes back as the one line the CLI prints."""
    from brdfexplorer_export.errors import BrdfxError

    def job(x):
        if x:
            raise BrdfxError("cannot write: the folder is not writable", "out/f.png", 3, 7)
        return x
    with pytest.raises(BrdfxError) as got:
        parallel.forked_map(job, [0, 1])
    assert str(got.value) == "out/f.png:3:7: cannot write: the folder is not writable"


def test_a_child_that_dies_is_an_error_not_a_hang(two_jobs):
    with pytest.raises(RuntimeError, match="status 3"):
        parallel.forked_map(lambda x: os._exit(3) if x else x, [0, 1])


def test_a_child_uses_its_own_cache_connection(two_jobs, tmp_path, monkeypatch):
    """SQLite forbids using a connection across fork: the child opens its own; what it
    writes is in the file, and the parent's connection still works."""
    store = cache.Store(str(tmp_path / "c"))
    monkeypatch.setattr(cache, "_STORE", store)
    store.put("t", ("parent",), 1)
    before = store._db

    def job(x):
        s = cache.store()
        assert s._db is None                  # not the parent's
        s.put("t", ("child", x), x)
        return s.get("t", ("parent",))
    assert parallel.forked_map(job, [10, 11]) == [1, 1]
    assert store._db is before
    fresh = cache.Store(str(tmp_path / "c"))
    assert [fresh.get("t", ("child", x)) for x in (10, 11)] == [10, 11]
    store.put("t", ("after",), 2)
    assert cache.Store(str(tmp_path / "c")).get("t", ("after",)) == 2


@pytest.mark.parametrize("whom", ["group", "parent"])
def test_an_interrupt_stops_the_children_and_leaves_no_file(tmp_path, whom):
    """Ctrl-C at a terminal reaches the whole group; a SIGINT to the parent alone has
    it stop its children itself. Either way none is left running, no file is left."""
    script = textwrap.dedent("""
        import os, signal, sys, time
        from brdfexplorer_export import parallel
        # a test runner's worker may ignore SIGINT, and its children inherit that
        signal.signal(signal.SIGINT, signal.default_int_handler)
        parallel.set_jobs(2)
        def job(x):
            with open(os.path.join(sys.argv[1], f"pid-{os.getpid()}"), "w"):
                pass
            time.sleep(60)
        try:
            parallel.forked_map(job, range(4))
        except KeyboardInterrupt:
            print("interrupted", flush=True)
            sys.exit(130)
    """)
    env = {**os.environ, "TMPDIR": str(tmp_path)}
    p = subprocess.Popen([sys.executable, "-c", script, str(tmp_path)], env=env,
                         stdout=subprocess.PIPE, text=True, start_new_session=True)
    # no deadline: the jobs end by themselves (60 s sleeps), so a broken interrupt
    # fails on the exit status below rather than hanging, and load cannot break it
    while len([f for f in os.listdir(tmp_path) if f.startswith("pid-")]) < 2:
        assert p.poll() is None
        time.sleep(0.05)
    (os.killpg if whom == "group" else os.kill)(p.pid, signal.SIGINT)
    out, _ = p.communicate()
    assert p.returncode == 130 and out.strip() == "interrupted"
    for f in os.listdir(tmp_path):
        if f.startswith("pid-"):
            with pytest.raises(ProcessLookupError):
                os.kill(int(f[4:]), 0)
    assert _jobs_files(tmp_path) == []
