"""The import graph of catalog, solver and app (ast; top-level and function-level imports): cycles and layering.

Run: .venv/bin/python bench/import_graph.py .   (prints the layering violations and the cycles; exit 1 if any)
"""
import ast, pathlib, sys
root = pathlib.Path(sys.argv[1])
mods = {}
for pkg in ("catalog", "solver", "app"):
    for f in (root / pkg).rglob("*.py"):
        name = ".".join(f.relative_to(root).with_suffix("").parts)
        if name.endswith(".__init__"):
            name = name[: -len(".__init__")]
        mods[name] = f
graph = {m: set() for m in mods}
for m, f in mods.items():
    tree = ast.parse(f.read_text())
    for node in ast.walk(tree):
        targets = []
        if isinstance(node, ast.Import):
            targets = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            targets = [node.module] + [f"{node.module}.{a.name}" for a in node.names]
        for t in targets:
            if t in mods and t != m:
                graph[m].add(t)
# layering
bad = [(m, t) for m, ts in graph.items() for t in ts
       if (m.startswith("catalog") and t.split(".")[0] in ("solver", "app"))
       or (m.startswith("solver") and t.split(".")[0] == "app")]
print("layering violations:", bad)
# cycles (Tarjan SCC), ignoring package -> own submodule edges (an __init__ re-exporting its modules)
def pkg_edge(a, b):
    return b.startswith(a + ".") or a.startswith(b + ".")
index, low, stack, on, sccs, i = {}, {}, [], set(), [], [0]
sys.setrecursionlimit(10000)
def strong(v):
    index[v] = low[v] = i[0]; i[0] += 1; stack.append(v); on.add(v)
    for w in graph[v]:
        if pkg_edge(v, w):
            continue
        if w not in index:
            strong(w); low[v] = min(low[v], low[w])
        elif w in on:
            low[v] = min(low[v], index[w])
    if low[v] == index[v]:
        comp = []
        while True:
            w = stack.pop(); on.discard(w); comp.append(w)
            if w == v: break
        if len(comp) > 1: sccs.append(sorted(comp))
for v in graph:
    if v not in index: strong(v)
print(f"{len(graph)} modules, {sum(map(len, graph.values()))} edges; cycles: {sccs}")
sys.exit(1 if bad or sccs else 0)
