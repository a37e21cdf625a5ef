"""The GLSL re-execution engine: run the shader snippet of an analytic .brdf file.

    tokens.py    text -> tokens (one linear pass; numbers checked as GLSL literals)
    parser.py    tokens -> ast.py nodes (recursive descent, no backtracking)
    types.py     GLSL types and the lane-array shapes of their values
    resolve.py   scopes, overloads, implicit conversions, load-time checks; the entry
                 point is the caller's (resolve.Entry; program.py asks for BRDF)
    fold.py      values of constant expressions (used by resolve, compile, opcount)
    ops.py       what the operators do to values (shared by fold and compile)
    builtins.py  GLSL 4.10 built-in functions (NumPy, GPU-like edge values)
    compile.py   resolved tree -> NumPy closures under SIMT masks, float32 or float64
    deep.py      deeply nested shaders: a worker thread with room to recurse
    work.py      the work budget: its default (limit()) and the static estimate
    program.py   BRDF objects: load(path), loads(text), from_file(BrdfFile)
    opcount.py   static operation counts per op class
    errors.py    GLSLError, the BrdfxError every stage raises (with a text offset)

Limits: none on the length of expressions, tables or programs; nesting up to
parser.MAX_NESTING (5000) levels, at least what Mesa 22 accepts (its Bison stack takes
5000 nested parentheses, not 10000), refused beyond with an error naming the limit;
a loop runs at most compile.LOOP_CAP iterations per evaluation (an error at the loop);
a sample runs at most compile.MAX_WORK operations (the work budget, work.py); arrays
hold resolve.MAX_ARRAY_ELEMENTS elements in all.
Undefined orders of evaluation follow Mesa: see compile.py.

Supported: float int bool vecN ivecN bvecN matN matCxR and 1-D arrays of them (const
tables indexed per lane included); every literal form; all operators with GLSL
precedence; swizzles and indexing on read and write; constructors; declarations,
blocks, if/else, for, while, do-while, break, continue, return anywhere; user
functions with overloads, in/out/inout, prototypes; const and mutable globals;
`uniform` and precision declarations; the GLSL 4.10 built-ins of builtins.py.
Refused with a located BrdfxError: struct, switch, discard, uint/double/samplers,
arrays of arrays, methods other than array .length(), recursion.
"""
