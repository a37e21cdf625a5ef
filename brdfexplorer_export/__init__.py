"""brdfexplorer_export: fast specular lobes for Disney's BRDF Explorer, exported and checked.

Public API:
    cubic_coefficients(n) -> (a, b, c, d)     the paper's cubic, float64, vectorised
    rational_coefficients(n) -> (a, b)        the paper's tail c / (a - b c)
    load(path) / loads(text)                  read an analytic .brdf and evaluate its GLSL
    BrdfxError                                every user-caused error (file, line, column)
"""
from .errors import BrdfxError
from .version import __version__


def __getattr__(name):
    # The coefficients load NumPy on first use, so that `brdfx` starts (and answers
    # Ctrl-C with one line) before any heavy import.
    if name in ("cubic_coefficients", "rational_coefficients"):
        from .lobes import closed_forms
        return getattr(closed_forms, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def load(path):
    """Read an analytic .brdf file into an evaluable BRDF (see glsl.program)."""
    from .glsl.program import load as _load
    return _load(path)


def loads(text, path=None):
    """Like load(), from the text of a .brdf file."""
    from .glsl.program import loads as _loads
    return _loads(text, path)


__all__ = ["__version__", "BrdfxError", "cubic_coefficients", "rational_coefficients",
           "load", "loads"]
