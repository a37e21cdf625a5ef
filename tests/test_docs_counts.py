"""Counts the manual quotes cannot go stale: docs/gpu-cost.md's whole-file and lobe
instruction table is what the compilers give now (tools/docs_counts.py makes it)."""
import os
import sys

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "tools"))
import docs_counts  # noqa: E402


def test_the_manuals_count_table_is_the_compilers_output():
    from brdfexplorer_export.bench import targets
    gpus, why = targets.available_gpus()
    if not {"gfx1100", "sm_90"} <= set(gpus):
        if os.environ.get("BRDFX_REQUIRE_ISA", "") not in ("", "0"):
            pytest.fail(why)
        pytest.skip(why)
    shown = docs_counts.current()
    assert shown, "docs/gpu-cost.md holds the counts table between its markers"
    assert shown == docs_counts.table(), "run: python tools/docs_counts.py --write"
