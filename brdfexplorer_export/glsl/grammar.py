"""The GLSL 4.10 grammar (pyparsing) for .brdf shader snippets: text -> ast nodes.

Binary operators are parsed flat (`unary (op unary)*`) and ordered by GLSL's
precedence table in one parse action (precedence climbing): one grammar level
instead of ten keeps the parser fast on the large coefficient tables the project's
files contain. Comments are blanked out (offsets kept) before parsing.
Errors come out as GLSLSyntaxError(message, offset); program.py adds file and line.
"""
from __future__ import annotations

import re

import pyparsing as pp

from . import ast
from .types import TYPE_NAMES, UNSUPPORTED_TYPES

pp.ParserElement.enable_packrat(cache_size_limit=None)


class GLSLSyntaxError(Exception):
    def __init__(self, message: str, pos: int):
        super().__init__(message)
        self.message = message
        self.pos = pos


KEYWORDS = frozenset("""
attribute const uniform varying buffer shared coherent volatile restrict readonly
writeonly layout centroid flat smooth noperspective patch sample break continue do for
while switch case default if else subroutine in out inout true false invariant precise
discard return struct lowp mediump highp precision common partition active asm class
union enum typedef template this resource goto inline noinline public static extern
external interface long short half fixed unsigned superp input output hvec2 hvec3
hvec4 fvec2 fvec3 fvec4 filter sizeof cast namespace using
""".split()) | TYPE_NAMES

# binary operators by precedence (GLSL 4.10 section 5.1), all left-associative
PRECEDENCE = {"||": 1, "^^": 2, "&&": 3, "|": 4, "^": 5, "&": 6, "==": 7, "!=": 7,
              "<": 8, ">": 8, "<=": 8, ">=": 8, "<<": 9, ">>": 9, "+": 10, "-": 10,
              "*": 11, "/": 11, "%": 11}

UNSUPPORTED_KEYWORDS = {
    "switch": "switch statements", "case": "switch statements",
    "discard": "discard (fragment-only; a snippet must compile in vertex shaders)",
    "struct": "struct types", "layout": "layout qualifiers",
    "subroutine": "subroutines", "buffer": "buffer blocks",
}


def _fatal(s, loc, msg):
    raise pp.ParseFatalException(s, loc, msg)


