"""The base printer from the resolved tree (glsl/ast.py nodes with resolver types) to C-like text.

Both dialect printers (cuda.py: CUDA C++ and host C++17; glsles.py: GLSL ES 3.00)
subclass Printer and override its hooks: names (global_name, new_function_name,
_declare_local), types and declarations, literals, conversions, constructors,
swizzles, built-in calls, the zero of an uninitialised variable and the loop guard.
The base class prints statements and operators with GLSL's (= C's) precedence and
gives every symbol its printed name: by default globals and functions keep their
names unless `reserved` (a dialect's keywords and header names) contains them, and
locals get one name per symbol within a function (`x`, `x_1`, ...), which also
settles scope rules in which dialects differ (C++ puts a variable in scope inside
its own initializer, GLSL after it).

A printer fills its tables as it prints, so one printer prints once: fresh_run()
makes a new one for each attempt when deep.run() retries after Python's recursion
limit (a retry on a half-filled printer would print its output twice).
"""
from __future__ import annotations

from .. import ast, deep

# C precedence levels (higher binds tighter), shared by GLSL, GLSL ES and C++
PREC = {"||": 1, "^^": 2, "&&": 3, "|": 4, "^": 5, "&": 6, "==": 7, "!=": 7,
        "<": 8, ">": 8, "<=": 8, ">=": 8, "<<": 9, ">>": 9, "+": 10, "-": 10,
        "*": 11, "/": 11, "%": 11}
P_SEQ, P_ASSIGN, P_TERNARY, P_UNARY, P_POSTFIX, P_ATOM = -1, 0, 0.5, 12, 13, 14


class EmitError(Exception):
    """A construct the dialect cannot express; pos is the shader-text offset."""

    def __init__(self, message: str, pos):
        super().__init__(message)
        self.message = message
        self.pos = pos


# Indentation stops growing here, so printed size stays linear in the nesting (3000
# nested loops once printed 253 MB of spaces).
MAX_INDENT = 16


def indent(unit: str, depth: int) -> str:
    return unit * min(depth, MAX_INDENT)


