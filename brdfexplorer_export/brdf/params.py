"""Parameter settings: a value written as text, applied to several files at once.

A setting (name, text) applies to every file that has a parameter of that name (so
files that share parameter names, like the project's, are compared at the same
values); a name that no file has is an error. Values: a number for a float slider,
0/1/true/false/on/off/yes/no for a check box, `R,G,B` for a colour; non-finite numbers
are refused. BRDF Explorer's sliders clamp to their range; a value outside it is
evaluated as asked, with one `SettingWarning` naming the range (the CLI prints it).
"""
from __future__ import annotations

import math
import warnings

from ..errors import BrdfxError

_TRUE = {"1", "true", "on", "yes"}
_FALSE = {"0", "false", "off", "no"}


FLOAT32_MAX = 3.4028234663852886e38   # the largest finite float32


class SettingWarning(UserWarning):
    """A setting that is evaluated as given though BRDF Explorer would not show it."""


def convert(param, text: str, where: str | None = None):
    """The value of `text` for brdf.file.Parameter `param` (BrdfxError if unreadable)."""
    label = f"parameter {param.name} = {text!r}"
    if param.kind == "bool":
        low = text.lower()
        if low in _TRUE:
            return True
        if low in _FALSE:
            return False
        raise BrdfxError(f"{label}: {param.name} is a check box; use 0 or 1", where)
    parts = text.split(",") if param.kind == "color" else [text]
    if len(parts) != (3 if param.kind == "color" else 1):
        raise BrdfxError(f"{label}: {param.name} is a colour; use R,G,B", where)
    try:
        values = [float(p) for p in parts]
    except ValueError:
        raise BrdfxError(f"{label}: not a number", where) from None
    if not all(math.isfinite(v) for v in values):
        raise BrdfxError(f"{label}: not finite", where)
    if not all(abs(v) <= FLOAT32_MAX for v in values):   # a GPU would run inf
        raise BrdfxError(f"{label}: outside float32's range (|x| <= {FLOAT32_MAX:.6g})",
                         where)
    return tuple(values) if param.kind == "color" else values[0]


def settings_for(files, assignments) -> list[dict]:
    """For each BrdfFile, the dict of the (name, text) assignments that apply to it
    (converted). A float outside a slider's range is kept, with one SettingWarning."""
    out = [dict() for _ in files]
    warned = set()
    for name, text in assignments:
        used = False
        for bf, values in zip(files, out):
            for p in bf.parameters:
                if p.name == name:
                    values[name] = v = convert(p, text, bf.path)
                    used = True
                    if (p.kind == "float" and p.min is not None and p.max is not None
                            and not p.min <= v <= p.max and (name, p.min, p.max) not in warned):
                        warned.add((name, p.min, p.max))
                        warnings.warn(SettingWarning(
                            f"parameter {name} = {text} is outside the slider range "
                            f"{p.min:g} .. {p.max:g} of {bf.path or 'the file'} (BRDF "
                            f"Explorer clamps its slider there); evaluated as given"))
        if not used:
            raise BrdfxError(f"parameter {name} = {text!r}: no file has a parameter "
                             f"named {name!r}")
    return out


def describe(values: dict) -> str:
    def fmt(v):
        if isinstance(v, bool):
            return "1" if v else "0"
        if isinstance(v, tuple):
            return ",".join(f"{x:g}" for x in v)
        return f"{v:g}"
    return " ".join(f"{k}={fmt(v)}" for k, v in values.items())
