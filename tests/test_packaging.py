"""pyproject.toml declares every package that fracpipe imports (a `pip install .` must run it)."""
import ast
import importlib.metadata as md
import re
import sys
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _imports():
    found = {}
    for f in (ROOT / "fracpipe").rglob("*.py"):
        for node in ast.walk(ast.parse(f.read_text())):
            if isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                names = [node.module]
            else:
                continue
            for n in names:
                top = n.split(".")[0]
                if top != "fracpipe" and top not in sys.stdlib_module_names and top != "__future__":
                    found.setdefault(top, f.relative_to(ROOT).as_posix())
    return found


def _norm(name):
    return re.sub(r"[-_.]+", "-", name).lower()


def test_every_imported_package_is_declared():
    meta = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    declared = {_norm(re.split(r"[\s<>=!\[;]", d)[0]) for d in meta["dependencies"]}
    optional = {_norm(re.split(r"[\s<>=!\[;]", d)[0]) for ds in meta.get("optional-dependencies", {}).values()
                for d in ds}
    dists = md.packages_distributions()
    imports = _imports()
    assert {"numpy", "scipy", "numba", "threadpoolctl", "tqdm"} <= set(imports)
    missing = {}
    for mod, where in imports.items():
        names = {_norm(d) for d in dists.get(mod, [mod])}
        if not names & (declared | optional):
            missing[mod] = where
    assert not missing, f"imported but not declared in pyproject.toml: {missing}"
    # an optional one is imported only inside a try (fracpipe runs without it)
    for mod in imports:
        if {_norm(d) for d in dists.get(mod, [mod])} & optional - declared:
            src = (ROOT / imports[mod]).read_text()
            assert re.search(rf"try:[^\n]*\n\s+import {mod}", src), mod
