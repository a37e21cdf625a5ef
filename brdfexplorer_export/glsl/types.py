"""GLSL types of the evaluator and the shapes their values have at run time.

A value is a NumPy array shaped `array_dims + type_shape + (lanes,)`: lanes (one per
sample) come last so that a float `(n,)` broadcasts against a vec3 `(3, n)` exactly
like GLSL's scalar-vector operations, and a value that is the same for every lane
(a literal, a uniform) keeps `lanes == 1`. Matrices are column-major: `(columns, rows)`,
so `m[i]` is column i, as in GLSL.
"""
from __future__ import annotations

import re
from dataclasses import dataclass

import numpy as np



@dataclass(frozen=True)
class Type:
    base: str                 # "float", "int", "bool" or "void"
    shape: tuple = ()         # () scalar, (n,) vector, (cols, rows) matrix
    array: int | None = None  # length of a (one-dimensional) array type

    @property
    def is_scalar(self):
        return self.shape == () and self.array is None and self.base != "void"

    @property
    def is_vector(self):
        return len(self.shape) == 1 and self.array is None

    @property
    def is_matrix(self):
        return len(self.shape) == 2 and self.array is None

    @property
    def is_numeric(self):
        return self.base in ("float", "int") and self.array is None

    @property
    def components(self) -> int:
        n = 1
        for s in self.shape:
            n *= s
        return n

    def element(self) -> "Type":
        """The type of `x[i]`: array element, matrix column or vector component."""
        if self.array is not None:
            return Type(self.base, self.shape)
        if self.is_matrix:
            return Type(self.base, (self.shape[1],))
        return Type(self.base)

    def with_base(self, base: str) -> "Type":
        return Type(base, self.shape, self.array)

    def __str__(self):
        if self.base == "void":
            return "void"
        if not self.shape:
            name = self.base
        elif len(self.shape) == 1:
            name = {"float": "", "int": "i", "bool": "b"}[self.base] + f"vec{self.shape[0]}"
        else:
            c, r = self.shape
            name = f"mat{c}" if c == r else f"mat{c}x{r}"
        return name if self.array is None else f"{name}[{self.array}]"


VOID = Type("void")
FLOAT = Type("float")
INT = Type("int")
BOOL = Type("bool")

_TYPE_NAMES: dict[str, Type] = {"float": FLOAT, "int": INT, "bool": BOOL, "void": VOID}
for _n in (2, 3, 4):
    _TYPE_NAMES[f"vec{_n}"] = Type("float", (_n,))
    _TYPE_NAMES[f"ivec{_n}"] = Type("int", (_n,))
    _TYPE_NAMES[f"bvec{_n}"] = Type("bool", (_n,))
    _TYPE_NAMES[f"mat{_n}"] = Type("float", (_n, _n))
    for _r in (2, 3, 4):
        _TYPE_NAMES[f"mat{_n}x{_r}"] = Type("float", (_n, _r))

TYPE_NAMES = frozenset(_TYPE_NAMES)

# GLSL 4.10 types that the parser recognises so that it can say "unsupported" instead
# of a confusing syntax error
UNSUPPORTED_TYPES = re.compile(
    r"(?:double|dvec[234]|dmat[234](?:x[234])?|uint|uvec[234]|atomic_uint|"
    r"[iu]?(?:sampler|image)\w*)\Z")


def type_from_name(name: str) -> Type:
    return _TYPE_NAMES[name]


def gen_types(base: str = "float"):
    """genType (float, vec2..vec4) for a base: what GLSL's built-in signatures use."""
    return [Type(base)] + [Type(base, (n,)) for n in (2, 3, 4)]


def dtype_of(base: str, fdtype) -> np.dtype:
    """NumPy dtype of a base type in a precision (fdtype = float32 or float64)."""
    return {"float": fdtype, "int": np.int32, "bool": np.bool_}[base]


def can_convert(src: Type, dst: Type) -> bool:
    """GLSL 4.10 implicit conversion (section 4.1.10): int -> float, ivecN -> vecN."""
    if src == dst:
        return True
    return (src.base == "int" and dst.base == "float" and src.shape == dst.shape
            and src.array is None and dst.array is None)
