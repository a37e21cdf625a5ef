"""The resolver / type checker: scopes, overloads, implicit conversions, checks.

Runs once at load time over the parsed snippet. What it produces is the same tree
with annotations and the few explicit rewrites that ast.py lists (implicit
conversions as Convert nodes, `a.length()` as its Literal, parameter qualifiers
reduced to one word, calls pointing at the called definition). It reports, as
GLSLError(message, offset): undefined names, wrong operand and argument types,
ambiguous overloads, redeclarations, writes to read-only values, recursion, calls to
functions that are never defined, and a missing or mistyped entry point (the
program layer says which one it needs: an Entry). Name rules follow GLSL 4.10 as
Mesa implements them: a local variable hides a function of the same name; a user
function hides every built-in of its name; functions must be declared before use.
"""
from __future__ import annotations

from dataclasses import dataclass

from . import ast, fold
from .builtins import BUILTINS
from .errors import GLSLError
from .types import BOOL, FLOAT, INT, VOID, Type, can_convert, type_from_name

SWIZZLE_SETS = ("xyzw", "rgba", "stpq")


@dataclass(frozen=True)
class Entry:
    """The function a host calls: name, return type, `in` parameter types, and how
    the host writes it (for the error messages)."""
    name: str
    ret: Type
    params: tuple
    signature: str
    host: str = "the host"


class Symbol:
    __slots__ = ("name", "type", "kind", "slot", "qualifier", "const",
                 "value_node", "writable", "pos", "param")

    def __init__(self, name, type, kind, slot, pos, qualifier=None, const=False,
                 value_node=None, writable=True, param=None):
        self.name, self.type, self.kind, self.slot = name, type, kind, slot
        self.pos, self.qualifier, self.const = pos, qualifier, const
        self.value_node, self.writable, self.param = value_node, writable, param


class Program:
    """The resolved snippet: globals in order, functions by key, the BRDF entry."""

    def __init__(self):
        self.globals: list[Symbol] = []       # uniforms and global variables, by slot
        self.global_inits: list = []          # (Symbol, init expr or None) in order
        self.functions: dict = {}             # key -> FunctionDef with a body
        self.entry = None                     # the BRDF FunctionDef


# Array elements a shader may declare in all (variables, not parameters): the evaluator keeps every element per lane, and printed
# shaders (the page, the CUDA source) spell each zero out. The 90000-entry table of
# the loader tests fits; a GPU's local memory holds far less.
MAX_ARRAY_ELEMENTS = 1 << 17