def _build():
    S = pp.Suppress
    kw = {k: pp.Keyword(k) for k in (
        "if else for while do break continue return const uniform in out inout lowp "
        "mediump highp precision void true false flat smooth noperspective centroid "
        "invariant").split()}

    # ---- tokens
    ident = pp.Regex(r"[A-Za-z_][A-Za-z0-9_]*")
    ident.add_condition(lambda t: t[0] not in KEYWORDS and not t[0].startswith("gl_"))
    ident.set_name("identifier")

    type_name = pp.Regex(
        r"(?:[bi]?vec[234]|mat[234](?:x[234])?|float|int|bool|void|double|dvec[234]|"
        r"dmat[234](?:x[234])?|uint|uvec[234]|atomic_uint|[iu]?sampler(?:1D|2D|3D|Cube|"
        r"2DRect|Buffer)\w*|[iu]?image(?:1D|2D|3D|Cube|2DRect|Buffer)\w*)(?![A-Za-z0-9_])")
    type_name.set_name("type")

    def type_action(s, loc, t):
        if UNSUPPORTED_TYPES.match(t[0]):
            _fatal(s, loc, f"unsupported type {t[0]!r} (the evaluator has float, int, "
                   "bool, vectors, matrices and arrays of them)")
        return t

    type_name.set_parse_action(type_action)

    float_lit = pp.Regex(r"(?:(?:\d+\.\d*|\.\d+)(?:[eE][+-]?\d+)?|\d+[eE][+-]?\d+)"
                         r"(?:lf|LF|[fF])?(?![A-Za-z0-9_.])")
    int_lit = pp.Regex(r"(?:0[xX][0-9a-fA-F]+|\d+)[uU]?(?![A-Za-z0-9_.])")

    def float_action(s, loc, t):
        text = t[0]
        if text[-2:] in ("lf", "LF"):
            _fatal(s, loc, "unsupported: double-precision literal")
        return ast.Literal(loc, float(text.rstrip("fF")), "float")

    def int_action(s, loc, t):
        text = t[0]
        if text[-1] in "uU":
            _fatal(s, loc, "unsupported type 'uint' (literal with a u suffix)")
        if text[:2] in ("0x", "0X"):
            value = int(text, 16)
        elif len(text) > 1 and text[0] == "0":
            if not re.fullmatch(r"[0-7]+", text):
                _fatal(s, loc, f"invalid octal literal {text!r}")
            value = int(text, 8)
        else:
            value = int(text)
        if value > 0xFFFFFFFF:
            _fatal(s, loc, f"integer literal {text!r} does not fit in 32 bits")
        if value >= 2 ** 31:
            value -= 2 ** 32   # GLSL reads the 32 bits as a signed int
        return ast.Literal(loc, value, "int")

    float_lit.set_parse_action(float_action)
    int_lit.set_parse_action(int_action)
    bool_lit = (kw["true"] | kw["false"]).set_parse_action(
        lambda s, l, t: ast.Literal(l, t[0] == "true", "bool"))

    expr = pp.Forward().set_name("expression")
    assign_expr = pp.Forward().set_name("expression")
    cond_expr = pp.Forward().set_name("expression")
    unary = pp.Forward()

    LP, RP, LB, RB = S("("), S(")"), S("["), S("]")

    args = pp.Group(LP + pp.Opt(S(kw["void"]) | pp.DelimitedList(assign_expr)) + RP)

    # a type with an optional array size: `float`, `float[3]`, `float[]`
    def tspec_action(s, loc, t):
        size = None
        if len(t) > 1:
            size = t[1][0] if len(t[1]) else "unsized"
        return ast.TypeSpec(loc, t[0], size)

    array_suffix = pp.Group(LB + pp.Opt(cond_expr) + RB)
    tspec = (type_name + pp.Opt(array_suffix)).set_parse_action(tspec_action)

    # fast path for the long literal lists of coefficient tables: one regex match
    # instead of a descent through every expression level per number
    unsigned = r"(?:(?:\d+\.\d*|\.\d+)(?:[eE][+-]?\d+)?|\d+[eE][+-]?\d+)[fF]?"
    num = r"[-+]?\s*" + unsigned
    literal_args = pp.Regex(rf"\(\s*{num}(?:\s*,\s*{num})*\s*\)(?!\s*[.\[])")
    item_re = re.compile(rf"([-+]?)\s*({unsigned})")

    def literal_args_action(s, loc, t):
        out = []
        for m in item_re.finditer(t[0]):
            lit = ast.Literal(loc + m.start(2), float(m.group(2).rstrip("fF")), "float")
            out.append(ast.Unary(loc + m.start(1), m.group(1), lit) if m.group(1) else lit)
        return pp.ParseResults([out])

    literal_args.set_parse_action(literal_args_action)
    constructor = (tspec + (literal_args | args)).set_parse_action(
        lambda s, l, t: ast.Constructor(l, t[0], list(t[1])))
    call = (ident + args).set_parse_action(lambda s, l, t: ast.Call(l, t[0], list(t[1])))
    name = ident.copy().set_parse_action(lambda s, l, t: ast.Name(l, t[0]))
    paren = LP + expr + RP
    primary = constructor | call | float_lit | int_lit | bool_lit | name | paren

    # postfix: [i]  .name  .length()  ++  --
    index_op = (LB + expr + RB).set_parse_action(lambda s, l, t: ("[]", l, t[0]))
    field_op = (S(".") + ident + pp.Opt(pp.Literal("(") + pp.Literal(")"))
                ).set_parse_action(lambda s, l, t: ("()" if len(t) > 1 else ".", l, t[0]))
    incdec_op = pp.Regex(r"\+\+|--").set_parse_action(lambda s, l, t: (t[0], l, None))

    def postfix_action(s, loc, t):
        # every postfix node is located where its whole expression starts
        node = t[0]
        for op, l, arg in t[1:]:
            if op == "[]":
                node = ast.Index(loc, node, arg)
            elif op == ".":
                node = ast.Field(loc, node, arg)
            elif op == "()":
                if arg != "length":
                    _fatal(s, l, f"unsupported method call .{arg}()")
                node = ast.ArrayLength(loc, node)
            else:
                node = ast.Postfix(loc, op, node)
        return node

    postfix = (primary + pp.ZeroOrMore(index_op | field_op | incdec_op)
               ).set_parse_action(postfix_action)

    prefix_op = pp.Regex(r"\+\+|--|[-+!~]")
    unary <<= ((prefix_op + unary).set_parse_action(
        lambda s, l, t: ast.Unary(l, t[0], t[1])) | postfix)

    binop = pp.Regex(r"\|\||&&|\^\^|==|!=|<=|>=|<<(?!=)|>>(?!=)|[-+*/%&|^<>](?!=)")
    binop.set_parse_action(lambda s, l, t: [(t[0], l)])

    def binary_action(s, loc, t):
        # precedence climbing over [operand, (op, loc), operand, ...]
        items = list(t)
        pos = 0

        def parse(min_prec):
            nonlocal pos
            left = items[pos]
            pos += 1
            while pos < len(items) and PRECEDENCE[items[pos][0]] >= min_prec:
                op, oloc = items[pos]
                pos += 1
                right = parse(PRECEDENCE[op] + 1)
                left = ast.Binary(oloc, op, left, right)
            return left

        return parse(1)

    binary = (unary + pp.ZeroOrMore(binop + unary)).set_parse_action(binary_action)

    question = pp.Literal("?").set_parse_action(lambda s, l, t: [l])
    cond_expr <<= (binary + pp.Opt(question + expr + S(":") + assign_expr)
                   ).set_parse_action(
        lambda s, l, t: t[0] if len(t) == 1 else ast.Ternary(t[1], t[0], t[2], t[3]))

    assign_op = pp.Regex(r"(?:[-+*/%&|^]|<<|>>)?=(?!=)").set_parse_action(
        lambda s, l, t: [(t[0], l)])
    assign_expr <<= ((unary + assign_op + assign_expr).set_parse_action(
        lambda s, l, t: ast.Assign(t[1][1], t[1][0], t[0], t[2])) | cond_expr)

    expr <<= (assign_expr + pp.ZeroOrMore(S(",") + assign_expr)).set_parse_action(
        lambda s, l, t: t[0] if len(t) == 1 else ast.Sequence(l, list(t)))

    # ---- declarations and statements
    storage = (kw["const"] | kw["uniform"] | kw["in"] | kw["out"] | kw["inout"]
               | kw["lowp"] | kw["mediump"] | kw["highp"] | kw["flat"] | kw["smooth"]
               | kw["noperspective"] | kw["centroid"] | kw["invariant"])
    qualifiers = pp.Group(pp.ZeroOrMore(storage))

    def declarator_action(s, loc, t):
        size, init = None, None
        for part in t[1:]:
            if isinstance(part, pp.ParseResults):
                size = part[0] if len(part) else "unsized"
            else:
                init = part
        return ast.Declarator(loc, t[0], size, init)

    declarator = (ident + pp.Opt(array_suffix) + pp.Opt(S("=") + assign_expr)
                  ).set_parse_action(declarator_action)
    declaration = (qualifiers + tspec + declarator + pp.ZeroOrMore(S(",") + declarator)
                   - S(";")).set_parse_action(
        lambda s, l, t: ast.Decl(l, list(t[0]), t[1], list(t[2:])))

    precision = (kw["precision"] - (kw["lowp"] | kw["mediump"] | kw["highp"])
                 - type_name - S(";")).set_parse_action(lambda s, l, t: ast.Precision(l))

    statement = pp.Forward().set_name("statement")
    compound = (S("{") + pp.ZeroOrMore(statement) - S("}")).set_parse_action(
        lambda s, l, t: ast.Block(l, list(t)))
    compound.set_name("'{'")
    none = pp.Empty().set_parse_action(lambda s, l, t: [None])

    if_stmt = (S(kw["if"]) - LP + expr + RP + statement
               + pp.Opt(S(kw["else"]) - statement, default=None)).set_parse_action(
        lambda s, l, t: ast.If(l, t[0], t[1], t[2]))
    expr_stmt = (expr - S(";")).set_parse_action(lambda s, l, t: ast.ExprStmt(l, t[0]))
    empty_stmt = S(";").set_parse_action(lambda s, l, t: ast.Empty(l))
    for_init = declaration | expr_stmt | empty_stmt
    for_stmt = (S(kw["for"]) - LP + for_init + (expr | none) + S(";") + (expr | none)
                + RP + statement).set_parse_action(
        lambda s, l, t: ast.For(l, t[0], t[1], t[2], t[3]))
    while_stmt = (S(kw["while"]) - LP + expr + RP + statement).set_parse_action(
        lambda s, l, t: ast.While(l, t[0], t[1]))
    do_stmt = (S(kw["do"]) - statement + S(kw["while"]) + LP + expr + RP + S(";")
               ).set_parse_action(lambda s, l, t: ast.DoWhile(l, t[0], t[1]))
    return_stmt = (S(kw["return"]) - (expr | none) + S(";")).set_parse_action(
        lambda s, l, t: ast.Return(l, t[0]))
    break_stmt = (S(kw["break"]) - S(";")).set_parse_action(lambda s, l, t: ast.Break(l))
    cont_stmt = (S(kw["continue"]) - S(";")).set_parse_action(
        lambda s, l, t: ast.Continue(l))

    unsupported = pp.Regex("|".join(rf"{k}(?![A-Za-z0-9_])" for k in UNSUPPORTED_KEYWORDS))
    unsupported.set_parse_action(
        lambda s, l, t: _fatal(s, l, f"unsupported GLSL construct: "
                               f"{UNSUPPORTED_KEYWORDS[t[0]]}"))

    statement <<= (compound | if_stmt | for_stmt | while_stmt | do_stmt | return_stmt
                   | break_stmt | cont_stmt | unsupported | precision | declaration
                   | expr_stmt | empty_stmt)

    param = (qualifiers + tspec + pp.Opt(ident + pp.Opt(array_suffix))
             ).set_parse_action(lambda s, l, t: ast.Param(
                 l, list(t[0]), t[1], t[2] if len(t) > 2 else None,
                 (t[3][0] if len(t[3]) else "unsized") if len(t) > 3 else None))
    params = pp.Group(LP + pp.Opt(S(kw["void"] + pp.FollowedBy(")"))
                                  | pp.DelimitedList(param)) + RP)
    fname = ident.copy()
    function = (qualifiers + tspec + fname + params - (compound | S(";"))
                ).set_parse_action(lambda s, l, t: ast.FunctionDef(
                    l, t[1], t[2], list(t[3]), t[4] if len(t) > 4 else None))
    external = function | unsupported | precision | declaration | empty_stmt
    unit = pp.ZeroOrMore(external) + pp.StringEnd()
    unit.parse_with_tabs()  # keep offsets in the original text
    return unit


