"""The GLSL tokenizer: shader text -> a list of Tokens, in one linear pass.

One master regular expression, tried once per position, so the cost is linear in the
text whatever it holds. Numbers are read as C preprocessing numbers (a digit, then
letters, digits, dots and exponent signs) and then checked against GLSL's literal
forms, so `1.0x`, `1.2.3` or `08` are one located error, not two odd tokens.
Comments are skipped; an unterminated `/*` is an error at its start.
"""
from __future__ import annotations

import re

from ..brdf.file import MAX_TOKENS   # the loader's limits live with the loader
from .errors import GLSLError
from .types import TYPE_NAMES, UNSUPPORTED_TYPES

KEYWORDS = frozenset("""
attribute const uniform varying buffer shared coherent volatile restrict readonly
writeonly layout centroid flat smooth noperspective patch sample break continue do for
while switch case default if else subroutine in out inout true false invariant precise
discard return struct lowp mediump highp precision common partition active asm class
union enum typedef template this resource goto inline noinline public static extern
external interface long short half fixed unsigned superp input output hvec2 hvec3
hvec4 fvec2 fvec3 fvec4 filter sizeof cast namespace using void
""".split())

# longest operators first, so that `<<=` is not read as `<<` `=`
_OPS = ["<<=", ">>=", "++", "--", "+=", "-=", "*=", "/=", "%=", "&=", "|=", "^=",
        "&&", "||", "^^", "==", "!=", "<=", ">=", "<<", ">>"]
_MASTER = re.compile(r"""
    [ \t\r\n\f\v]*
    (?:
      (?P<float>(?:\d+\.\d*|\.\d+)(?:[eE][+-]?\d+)?(?![\w.]))
    | (?P<word>[A-Za-z_][A-Za-z0-9_]*)
    | (?P<line>//[^\n]*)
    | (?P<block>/\*.*?\*/)
    | (?P<open>/\*)
    | (?P<op>[(),;{}\[\]]|""" + "|".join(re.escape(o) for o in _OPS) + r"""|[-+*/%&|^<>=!~?:.])
    | (?P<num>0[xX][A-Za-z0-9_.]*|(?:\d|\.\d)(?:[eE][+-]|[A-Za-z0-9_.])*)
    | (?P<end>\Z)
    | (?P<bad>.)
    )
""", re.S | re.X)

_FLOAT = re.compile(r"(?:(?:\d+\.\d*|\.\d+)(?:[eE][+-]?\d+)?|\d+[eE][+-]?\d+)(lf|LF|[fF])?")
_INT = re.compile(r"(0[xX][0-9a-fA-F]+|\d+)([uU])?")

# token kinds
NUM_FLOAT, NUM_INT, IDENT, TYPE, KEYWORD, OP, END = (
    "float", "int", "identifier", "type", "keyword", "op", "end of text")


class Token:
    __slots__ = ("kind", "text", "pos", "value")

    def __init__(self, kind, text, pos, value=None):
        self.kind, self.text, self.pos, self.value = kind, text, pos, value

    def __repr__(self):
        return f"Token({self.kind}, {self.text!r}, {self.pos})"


def _number(text, pos):
    """A Token for a numeric literal, or a GLSLError saying what is wrong with it."""
    m = _FLOAT.fullmatch(text)
    if m:
        if m.group(1) in ("lf", "LF"):
            raise GLSLError("unsupported: double-precision literal", pos)
        return Token(NUM_FLOAT, text, pos, float(text.rstrip("fF")))
    m = _INT.fullmatch(text)
    if not m:
        raise GLSLError(f"syntax error: invalid number {text[:40]!r}", pos)
    if m.group(2):
        raise GLSLError("unsupported type 'uint' (literal with a u suffix)", pos)
    digits = m.group(1)
    if len(digits.lstrip("0xX")) > 12:   # far beyond 32 bits; spares int() a huge read
        raise GLSLError(f"integer literal {text[:40]!r} does not fit in 32 bits", pos)
    if digits[:2] in ("0x", "0X"):
        value = int(digits, 16)
    elif len(digits) > 1 and digits[0] == "0":
        if not re.fullmatch(r"[0-7]+", digits):
            raise GLSLError(f"invalid octal literal {text!r}", pos)
        value = int(digits, 8)
    else:
        value = int(digits)
    if value > 0xFFFFFFFF:
        raise GLSLError(f"integer literal {text!r} does not fit in 32 bits", pos)
    if value >= 2 ** 31:
        value -= 2 ** 32   # GLSL reads the 32 bits as a signed int
    return Token(NUM_INT, text, pos, value)


def _word(text, pos):
    if text in TYPE_NAMES or UNSUPPORTED_TYPES.match(text):
        return Token(TYPE, text, pos)
    if text in KEYWORDS:
        return Token(KEYWORD, text, pos)
    return Token(IDENT, text, pos)




def tokenize(text: str) -> list[Token]:
    """Every token of text, then an END token at len(text)."""
    out = []
    append = out.append
    words = {}   # word -> its kind: a shader repeats its names (and a type check costs)
    # the master expression matches at every position (`bad` takes any other
    # character), so finditer's matches are contiguous
    for m in _MASTER.finditer(text):
        if len(out) > MAX_TOKENS:   # comments and blank lines are not tokens
            raise GLSLError(f"the shader has more than {MAX_TOKENS} tokens, the "
                            "evaluator's limit (loading stays within about two seconds)",
                            out[-1].pos)
        kind = m.lastgroup
        if kind == "op":
            append(Token(OP, m.group(kind), m.start(kind)))
        elif kind == "word":
            t = m.group(kind)
            k = words.get(t)
            if k is None:
                k = words[t] = _word(t, 0).kind
            append(Token(k, t, m.start(kind)))
        elif kind == "float":
            t = m.group(kind)
            append(Token(NUM_FLOAT, t, m.start(kind), float(t)))
        elif kind == "num":
            append(_number(m.group(kind), m.start(kind)))
        elif kind == "line" or kind == "block":
            continue   # comments
        elif kind == "end":
            append(Token(END, "", len(text)))
            return out
        elif kind == "open":
            raise GLSLError("unterminated /* comment", m.start(kind))
        else:
            raise GLSLError(f"syntax error: unexpected character {m.group(kind)!r}",
                            m.start(kind))
    raise AssertionError("the master expression matches the end of any text")