class Resolver:
    def __init__(self, uniforms, entry: Entry):
        """uniforms: (name, Type) of the file's parameters, in order; entry: the
        function the program must define."""
        self.entry = entry
        self.prog = Program()
        self.scopes = [{}]
        self.funcs: dict[str, list] = {}      # name -> FunctionDefs declared so far
        self.defs: dict = {}                  # key -> definition
        self.calls = []                       # every Call to a user function
        self.fn = None                        # FunctionDef being resolved
        self.loop_depth = 0
        self.array_elements = 0
        for name, t in uniforms:
            self._declare_global(name, t, None, "uniform")

    # ------------------------------------------------------------ helpers
    def err(self, pos, msg):
        raise GLSLError(msg, pos)

    def lookup(self, name):
        for scope in reversed(self.scopes):
            if name in scope:
                return scope[name]
        return None

    def push(self):
        self.scopes.append({})

    def pop(self):
        self.scopes.pop()

    def _declare_global(self, name, t, pos, kind, const=False, value_node=None):
        sym = Symbol(name, t, "global", len(self.prog.globals), pos, const=const,
                     value_node=value_node, writable=(kind == "var" and not const))
        sym.qualifier = kind
        self.scopes[0][name] = sym
        self.prog.globals.append(sym)
        return sym

    def coerce(self, node, t, what="value"):
        if node.type == t:
            return node
        if can_convert(node.type, t):
            c = ast.Convert(node.pos, node)
            c.type, c.const, c.pure = t, node.const, node.pure
            return c
        self.err(node.pos, f"{what} of type {node.type} cannot be converted to {t}")

    def type_of(self, tspec, size=None, init=None, pos=None):
        """The Type of a written type plus an optional declarator array size."""
        t = type_from_name(tspec.name)
        sizes = [s for s in (tspec.size, size) if s is not None]
        if len(sizes) > 1:
            self.err(pos if pos is not None else tspec.pos,
                     "arrays of arrays are not supported (GLSL 4.10 has none)")
        if not sizes:
            return t
        if t == VOID:
            self.err(tspec.pos, "array of void")
        s = sizes[0]
        if s == "unsized":
            if init is None or init.type.array is None:
                self.err(pos if pos is not None else tspec.pos,
                         "an unsized array needs an array initializer")
            return Type(t.base, t.shape, init.type.array)
        s = self.expr(s)
        if s.type != INT or not s.const:
            self.err(s.pos, "array size must be a constant integer expression")
        n = _const_int(s)
        if n is None or n <= 0:
            self.err(s.pos, "array size must be a positive constant integer")
        return Type(t.base, t.shape, n)

    # ------------------------------------------------------------ top level
    def unit(self, items):
        for item in items:
            if isinstance(item, ast.FunctionDef):
                self.function(item)
            elif isinstance(item, ast.Decl):
                self.decl(item, top=True)
            elif isinstance(item, (ast.Precision, ast.Empty)):
                pass
            else:
                self.err(item.pos, "unsupported construct at file scope")
        for call in self.calls:
            d = self.defs.get(call.target.key)
            if d is None:
                self.err(call.pos, f"function {call.name!r} is declared but never "
                                   "defined")
            call.target = d
        self._check_recursion()
        want = self.entry
        entry = self.defs.get((want.name, want.params))
        if entry is None or entry.ret != want.ret:
            other = next(iter(self.funcs.get(want.name, [])), None)
            if other is not None:
                self.err(other.pos, f"{want.name} has the wrong signature: {want.host} "
                         f"calls {want.signature}")
            self.err(None, f"missing {want.signature}")
        for p in entry.params:
            if p.qualifier in ("out", "inout"):
                self.err(p.pos, f"{want.name}'s parameters must be 'in' parameters")
        self.prog.entry = entry
        self.prog.functions = self.defs
        return self.prog

    def _check_recursion(self):
        state = {}

        def visit(f):
            state[f.key] = 1
            for callee, pos in f.calls:
                s = state.get(callee.key)
                if s == 1:
                    self.err(pos, f"recursion: {callee.name!r} calls itself "
                             "(GLSL forbids recursion)")
                if s is None:
                    visit(self.defs[callee.key])
            state[f.key] = 2

        for f in self.defs.values():
            if f.key not in state:
                visit(f)

    def function(self, f: ast.FunctionDef):
        f.ret = type_from_name(f.tspec.name) if f.tspec.size is None else \
            self.type_of(f.tspec)
        if f.ret.array is not None:
            self.err(f.tspec.pos, "functions returning arrays are not supported")
        ptypes = []
        const_params = set()
        for p in f.params:
            quals = set(p.qualifier)
            if "const" in quals:
                const_params.add(p.pos)
            p.qualifier = ("inout" if "inout" in quals else "out" if "out" in quals
                           else "in")
            if "uniform" in quals:
                self.err(p.pos, "a parameter cannot be uniform")
            t = self.type_of(p.tspec, p.size, pos=p.pos)
            if t == VOID:
                self.err(p.pos, "a parameter cannot be void")
            ptypes.append(t)
        f.ptypes = tuple(ptypes)
        f.key = (f.name, f.ptypes)
        g = self.scopes[0].get(f.name)
        if g is not None:
            self.err(f.pos, f"function {f.name!r} has the name of a global variable")
        same = [d for d in self.funcs.get(f.name, []) if d.key == f.key]
        if same:
            prev = same[0]
            if prev.ret != f.ret:
                self.err(f.pos, f"function {f.name!r} redeclared with another return type")
            if [p.qualifier for p in prev.params] != [p.qualifier for p in f.params]:
                self.err(f.pos, f"function {f.name!r} redeclared with other parameter "
                         "qualifiers")
        else:
            self.funcs.setdefault(f.name, []).append(f)
        if f.body is None:
            return
        if f.key in self.defs:
            self.err(f.pos, f"function {f.name!r} is defined twice")
        self.defs[f.key] = f
        if same:   # calls resolved against the prototype now find this definition
            self.funcs[f.name][self.funcs[f.name].index(same[0])] = f
        self.fn = f
        f.nslots = 0
        f.calls = []
        self.push()
        for p, t in zip(f.params, ptypes):
            if p.name is None:
                p.sym = None
                f.nslots += 1
                continue
            if p.name in self.scopes[-1]:
                self.err(p.pos, f"parameter {p.name!r} declared twice")
            p.sym = self._local(p.name, t, p.pos, qualifier=p.qualifier, param=True)
            p.sym.writable = p.pos not in const_params
        for s in f.body.stmts:   # the body shares the parameters' scope (GLSL)
            self.stmt(s)
        self.pop()
        self.fn = None

    def _local(self, name, t, pos, qualifier=None, const=False, value_node=None,
               param=False):
        sym = Symbol(name, t, "local", self.fn.nslots, pos,
                     qualifier=qualifier, const=const, value_node=value_node,
                     writable=not const, param=param)
        self.fn.nslots += 1
        self.scopes[-1][name] = sym
        return sym

    # ------------------------------------------------------------ statements
    def decl(self, d: ast.Decl, top=False):
        quals = set(d.qualifiers)
        const = "const" in quals
        uniform = "uniform" in quals
        if quals & {"in", "out", "inout"}:
            self.err(d.pos, "in/out qualifiers are only for function parameters")
        if uniform and not top:
            self.err(d.pos, "a uniform must be declared at file scope")
        for dec in d.declarators:
            init = self.expr(dec.init) if dec.init is not None else None
            t = self.type_of(d.tspec, dec.size, init, pos=dec.pos)
            self.array_elements += t.array or 0
            if self.array_elements > MAX_ARRAY_ELEMENTS:
                self.err(dec.pos, f"the shader's arrays hold more than "
                         f"{MAX_ARRAY_ELEMENTS} elements in all, the evaluator's limit "
                         "(each is kept per lane)")
            if t == VOID:
                self.err(dec.pos, f"variable {dec.name!r} declared void")
            if init is not None:
                init = self.coerce(init, t, "initializer")
                dec.init = init
            if const and init is None:
                self.err(dec.pos, f"const variable {dec.name!r} needs an initializer")
            if const and not init.const:
                self.err(init.pos, f"initializer of const {dec.name!r} must be a "
                                   "constant expression")
            scope = self.scopes[-1]
            if dec.name in scope:
                self.err(dec.pos, f"{dec.name!r} redeclared in the same scope")
            if top and dec.name in self.funcs:
                self.err(dec.pos, f"{dec.name!r} is already the name of a function")
            dec.type = t
            if top:
                kind = "uniform" if uniform else "var"
                if uniform and init is not None and not init.const:
                    self.err(init.pos, "a uniform initializer must be constant")
                dec.sym = self._declare_global(dec.name, t, dec.pos, kind, const=const,
                                               value_node=init if const else None)
                self.prog.global_inits.append((dec.sym, init))
            else:
                dec.sym = self._local(dec.name, t, dec.pos, const=const,
                                      value_node=init if const else None)

    def body(self, s):
        """A branch or loop body: its own scope, even when it is not a block."""
        self.push()
        if isinstance(s, ast.Block):
            for x in s.stmts:
                self.stmt(x)
        else:
            self.stmt(s)
        self.pop()

    def cond(self, e):
        e = self.expr(e)
        if e.type != BOOL:
            self.err(e.pos, f"condition must be bool, not {e.type}")
        return e

    def stmt(self, s):
        k = type(s)
        if k is ast.Decl:
            self.decl(s)
        elif k is ast.ExprStmt:
            s.expr = self.expr(s.expr)
        elif k is ast.Block:
            self.body(s)
        elif k is ast.If:
            s.cond = self.cond(s.cond)
            self.body(s.then)
            if s.orelse is not None:
                self.body(s.orelse)
        elif k in (ast.For, ast.While, ast.DoWhile):
            self.push()
            if k is ast.For and s.init is not None:
                self.stmt(s.init)
            if k is not ast.DoWhile and s.cond is not None:
                s.cond = self.cond(s.cond)
            if k is ast.For and s.step is not None:
                s.step = self.expr(s.step)
            self.loop_depth += 1
            self.body(s.body)
            self.loop_depth -= 1
            if k is ast.DoWhile:
                s.cond = self.cond(s.cond)
            self.pop()
        elif k in (ast.Break, ast.Continue):
            if not self.loop_depth:
                self.err(s.pos, f"{k.__name__.lower()} outside a loop")
        elif k is ast.Return:
            ret = self.fn.ret
            s.ftype = ret
            if s.value is None:
                if ret != VOID:
                    self.err(s.pos, f"return without a value in a function returning {ret}")
            else:
                v = self.expr(s.value)
                if ret == VOID:
                    self.err(v.pos, "a void function cannot return a value")
                s.value = self.coerce(v, ret, "return value")
        elif k in (ast.Empty, ast.Precision):
            pass
        else:
            self.err(s.pos, "unsupported statement")

    # ------------------------------------------------------------ expressions
    def expr(self, e):
        e = getattr(self, "x_" + type(e).__name__)(e)
        if not hasattr(e, "pure"):
            e.pure = True
        return e

    def _set(self, e, t, const, pure):
        e.type, e.const, e.pure = t, const, pure
        return e

    def x_Literal(self, e):
        return self._set(e, {"float": FLOAT, "int": INT, "bool": BOOL}[e.ltype], True, True)

    def x_Name(self, e):
        sym = self.lookup(e.name)
        if sym is None:
            if e.name in self.funcs or e.name in BUILTINS:
                self.err(e.pos, f"{e.name!r} is a function, not a variable")
            self.err(e.pos, f"undefined name {e.name!r}")
        e.sym = sym
        return self._set(e, sym.type, sym.const, True)

    def x_Convert(self, e):
        return e

    def x_Sequence(self, e):
        e.exprs = [self.expr(x) for x in e.exprs]
        return self._set(e, e.exprs[-1].type, False, all(x.pure for x in e.exprs))

    def x_ArrayLength(self, e):
        b = self.expr(e.base)
        if b.type.array is None:
            self.err(e.pos, ".length() is only for arrays in GLSL 4.10")
        lit = ast.Literal(e.pos, b.type.array, "int")
        return self.x_Literal(lit)

    def lvalue(self, e, what="assign to"):
        """Check that e (resolved) is writable; return its root Name."""
        node = e
        while True:
            if isinstance(node, ast.Name):
                if not node.sym.writable:
                    kind = ("uniform" if node.sym.qualifier == "uniform" else "const"
                            if node.sym.const else "read-only")
                    self.err(node.pos, f"cannot {what} {kind} {node.name!r}")
                return node
            if isinstance(node, ast.Field):
                if len(set(node.swizzle)) != len(node.swizzle):
                    self.err(node.pos, f"cannot {what} swizzle .{node.name} with a "
                             "repeated component")
                node = node.base
            elif isinstance(node, ast.Index):
                node = node.base
            else:
                self.err(e.pos, f"cannot {what} this expression (not an l-value)")

    def x_Index(self, e):
        b = self.expr(e.base)
        i = self.expr(e.index)
        t = b.type
        if t.array is None and not t.shape:
            self.err(e.pos, f"cannot index a {t}")
        if i.type != INT:
            self.err(i.pos, f"index must be int, not {i.type}")
        size = t.array if t.array is not None else t.shape[0]
        if i.const:
            k = _const_int(i)
            if k is not None and not 0 <= k < size:
                self.err(i.pos, f"index {k} out of range for {t}")
        e.base, e.index = b, i
        return self._set(e, t.element(), b.const and i.const, b.pure and i.pure)

    def x_Field(self, e):
        b = self.expr(e.base)
        t = b.type
        if not t.is_vector:
            self.err(e.pos, f"cannot access field .{e.name} of a {t}")
        idx = _swizzle(e.name)
        if idx is None:
            self.err(e.pos, f"invalid swizzle .{e.name}")
        if len(idx) > 4 or max(idx) >= t.shape[0]:
            self.err(e.pos, f"swizzle .{e.name} out of range for {t}")
        e.base, e.swizzle = b, list(idx)
        rt = Type(t.base) if len(idx) == 1 else Type(t.base, (len(idx),))
        return self._set(e, rt, b.const, b.pure)

    def x_Unary(self, e):
        x = self.expr(e.operand)
        e.operand = x
        t = x.type
        if e.op in ("++", "--"):
            self.lvalue(x, "increment")
            if not t.is_numeric:
                self.err(e.pos, f"{e.op} needs a numeric operand, not {t}")
            return self._set(e, t, False, False)
        if e.op in ("-", "+"):
            if not t.is_numeric:
                self.err(e.pos, f"unary {e.op} needs a numeric operand, not {t}")
        elif e.op == "!":
            if t != BOOL:
                self.err(e.pos, f"! needs a bool operand, not {t}")
        elif e.op == "~":
            if t.base != "int" or t.array is not None or t.is_matrix:
                self.err(e.pos, f"~ needs an int operand, not {t}")
        return self._set(e, t, x.const, x.pure)

    def x_Postfix(self, e):
        x = self.expr(e.operand)
        e.operand = x
        self.lvalue(x, "increment")
        if not x.type.is_numeric:
            self.err(e.pos, f"{e.op} needs a numeric operand, not {x.type}")
        return self._set(e, x.type, False, False)

    def unify(self, l, r):
        """Implicit int -> float conversion of one operand of a binary operator."""
        if l.type.base == "int" and r.type.base == "float":
            l = self.coerce(l, l.type.with_base("float"))
        elif l.type.base == "float" and r.type.base == "int":
            r = self.coerce(r, r.type.with_base("float"))
        return l, r

    def arith(self, op, l, r, pos):
        """Type of l op r for + - * / % & | ^ << >>; returns (l, r, type)."""
        if not (l.type.is_numeric and r.type.is_numeric):
            self.err(pos, f"operands of {op} must be numeric, not {l.type} and {r.type}")
        if op in ("%", "&", "|", "^", "<<", ">>"):
            if l.type.base != "int" or r.type.base != "int" or l.type.is_matrix \
                    or r.type.is_matrix:
                self.err(pos, f"operands of {op} must be int, not {l.type} and {r.type}")
        else:
            l, r = self.unify(l, r)
        lt, rt = l.type, r.type
        if op == "*" and lt.is_matrix and rt.is_matrix:
            if lt.shape[0] != rt.shape[1]:
                self.err(pos, f"cannot multiply {lt} by {rt}")
            return l, r, Type("float", (rt.shape[0], lt.shape[1]))
        if op == "*" and lt.is_matrix and rt.is_vector:
            if lt.shape[0] != rt.shape[0]:
                self.err(pos, f"cannot multiply {lt} by {rt}")
            return l, r, Type("float", (lt.shape[1],))
        if op == "*" and lt.is_vector and rt.is_matrix:
            if lt.shape[0] != rt.shape[1]:
                self.err(pos, f"cannot multiply {lt} by {rt}")
            return l, r, Type("float", (rt.shape[0],))
        if lt == rt:
            return l, r, lt
        if op in ("<<", ">>"):
            if rt.shape == () or lt.shape == rt.shape:
                return l, r, lt
        elif lt.shape == ():
            return l, r, rt
        elif rt.shape == ():
            return l, r, lt
        self.err(pos, f"operands of {op} do not match: {lt} and {rt}")

    def x_Binary(self, e):
        # a chain a + b + c ... is left-deep and may be thousands long: a loop
        chain = list(ast.left_spine(e))
        left = self.expr(chain[-1].left)
        for b in reversed(chain):
            left = self._binary(b, left)
        return left

    def _binary(self, e, l):
        op = e.op
        r = self.expr(e.right)
        const = l.const and r.const
        pure = l.pure and r.pure
        if op in ("&&", "||", "^^"):
            if l.type != BOOL or r.type != BOOL:
                self.err(e.pos, f"operands of {op} must be bool, not {l.type} and {r.type}")
            t = BOOL
        elif op in ("<", ">", "<=", ">="):
            if not (l.type.is_numeric and r.type.is_numeric and l.type.shape == ()
                    and r.type.shape == ()):
                self.err(e.pos, f"operands of {op} must be scalar numbers, not "
                         f"{l.type} and {r.type} (use lessThan() etc. for vectors)")
            l, r = self.unify(l, r)
            t = BOOL
        elif op in ("==", "!="):
            l, r = self.unify(l, r)
            if l.type != r.type:
                self.err(e.pos, f"cannot compare {l.type} with {r.type}")
            t = BOOL
        else:
            l, r, t = self.arith(op, l, r, e.pos)
        e.left, e.right = l, r
        return self._set(e, t, const, pure)

    def x_Ternary(self, e):
        c = self.cond(e.cond)
        a, b = self.expr(e.a), self.expr(e.b)
        if a.type != b.type:
            a, b = self.unify(a, b)
        if a.type != b.type:
            self.err(e.pos, f"the two sides of ?: differ: {a.type} and {b.type}")
        if a.type == VOID:
            self.err(e.pos, "?: operands cannot be void")
        e.cond, e.a, e.b = c, a, b
        return self._set(e, a.type, c.const and a.const and b.const,
                         c.pure and a.pure and b.pure)

    def x_Assign(self, e):
        t = self.expr(e.target)
        v = self.expr(e.value)
        self.lvalue(t)
        if t.type.array is not None and e.op != "=":
            self.err(e.pos, f"{e.op} on an array")
        if e.op == "=":
            v = self.coerce(v, t.type, "assigned value")
        else:
            op = e.op[:-1]
            _, v2, rt = self.arith(op, t, v, e.pos)
            if rt != t.type:
                self.err(e.pos, f"{t.type} {e.op} {v.type} does not give a {t.type}")
            v = v2
        e.target, e.value = t, v
        return self._set(e, t.type, False, False)

    def x_Constructor(self, e):
        args = [self.expr(a) for a in e.args]
        t0 = type_from_name(e.tspec.name)
        const = all(a.const for a in args)
        pure = all(a.pure for a in args)
        if t0 == VOID:
            self.err(e.pos, "cannot construct void")
        if e.tspec.size is not None:       # array constructor
            if e.tspec.size == "unsized":
                n = len(args)
            else:
                n = self.type_of(e.tspec).array
            if len(args) != n:
                self.err(e.pos, f"{t0}[{n}] constructor needs {n} arguments, got "
                         f"{len(args)}")
            e.args = [self.coerce(a, t0, "array element") for a in args]
            return self._set(e, Type(t0.base, t0.shape, n), const, pure)
        if not args:
            self.err(e.pos, f"{t0} constructor needs arguments")
        for a in args:
            if a.type.array is not None:
                self.err(a.pos, "an array cannot be a constructor argument")
            if a.type == VOID:
                self.err(a.pos, "a void value cannot be a constructor argument")
        e.args = args
        if t0.shape == ():
            if len(args) != 1:
                self.err(e.pos, f"{t0} constructor takes one argument")
            return self._set(e, t0, const, pure)
        need = t0.components
        if len(args) == 1 and (args[0].type.shape == () or
                               (t0.is_matrix and args[0].type.is_matrix)):
            return self._set(e, t0, const, pure)
        if t0.is_matrix and any(a.type.is_matrix for a in args):
            self.err(e.pos, "a matrix argument must be the only argument of a matrix "
                     "constructor")
        total = 0
        for i, a in enumerate(args):
            if total >= need:
                self.err(a.pos, f"too many arguments to the {t0} constructor")
            total += a.type.components
        if total < need:
            self.err(e.pos, f"not enough components for {t0}: {total} of {need}")
        return self._set(e, t0, const, pure)

    def x_Call(self, e):
        if self.lookup(e.name) is not None:
            self.err(e.pos, f"{e.name!r} is a variable here (it hides the function)")
        args = [self.expr(a) for a in e.args]
        ats = [a.type for a in args]
        user = self.funcs.get(e.name)
        cands = user if user else BUILTINS.get(e.name)
        if not cands:
            self.err(e.pos, f"undefined function {e.name!r}")

        def quals(c):
            return [p.qualifier for p in c.params] if user else c.qualifiers

        def ptypes(c):
            return c.ptypes if user else c.params

        viable = []
        for c in cands:
            pts = ptypes(c)
            if len(pts) != len(ats):
                continue
            conv = []
            for at, pt, q in zip(ats, pts, quals(c)):
                if at == pt:
                    conv.append(0)
                elif q == "in" and can_convert(at, pt):
                    conv.append(1)
                else:   # out/inout arguments need the exact type (as Mesa demands)
                    conv = None
                    break
            if conv is not None:
                viable.append((c, conv))
        sig = f"{e.name}({', '.join(map(str, ats))})"
        if not viable:
            self.err(e.pos, f"no matching overload for {sig}")
        best = [v for v in viable
                if all(all(a <= b for a, b in zip(v[1], w[1])) for w in viable)]
        if len(best) != 1:
            self.err(e.pos, f"ambiguous call {sig}")
        target = best[0][0]
        pts = ptypes(target)
        for i, (a, pt, q) in enumerate(zip(args, pts, quals(target))):
            if q == "in":
                args[i] = self.coerce(a, pt, "argument")
            else:
                self.lvalue(a, f"pass as {q} argument")
        e.args = args
        e.target = target
        if user:
            if self.fn is None:
                self.err(e.pos, "user functions cannot be called at file scope")
            self.fn.calls.append((target, e.pos))
            self.calls.append(e)
            ret = target.ret
            return self._set(e, ret, False, False)
        if target.outs:   # modf / frexp write an argument
            return self._set(e, target.ret, False, False)
        return self._set(e, target.ret, all(a.const for a in args),
                         all(a.pure for a in args))


def _const_int(node):
    """The value of a resolved constant int expression (the fold stage)."""
    return int(fold.value(node).reshape(-1)[0])


_SWIZZLES: dict = {}   # swizzle text of at most 4 letters -> its indices (or None)


def _swizzle(name):
    """The component indices of a swizzle (.zxy -> (2, 0, 1)), or None if invalid."""
    if name in _SWIZZLES:
        return _SWIZZLES[name]
    idx = next((tuple(s.index(c) for c in name) for s in SWIZZLE_SETS
                if all(c in s for c in name)), None)
    if len(name) <= 4:
        _SWIZZLES[name] = idx
    return idx


def resolve(items, uniforms, entry: Entry):
    """The resolved Program of parsed items: uniforms as (name, Type), in order; entry:
    the function a host will call."""
    return Resolver(uniforms, entry).unit(items)
