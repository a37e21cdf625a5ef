"""Shared fixtures: the GL context (skipped visibly without EGL, unless CI requires it)
and the evaluator backend of the views/checks/claims tests."""
import os

import pytest

from brdfexplorer_export.backends import gl


@pytest.fixture(scope="session")
def gl_context():
    try:
        return gl.context()
    except gl.GLUnavailable as exc:
        if os.environ.get("BRDFX_REQUIRE_GL", "") not in ("", "0"):   # CI: fail, not skip
            pytest.fail(f"BRDFX_REQUIRE_GL is set but no GL context: {exc}")
        pytest.skip(f"no EGL/OpenGL context on this machine: {exc}")


# Both evaluators run these tests: the NumPy one and Mesa's compiler (gl), which is
# skipped only as gl_context is. BRDFX_TEST_BACKEND=numpy|gl picks one.
_BACKENDS = [os.environ["BRDFX_TEST_BACKEND"]] if os.environ.get("BRDFX_TEST_BACKEND") \
    else ["numpy", "gl"]


@pytest.fixture(scope="module", params=_BACKENDS)
def backend(request):
    if request.param == "gl":
        request.getfixturevalue("gl_context")
    return request.param


@pytest.fixture(scope="session", autouse=True)
def result_cache(tmp_path_factory):
    """Every test run has its own result cache (the commands' subprocesses too), so no
    test reads or fills the user's; pytest-xdist's workers share it (SQLite, WAL), so
    what one compiled or fitted the other reads back."""
    from brdfexplorer_export import cache
    root = tmp_path_factory.getbasetemp()
    if os.environ.get("PYTEST_XDIST_WORKER"):     # each worker's folder is popen-gwN
        root = root.parent
    folder = str(root / "brdfx-cache")
    os.makedirs(folder, exist_ok=True)
    old = os.environ.get("BRDFX_CACHE_DIR")
    os.environ["BRDFX_CACHE_DIR"] = folder
    cache.configure()
    yield folder
    if old is None:
        del os.environ["BRDFX_CACHE_DIR"]
    else:
        os.environ["BRDFX_CACHE_DIR"] = old
    cache.configure()


# The longest tests start first (the demo, then every brdfs/ file through RADV, the
# browser page): pytest-xdist hands whole files to its workers in this order (--dist
# loadfile), so the workers end together. A file's tests stay together, in order,
# with the demo moved to the front of its file.
SLOW_FILES = ("test_export.py", "test_isa.py", "test_view_browser.py")
SLOW_FIRST = "test_demo_writes_what_it_promises_and_its_summary_is_the_json"


def pytest_collection_modifyitems(items):
    def rank(item):
        name = item.path.name
        return (SLOW_FILES.index(name) if name in SLOW_FILES else len(SLOW_FILES),
                item.name != SLOW_FIRST)
    items.sort(key=rank)     # stable: otherwise the order within a file is kept