_UNIT = None
_COMMENTS = re.compile(r"//[^\n]*|/\*.*?\*/", re.S)


def strip_comments(text: str) -> str:
    """Blank out comments, keeping every offset and newline where it was."""
    def blank(m):
        return re.sub(r"[^\n]", " ", m.group())
    out = _COMMENTS.sub(blank, text)
    start = out.find("/*")
    if start >= 0:
        raise GLSLSyntaxError("unterminated /* comment", start)
    return out


def parse(text: str) -> list:
    """The external declarations (FunctionDef, Decl, Precision nodes) of a snippet."""
    global _UNIT
    if _UNIT is None:
        _UNIT = _build()
    clean = strip_comments(text)
    pp.ParserElement.reset_cache()
    try:
        result = _UNIT.parse_string(clean, parse_all=True)
    except pp.ParseBaseException as exc:
        msg = exc.msg
        found = clean[exc.loc:exc.loc + 20].split("\n")[0].strip()
        if not isinstance(exc, pp.ParseFatalException) or msg.startswith("Expected"):
            msg = f"syntax error: {msg}" + (f", found {found!r}" if found else
                                            ", found end of text")
        raise GLSLSyntaxError(msg, exc.loc) from None
    except RecursionError:
        raise GLSLSyntaxError("expression nested too deeply", 0) from None
    finally:
        pp.ParserElement.reset_cache()
    return list(result)