class Printer:
    indent_unit = "    "
    reserved: frozenset = frozenset()

    def __init__(self, items, program):
        """items: the parsed top-level nodes in source order (BRDF.ast); program: the
        resolve.Program of them (BRDF.program)."""
        self.items = items
        self.program = program
        self.names = {}            # Symbol or FunctionDef key -> printed name
        self.taken = set()         # every printed global / function name
        self._all_idents = _identifiers(items)
        for sym in program.globals:
            self.names[id(sym)] = self.global_name(sym)
        for item in items:   # overloads share their name
            if isinstance(item, ast.FunctionDef) and item.name not in self.names:
                self.names[item.name] = self.new_function_name(item.name)

    # ------------------------------------------------------------ names
    def global_name(self, sym) -> str:
        return self._fresh(sym.name, self.taken)

    def new_function_name(self, name: str) -> str:
        return self._fresh(name, self.taken)

    def _fresh(self, name, taken):
        """name, or name_1, name_2 ... : not reserved, not taken, not any other identifier."""
        if name not in self.reserved and name not in taken:
            taken.add(name)
            return name
        k = 1
        while (f"{name}_{k}" in taken or f"{name}_{k}" in self.reserved
               or f"{name}_{k}" in self._all_idents):
            k += 1
        taken.add(f"{name}_{k}")
        return f"{name}_{k}"

    def sym_name(self, sym) -> str:
        return self.names[id(sym)]

    def function_name(self, name: str) -> str:
        return self.names[name]

    def _declare_local(self, sym):
        self.names[id(sym)] = self._fresh(sym.name, self._local_taken)

    # ------------------------------------------------------------ dialect hooks
    def type_name(self, t) -> str:
        raise NotImplementedError

    def declaration(self, t, name: str) -> str:
        """`T name` for a variable or parameter of Type t (arrays included)."""
        raise NotImplementedError

    def literal(self, e) -> str:
        raise NotImplementedError

    def builtin_call(self, e, args: list[str]) -> str:
        raise NotImplementedError

    def constructor(self, e) -> str:
        raise NotImplementedError

    def default_init(self, t) -> str | None:
        """The initializer of a local declared without one (None: none printed)."""
        return None

    def convert(self, e) -> str:
        raise NotImplementedError

    def swizzle(self, e, write: bool) -> str:
        raise NotImplementedError

    def global_decl(self, sym, init) -> str:
        """The text of one global (uniform, const or variable) with its initializer."""
        raise NotImplementedError

    def function_head(self, f) -> str:
        """Return type, name and parameter list of a function definition or prototype."""
        params = ", ".join(self.param(p, t) for p, t in zip(f.params, f.ptypes))
        return f"{self.type_name(f.ret)} {self.function_name(f.name)}({params})"

    def param(self, p, t) -> str:
        sym = getattr(p, "sym", None)    # prototypes' parameters have no symbol
        name = self.sym_name(sym) if sym is not None and id(sym) in self.names else ""
        q = "" if p.qualifier == "in" else p.qualifier + " "
        return q + self.declaration(t, name).rstrip()

    # ------------------------------------------------------------ program
    def functions(self) -> str:
        """Prototypes and definitions of the user functions, in source order."""
        out = []
        for item in self.items:
            if isinstance(item, ast.FunctionDef):
                out.append(self.function(item))
        return "\n".join(out)

    def function(self, f) -> str:
        if f.body is None:
            return self.function_head(f) + ";\n"
        self._local_taken = set(self.taken)
        for p in f.params:
            if getattr(p, "sym", None) is not None:
                self._declare_local(p.sym)
        head = self.function_head(f)
        body = "".join(self.stmt(s, 1) for s in f.body.stmts)
        zero = self.default_init(f.ret) if f.ret.base != "void" else None
        if zero is not None and not (f.body.stmts and isinstance(f.body.stmts[-1], ast.Return)):
            # a non-void function that runs off its end returns zeros, as the evaluator's
            body += f"{self.indent_unit}return {zero};\n"
        return f"{head}\n{{\n{body}}}\n"

    # ------------------------------------------------------------ statements
    def stmt(self, s, depth: int) -> str:
        pad = indent(self.indent_unit, depth)
        return getattr(self, "s_" + type(s).__name__)(s, depth, pad)

    def s_Empty(self, s, depth, pad):
        return ""

    s_Precision = s_Empty

    def s_ExprStmt(self, s, depth, pad):
        return f"{pad}{self.expr(s.expr)};\n"

    def s_Decl(self, s, depth, pad):
        const = "const " if "const" in s.qualifiers else ""
        out = []
        for d in s.declarators:
            init = self.default_init(d.type) if d.init is None else \
                self.expr(d.init, P_ASSIGN)
            self._declare_local(d.sym)   # after the initializer: GLSL's scope rule
            text = const + self.declaration(d.type, self.sym_name(d.sym))
            out.append(f"{pad}{text}{'' if init is None else ' = ' + init};\n")
        return "".join(out)

    def s_Block(self, s, depth, pad):
        inner = "".join(self.stmt(x, depth + 1) for x in s.stmts)
        return f"{pad}{{\n{inner}{pad}}}\n"

    def loop_guard(self) -> str | None:
        """A statement each loop body starts with (a dialect's bound on endless
        loops), or None."""
        return None

    def _sub(self, s, depth, loop=False):
        """A branch or loop body, always braced."""
        pad = indent(self.indent_unit, depth)
        stmts = s.stmts if isinstance(s, ast.Block) else [s]
        guard = self.loop_guard() if loop else None
        inner = "".join(self.stmt(x, depth + 1) for x in stmts)
        if guard:
            inner = f"{indent(self.indent_unit, depth + 1)}{guard}\n{inner}"
        return f"{{\n{inner}{pad}}}"

    def s_If(self, s, depth, pad):
        text = f"{pad}if ({self.expr(s.cond)}) {self._sub(s.then, depth)}"
        if s.orelse is not None:
            text += f" else {self._sub(s.orelse, depth)}"
        return text + "\n"

    def s_For(self, s, depth, pad):
        if isinstance(s.init, ast.Decl) and len(s.init.declarators) > 1:
            # `for (float a = 0.0, b[2] = ...; ...)`: the declarations in a block of
            # their own (a C++ declaration cannot mix arr<> and scalar types)
            inner = self.stmt(s.init, depth + 1) + self._for(s, None, depth + 1)
            return f"{pad}{{\n{inner}{pad}}}\n"
        return self._for(s, s.init, depth)

    def _for(self, s, init, depth):
        pad = indent(self.indent_unit, depth)
        init = (self.stmt(init, 0).strip() if init is not None else "") or ";"
        cond = self.expr(s.cond) if s.cond is not None else ""
        step = self.expr(s.step) if s.step is not None else ""
        return f"{pad}for ({init} {cond}; {step}) {self._sub(s.body, depth, True)}\n"

    def s_While(self, s, depth, pad):
        return f"{pad}while ({self.expr(s.cond)}) {self._sub(s.body, depth, True)}\n"

    def s_DoWhile(self, s, depth, pad):
        return f"{pad}do {self._sub(s.body, depth, True)} while ({self.expr(s.cond)});\n"

    def s_Break(self, s, depth, pad):
        return f"{pad}break;\n"

    def s_Continue(self, s, depth, pad):
        return f"{pad}continue;\n"

    def s_Return(self, s, depth, pad):
        if s.value is None:
            return f"{pad}return;\n"
        return f"{pad}return {self.expr(s.value)};\n"

    def s_Unsupported(self, s, depth, pad):
        raise EmitError(f"unsupported construct: {s.what}", s.pos)

    # ------------------------------------------------------------ expressions
    def expr(self, e, prec=P_SEQ) -> str:
        """e printed, parenthesised when it binds looser than prec."""
        text, own = getattr(self, "x_" + type(e).__name__)(e)
        return f"({text})" if own <= prec and own < P_ATOM else text

    def x_Literal(self, e):
        return self.literal(e), P_ATOM

    def x_Name(self, e):
        return self.sym_name(e.sym), P_ATOM

    def x_Convert(self, e):
        return self.convert(e), P_POSTFIX

    def x_Constructor(self, e):
        return self.constructor(e), P_POSTFIX

    def x_Call(self, e):
        args = [self.expr(a, P_ASSIGN) for a in e.args]
        if isinstance(e.target, ast.FunctionDef):
            return f"{self.function_name(e.target.name)}({', '.join(args)})", P_POSTFIX
        return self.builtin_call(e, args), P_POSTFIX

    def x_Index(self, e):
        return f"{self.expr(e.base, P_POSTFIX - 0.1)}[{self.expr(e.index)}]", P_POSTFIX

    def x_Field(self, e, write=False):
        return self.swizzle(e, write), P_POSTFIX

    def target(self, e) -> str:
        """An assignment target: like expr, but swizzles print in their writable form."""
        if isinstance(e, ast.Field):
            return self.swizzle(e, True)
        return self.expr(e, P_UNARY)

    def x_ArrayLength(self, e):   # the resolver turns .length() into a Literal
        raise EmitError("array .length() left unresolved", e.pos)

    def x_Unary(self, e):
        if e.op in ("++", "--"):
            return f"{e.op}{self.target(e.operand)}", P_UNARY
        inner = self.expr(e.operand, P_UNARY - 0.1)
        # "- -x" must not print as "--x"
        sep = " " if inner[:1] == e.op[-1:] else ""
        return f"{e.op}{sep}{inner}", P_UNARY

    def x_Postfix(self, e):
        return f"{self.target(e.operand)}{e.op}", P_POSTFIX

    def x_Binary(self, e):
        p = PREC[e.op]
        # left-associative: the right operand needs parentheses at equal precedence
        return (f"{self.expr(e.left, p - 0.1)} {e.op} {self.expr(e.right, p)}", p)

    def x_Ternary(self, e):
        return (f"{self.expr(e.cond, P_TERNARY)} ? {self.expr(e.a, P_ASSIGN)} : "
                f"{self.expr(e.b, P_TERNARY - 0.1)}", P_TERNARY)

    def x_Assign(self, e):
        return f"{self.target(e.target)} {e.op} {self.expr(e.value, P_ASSIGN - 0.1)}", \
            P_ASSIGN

    def x_Sequence(self, e):
        return ", ".join(self.expr(x, P_SEQ) for x in e.exprs), P_SEQ


