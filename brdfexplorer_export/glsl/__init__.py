"""The GLSL re-execution engine: run the shader snippet of an analytic .brdf file.

    grammar.py   pyparsing grammar -> ast.py nodes (with text offsets)
    types.py     GLSL types and the lane-array shapes of their values
    resolve.py   scopes, overloads, implicit conversions, load-time checks
    builtins.py  GLSL 4.10 built-in functions (NumPy, GPU-like edge values)
    compile.py   resolved tree -> NumPy closures under SIMT masks, float32 or float64
    program.py   BRDF objects: load(path), loads(text), from_file(BrdfFile)
    opcount.py   static operation counts per op class

Supported: float int bool vecN ivecN bvecN matN matCxR and 1-D arrays of them (const
tables indexed per lane included); every literal form; all operators with GLSL
precedence; swizzles and indexing on read and write; constructors; declarations,
blocks, if/else, for, while, do-while, break, continue, return anywhere; user
functions with overloads, in/out/inout, prototypes; const and mutable globals;
`uniform` and precision declarations; the GLSL 4.10 built-ins of builtins.py.
Refused with a located BrdfxError: struct, switch, discard, uint/double/samplers,
arrays of arrays, methods other than array .length(), recursion.
"""
