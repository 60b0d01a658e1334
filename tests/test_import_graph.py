"""The Python package's modules form layers: the graph of module-level imports between
``vbikit`` modules (read with ``ast``; imports inside functions, the usual lazy imports of
the compiled core or of heavy optional packages, are not edges) has no cycle, and the
foundations import nothing above them."""

import ast
import os

PKG = os.path.join(os.path.dirname(os.path.abspath(__file__)), os.pardir, "python", "vbikit")


def graph():
    modules = {f[:-3] for f in os.listdir(PKG) if f.endswith(".py")}
    g = {}
    for m in modules:
        with open(os.path.join(PKG, m + ".py"), encoding="utf-8") as f:
            tree = ast.parse(f.read())
        deps = set()
        for node in tree.body:  # module level only
            if isinstance(node, ast.ImportFrom) and node.level == 1:
                if node.module:
                    deps.add(node.module.split(".")[0])
                else:
                    deps.update(a.name for a in node.names)
        g[m] = {d for d in deps if d in modules and d != m}
    return g


def find_cycle(g):
    state, path = {}, []

    def visit(n):
        state[n] = 1
        path.append(n)
        for d in sorted(g[n]):
            if state.get(d) == 1:
                return path[path.index(d):] + [d]
            if d not in state:
                c = visit(d)
                if c:
                    return c
        path.pop()
        state[n] = 2
        return None

    for n in sorted(g):
        if n not in state:
            c = visit(n)
            if c:
                return c
    return None


def test_the_package_has_no_import_cycle():
    g = graph()
    assert "solve" in g and "errors" in g["solve"], g  # the reader sees real edges
    cycle = find_cycle({k: v for k, v in g.items() if k != "__init__"})
    assert cycle is None, " -> ".join(cycle)


def test_errors_and_checks_are_foundations():
    g = graph()
    assert g["errors"] == set(), g["errors"]
    for m in ("errors", "_checks", "structure", "vehicles", "profiles"):
        assert not g[m] & {"solve", "results", "plotting", "cli", "batch"}, (m, g[m])
