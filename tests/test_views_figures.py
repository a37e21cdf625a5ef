"""`brdfx figures`: the paper's figures regenerated, each with its caption numbers."""
import re


from brdfexplorer_export import outputs
from brdfexplorer_export.views import figures
from brdfexplorer_export.cli import main
from viewhelpers import BRDFS




def test_figures(tmp_path, capsys, backend):
    out = tmp_path / "figs"
    rc = main(["figures", "-o", str(out), "--backend", backend, "--brdfs", str(BRDFS)])
    lines = capsys.readouterr().out.strip().splitlines()
    assert rc == 0 and len(lines) == len(figures.NAMES) == 7
    for k, (line, name) in enumerate(zip(lines, figures.NAMES)):
        path = out / f"{name}.png"
        assert path.exists() and outputs.written_by_brdfx(path)
        assert line.startswith(f"Figure {k + 2}") and re.search(r"\d\.\d", line)
    assert "0.554 %" in lines[0]                  # the cubic at n = 25
    assert "n = 256" in lines[1]
    assert "best approximation octave_power" in lines[5]   # figure 7 ranks the registry
    assert "lit sphere max pixel difference 0/255" in lines[6]
    # a foreign file in the folder is refused before anything is written
    foreign = out / "figure2_cubic_n25.png"
    foreign.write_bytes(b"user's")
    rc = main(["figures", "-o", str(out), "--backend", backend, "--brdfs", str(BRDFS)])
    assert rc == 2 and foreign.read_bytes() == b"user's"
    capsys.readouterr()


def test_a_figure_is_drawn_once_for_the_same_files_and_code(tmp_path, monkeypatch):
    """The second run writes the first's picture and caption from the result cache;
    a changed .brdf file draws afresh."""
    import shutil
    from brdfexplorer_export import cache
    from brdfexplorer_export.analysis import measure
    monkeypatch.setattr(cache, "_STORE", cache.Store(str(tmp_path / "cache")))
    src_dir = tmp_path / "brdfs"
    shutil.copytree(BRDFS, src_dir)
    from viewhelpers import Calls
    drawn = Calls(tmp_path / "drawn")
    real = figures.FIGURES[0]
    # the first figure alone (figures() draws as many as FIGURES has): the others
    # are drawn and kept alike, and drawing them too would only cost time
    monkeypatch.setattr(figures, "FIGURES", (lambda *a: drawn.add() or real(*a),))
    first = figures.figures(measure.source(str(src_dir)), str(tmp_path / "a"))
    picture = (tmp_path / "a" / f"{figures.NAMES[0]}.png").read_bytes()
    again = figures.figures(measure.source(str(src_dir)), str(tmp_path / "b"))
    assert len(drawn) == 1 and again[0].replace("/b/", "/a/") == first[0]
    assert (tmp_path / "b" / f"{figures.NAMES[0]}.png").read_bytes() == picture
    with open(src_dir / "paper_cubic.brdf", "a") as f:
        f.write("# another comment\n")
    figures.figures(measure.source(str(src_dir)), str(tmp_path / "c"))
    assert len(drawn) == 2
