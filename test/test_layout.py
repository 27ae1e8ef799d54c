"""The package's structure: which subpackage may import which (as each one's docstring says),
no import cycles, and no ROS below the nodes."""

import ast
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PKG = ROOT / "cfontsm_ros"

# subpackage (or top-level module) -> the others it may import; nodes and tools may import all
ALLOWED = {
    "config": set(),
    "control": set(),
    "plant": set(),
    "can": set(),
    "runtime": {"control"},
    "hardware": {"can", "runtime"},
    "emulation": {"can", "plant", "hardware"},
    "offline": {"config", "control", "plant"},
    "records": {"offline", "config", "control", "plant"},
}
ROS_FREE = sorted(ALLOWED)


def _module(path: Path) -> str:
    parts = path.relative_to(ROOT).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _imports(path: Path) -> set[str]:
    """Every module of the package that ``path`` imports, at any depth of its code."""
    mod = _module(path)
    package = mod if path.name == "__init__.py" else mod.rpartition(".")[0]
    out = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            out |= {a.name for a in node.names if a.name.startswith("cfontsm_ros")}
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[: len(package.split(".")) - node.level + 1]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            if target.startswith("cfontsm_ros"):
                out.add(target)
    return out


def _graph() -> dict[str, set[str]]:
    return {_module(p): _imports(p) for p in PKG.rglob("*.py")}


def _layer(module: str) -> str:
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else ""


def import_graph() -> str:
    """The subpackages' imports of each other as a mermaid flowchart (an arrow: imports), the
    block docs/structure.md shows. ``python test/test_layout.py`` prints it."""
    edges = sorted({(_layer(m), _layer(t)) for m, targets in _graph().items() for t in targets
                    if _layer(m) and _layer(t) and _layer(m) != _layer(t)})
    return "\n".join(["```mermaid", "flowchart TD", *(f"    {a} --> {b}" for a, b in edges), "```"])


def test_the_structure_doc_shows_the_import_graph():
    assert import_graph() in (ROOT / "docs" / "structure.md").read_text(), \
        "docs/structure.md: the import graph is stale; python test/test_layout.py prints it"


def test_each_subpackage_imports_only_what_it_may():
    bad = []
    for mod, targets in _graph().items():
        layer = _layer(mod)
        if layer not in ALLOWED:
            continue
        for t in targets:
            if _layer(t) not in ALLOWED[layer] | {layer, ""}:
                bad.append(f"{mod} imports {t}")
    assert not bad, bad


def test_no_import_cycles_between_modules():
    graph = _graph()
    done, cycles = set(), []

    def visit(m, path):
        for t in sorted(graph.get(m, ())):
            if t in path:
                cycles.append(path[path.index(t):] + [t])
            elif t in graph and t not in done:
                visit(t, path + [t])
        done.add(m)

    for m in sorted(graph):
        if m not in done:
            visit(m, [m])
    assert not cycles, cycles


def test_the_layers_below_the_nodes_import_no_ros():
    """Each imported in a fresh interpreter where ``import rclpy`` fails: not even an optional
    import of ROS hides in them."""
    blocker = ("import sys\nclass Block:\n    def find_spec(self, name, path=None, target=None):\n"
               "        if name.split('.')[0] in ('rclpy', 'rcl_interfaces', 'launch', 'launch_ros') "
               "or name.split('.')[0].endswith(('_msgs', '_srvs')):\n"
               "            raise ImportError('no ROS here: ' + name)\nsys.meta_path.insert(0, Block())\n")
    modules = sorted(m for m in _graph() if _layer(m) in ROS_FREE)
    code = blocker + "".join(f"import {m}\n" for m in modules)
    p = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True)
    assert p.returncode == 0, p.stderr[-2000:]


if __name__ == "__main__":
    print(import_graph())
