"""The manual's screenshots of the page's nine views come from tools/page_screenshots.py:
this runs it (into a temporary folder) and checks that each view was captured, drawn,
and shown in docs/views-and-page.md from the file the script writes there."""
from __future__ import annotations

import re
import subprocess
import sys

import numpy as np

from test_view_driven import launch
from viewhelpers import ROOT

SCRIPT = ROOT / "tools" / "page_screenshots.py"
VIEWS = ["polar", "cartesian", "theta_h", "theta_d", "sphere", "lobe", "albedo", "slice",
         "object"]


def test_the_script_captures_every_view(tmp_path):
    pw, browser = launch()          # skips (or fails, BRDFX_REQUIRE_BROWSER=1) as they do
    browser.close()
    pw.stop()
    r = subprocess.run([sys.executable, str(SCRIPT), str(tmp_path)], capture_output=True,
                       text=True, timeout=900)
    assert r.returncode == 0, r.stderr[-2000:]
    import matplotlib.image
    for view in VIEWS:
        img = matplotlib.image.imread(tmp_path / f"page-{view}.png")[..., :3]
        assert img.shape[0] > 150 and img.shape[1] > 300, view
        # drawn: more than a caption on a blank panel
        assert (np.abs(img - img.reshape(-1, 3).mean(0)).max(-1) > 0.2).mean() > 0.01, view


def test_the_manual_shows_each_view_the_script_writes():
    text = (ROOT / "docs" / "views-and-page.md").read_text()
    shown = re.findall(r"!\[[^\]]*\]\((page-[a-z_]+\.png)\)", text)
    assert shown == [f"page-{v}.png" for v in VIEWS]
    for name in shown:
        assert (ROOT / "docs" / name).stat().st_size > 5000, name
    assert "tools/page_screenshots.py" in text
