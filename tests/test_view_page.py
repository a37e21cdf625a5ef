"""`brdfx view` without a browser: the page's structure, escaping and output policy."""
from __future__ import annotations

import base64
import hashlib
import json
import os
import re

import pytest

from brdfexplorer_export import outputs
from brdfexplorer_export.cli import main
from brdfexplorer_export.errors import BrdfxError
from brdfexplorer_export.views import web
from viewhelpers import BRDFS

ROOT = os.path.dirname(os.path.dirname(__file__))
BLINN = os.path.join(ROOT, "brdfs", "blinn_phong.brdf")
PHONG = os.path.join(ROOT, "brdfs", "phong.brdf")


def test_json_for_script_cannot_end_the_element():
    text = web.json_for_script({"a": "</script><!-- & \u2028"})
    assert "<" not in text and ">" not in text and "&" not in text
    assert text.isascii()
    assert json.loads(text) == {"a": "</script><!-- & \u2028"}


def test_page_is_self_contained_and_its_script_is_pinned(tmp_path):
    html = web.page_html([BLINN, PHONG])
    scripts = re.findall(r"<script>(.*?)</script>", html, re.S)
    assert len(scripts) == 1          # the data block has a type and is not run
    digest = base64.b64encode(hashlib.sha256(scripts[0].encode()).digest()).decode()
    csp = re.search(r'http-equiv="Content-Security-Policy" content="([^"]*)"', html)[1]
    assert "default-src 'none'" in csp and f"'sha256-{digest}'" in csp
    assert not re.search(r"(src|href)\s*=\s*[\"']?(https?:)?//", html)
    data = json.loads(re.search(r'id="brdfx-data">(.*?)</script>', html, re.S)[1])
    names = [f["name"] for f in data["files"]]
    assert names == ["blinn_phong.brdf", "phong.brdf"]
    f = data["files"][0]
    assert {p["name"] for p in f["params"]} >= {"n", "divide_by_NdotL", "specular_color"}
    assert f["shader"].startswith("#version 300 es\n")
    assert all(p["uniform"] in f["shader"] for p in f["params"])


def test_same_base_names_get_their_folder():
    assert web.display_names(["a/x.brdf", "b/x.brdf", "c/y.brdf"]) == \
        ["a/x.brdf", "b/x.brdf", "y.brdf"]
    with pytest.raises(BrdfxError):
        web.display_names(["a/x.brdf", "a/x.brdf"])


def test_cli_writes_and_keeps_a_users_file(tmp_path, capsys):
    out = tmp_path / "v.html"
    assert main(["view", BLINN, "--html", str(out)]) == 0
    assert outputs.written_by_brdfx(out)
    assert main(["view", BLINN, PHONG, "--html", str(out)]) == 0   # its own: replaced
    mine = tmp_path / "mine.html"
    mine.write_text("<p>my notes</p>")
    assert main(["view", BLINN, "--html", str(mine)]) == 2
    assert mine.read_text() == "<p>my notes</p>"
    assert main(["view", BLINN, "--html", str(mine), "--force"]) == 0
    assert main(["view", BLINN, "--html", str(tmp_path)]) == 2       # a folder
    bad = os.path.join(ROOT, "tests", "brdfs_bad", "syntax_error.brdf")
    assert main(["view", bad, "--html", str(tmp_path / "x.html")]) == 2
    assert not (tmp_path / "x.html").exists()
    err = capsys.readouterr().err
    assert "syntax_error.brdf:9:" in err and "not written by brdfx" in err


def test_output_is_dash_o_and_html_stays_an_alias(tmp_path, capsys):
    for flag in ("-o", "--output", "--html"):
        out = tmp_path / f"v{flag.strip('-')}.html"
        assert main(["view", BLINN, flag, str(out)]) == 0
        assert outputs.written_by_brdfx(out)
    capsys.readouterr()


def test_a_file_is_translated_once_for_its_text(tmp_path, monkeypatch):
    """The page's data of a file comes from the result cache for the same text (any
    path, any name); another text translates afresh."""
    from brdfexplorer_export import cache
    monkeypatch.setattr(cache, "_STORE", cache.Store(str(tmp_path / "cache")))
    calls = []
    real = web._translated
    monkeypatch.setattr(web, "_translated", lambda p: calls.append(p) or real(p))
    text = (BRDFS / "phong.brdf").read_text()
    (tmp_path / "a.brdf").write_text(text)
    (tmp_path / "b.brdf").write_text(text)
    a, b = web.file_data(tmp_path / "a.brdf", "a"), web.file_data(tmp_path / "b.brdf", "b")
    assert len(calls) == 1 and {**a, "name": "b"} == b
    (tmp_path / "b.brdf").write_text(text.replace("float n 1 256 100", "float n 1 256 50"))
    assert web.file_data(tmp_path / "b.brdf", "b")["params"] != a["params"]
    assert len(calls) == 2