class Conflicts:
    """Which operands of one operation write what another reads: their order then
    matters, and C++ and HLSL leave it to the compiler (the evaluator's is Mesa's)."""

    def conflicts_init(self, program):
        self._written = written_globals(program)
        self._globals = frozenset(id(s) for s in program.globals)
        self._rw_memo = {}
        self._defs = {f.key: f for f in program.functions.values()}
        self._calls_write = {}

    def _callee_writes(self, f) -> set:
        """The globals a call of f may write: its own writes and its callees'."""
        if f.key not in self._calls_write:
            self._calls_write[f.key] = set()      # GLSL has no recursion
            d = self._defs.get(f.key)
            if d is None or d.body is None:
                return self._written
            w = set(function_writes(d))
            for callee, _ in d.calls:
                w |= self._callee_writes(callee)
            self._calls_write[f.key] = w
        return self._calls_write[f.key]

    def _rw(self, e):
        """(ids of the symbols e reads, ids of those it may write)."""
        key = id(e)
        if key not in self._rw_memo:
            reads, writes = set(), set()
            for n in ast.walk(e):
                if isinstance(n, ast.Name):
                    reads.add(id(n.sym))
                elif isinstance(n, ast.Assign):
                    writes.add(id(lvalue_root(n.target).sym))
                elif isinstance(n, (ast.Unary, ast.Postfix)) and n.op in ("++", "--"):
                    writes.add(id(lvalue_root(n.operand).sym))
                elif isinstance(n, ast.Call):
                    t = n.target
                    if isinstance(t, ast.FunctionDef):
                        outs = [a for a, p in zip(n.args, t.params) if p.qualifier != "in"]
                        writes |= self._callee_writes(t)
                        reads |= self._globals             # what any function may read
                    else:
                        outs = [n.args[i] for i in t.outs]
                    writes |= {id(lvalue_root(a).sym) for a in outs}
            self._rw_memo[key] = (reads, writes)
        return self._rw_memo[key]

    def _conflict(self, operands) -> bool:
        """Whether one operand writes what another reads or writes (then their order
        matters, and C++ leaves it unspecified)."""
        if all(x.pure for x in operands):
            return False
        rw = [self._rw(x) for x in operands]
        return any(i != j and rw[i][1] & rw[j][0]
                   for i in range(len(rw)) for j in range(len(rw)))


