"""The package's rooms: nothing outside cli/ imports cli/, no import cycles between
modules, and the rooms in one written order (imports inside functions count too)."""
import ast
import pathlib

PKG = pathlib.Path(__file__).resolve().parent.parent / "brdfexplorer_export"
ROOT = "brdfexplorer_export"


def module_name(path: pathlib.Path) -> str:
    parts = path.relative_to(PKG.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def imports_of(path: pathlib.Path) -> set[str]:
    """Modules of the package that path imports (resolved, absolute names)."""
    mod = module_name(path)
    package = mod if path.name == "__init__.py" else mod.rpartition(".")[0]
    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            found |= {a.name for a in node.names if a.name.startswith(ROOT)}
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join(base + ([node.module] if node.module else []))
            else:
                base = node.module or ""
            if not base.startswith(ROOT):
                continue
            for a in node.names:   # `from pkg import module` names a module
                cand = f"{base}.{a.name}"
                found.add(cand if cand in MODULES else base)
    return {m for m in found if m in MODULES}


MODULES = {module_name(p) for p in PKG.rglob("*.py")}
GRAPH = {module_name(p): imports_of(p) for p in PKG.rglob("*.py")}


def test_only_cli_imports_cli():
    bad = sorted(f"{m} imports {d}" for m, ds in GRAPH.items() for d in ds
                 if d.startswith(f"{ROOT}.cli") and not m.startswith(f"{ROOT}.cli")
                 and m != f"{ROOT}.__main__")     # `python -m brdfexplorer_export`
    assert not bad, bad


def test_no_import_cycles():
    # a package's __init__ importing its own submodules is not a cycle of rooms
    def deps(m):
        return {d for d in GRAPH[m] if not m.startswith(d + ".") and d != m}
    state, cycles = {}, []

    def visit(m, stack):
        state[m] = "open"
        for d in deps(m):
            if state.get(d) == "open":
                cycles.append(" -> ".join(stack[stack.index(d):] + [d]))
            elif d not in state:
                visit(d, stack + [d])
        state[m] = "done"
    for m in sorted(GRAPH):
        if m not in state:
            visit(m, [m])
    assert not cycles, cycles


def test_the_graph_is_read():
    # the walk above must see real edges, or the two tests would pass vacuously
    assert f"{ROOT}.outputs" in GRAPH[f"{ROOT}.brdf.export"]
    assert f"{ROOT}.cli.common" in GRAPH[f"{ROOT}.cli.views"]


def test_every_folder_is_a_package():
    # setuptools' find() leaves out folders without __init__.py: the wheel would lack them
    bare = sorted(str(d.relative_to(PKG)) for d in PKG.rglob("*") if d.is_dir()
                  and any(d.glob("*.py")) and not (d / "__init__.py").exists())
    assert not bare, bare


# The package's rooms, lowest first: a module imports only from its own room or from a
# room before it. version and errors are read by all; lobes is the registry's maths;
# outputs the one write policy; brdf the .brdf format (files, parameters, BRDF
# Explorer's frame, the exporter); glsl the evaluator and printers; backends the doors
# to compilers (NumPy evaluator, GL, GPU ISA); scene BRDF Explorer's Lit Object view
# rendered through the GL door, with FLIP; analysis what is measured (variants,
# accuracy, stability, checks); views what is drawn; bench cost, targets and selection;
# cli argparse and printing. The package facade (__init__, __main__) sits on top.
ORDER = ("version", "errors", "cache", "parallel", "lobes", "outputs", "brdf", "glsl", "backends",
         "scene", "analysis", "views", "bench", "cli", "(facade)")


def room(module: str) -> str:
    parts = module.split(".")
    return "(facade)" if len(parts) == 1 or parts[1] == "__main__" else parts[1]


def test_every_room_is_in_the_order():
    assert {room(m) for m in GRAPH} == set(ORDER)


def test_imports_follow_the_room_order():
    rank = {r: i for i, r in enumerate(ORDER)}
    bad = sorted(f"{m} ({room(m)}) imports {d} ({room(d)})" for m, ds in GRAPH.items()
                 for d in ds if rank[room(d)] > rank[room(m)])
    assert not bad, bad


def test_the_order_test_can_fail():
    # an edge against the order is seen: glsl.program reads brdf.file (allowed); the
    # reverse would be flagged
    assert f"{ROOT}.brdf.file" in GRAPH[f"{ROOT}.glsl.program"]
    assert ORDER.index("brdf") < ORDER.index("glsl")


def test_no_cli_module_imports_another_commands_module():
    # cli.common (shared options) and the package's own main are the only shared rooms
    shared = {f"{ROOT}.cli", f"{ROOT}.cli.common"}
    bad = sorted(f"{m} imports {d}" for m, ds in GRAPH.items() if m.startswith(f"{ROOT}.cli.")
                 for d in ds if d.startswith(f"{ROOT}.cli") and d not in shared and d != m)
    assert not bad, bad