def fresh_run(make, method: str):
    """(printer, printer.method()) for a new printer make(), with all the recursion
    the shader's nesting needs (deep.run; each attempt gets its own printer)."""
    def attempt():
        p = make()
        return p, getattr(p, method)()
    return deep.run(attempt)


def _identifiers(items) -> set:
    """Every identifier the snippet itself uses (so that renaming avoids them)."""
    out = set()
    for item in items:
        for n in ast.walk(item):
            name = getattr(n, "name", None)
            if isinstance(name, str):
                out.add(name)
    return out


def lvalue_root(e):
    """The variable an l-value writes (`a` of `a[i].yz`)."""
    while isinstance(e, (ast.Field, ast.Index)):
        e = e.base
    return e


def place_ids(e) -> set:
    """ids of the nodes of an l-value that name the place written (`a[i].yz`: the Field,
    the Index and `a`; not the index `i`, which runs as any operand)."""
    out = set()
    while isinstance(e, (ast.Field, ast.Index)):
        out.add(id(e))
        e = e.base
    out.add(id(e))
    return out


def written_globals(program) -> set:
    """ids of the global symbols some function assigns, increments or passes as out."""
    out = set()
    for f in program.functions.values():
        out |= function_writes(f)
    return out


def function_writes(f) -> set:
    """ids of the global symbols function f itself assigns, increments or passes as out."""
    out = set()
    for n in ast.walk(f.body):
        targets = []
        if isinstance(n, ast.Assign):
            targets.append(n.target)
        elif isinstance(n, (ast.Unary, ast.Postfix)) and n.op in ("++", "--"):
            targets.append(n.operand)
        elif isinstance(n, ast.Call) and not isinstance(n.target, ast.FunctionDef):
            targets += [n.args[i] for i in n.target.outs]
        elif isinstance(n, ast.Call):
            targets += [a for a, p in zip(n.args, n.target.params) if p.qualifier != "in"]
        for t in targets:
            r = lvalue_root(t)
            if isinstance(r, ast.Name) and r.sym.kind == "global":
                out.add(id(r.sym))
    return out
