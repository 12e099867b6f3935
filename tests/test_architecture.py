"""Structure rules of the package (DEVELOPERS.md, "Layers" and "Rules"), checked by reading
the source with :mod:`ast`; only the last check imports the package, in a subprocess.

a. no import circle among the modules of cml_dluls and mfiles_py (module-level and
   function-local imports, relative imports resolved; ``from pkg import name`` is an
   import of the submodule ``pkg.name`` when there is one, else of ``pkg/__init__.py``);
b. the layers: io/ imports nothing of cml_dluls outside io/ but errors, units and
   profiles; geometry/, airbearing/, structure/ and contact/ import none of simulation,
   case, commands, cli, api;
c. only cml_dluls/io/ and cml_dluls/commands/ open files (no ``open``, ``loadtxt``,
   ``genfromtxt``, ``read_text``, ``write_text``, ``read_bytes``, ``write_bytes``,
   ``np.save``, ``np.load`` elsewhere in cml_dluls/ or mfiles_py/; ``Path.open`` counts);
d. no module over 600 lines;
e. the package does not cite the regression data's specification folder;
f. importing cml_dluls, cml_dluls.cli, every cml_dluls.commands module and then every other
   module opens no file for writing and reads no file outside the Python installation and
   the package's .py/.pyc.

Every failure lists all offenders (file:line), not only the first.
"""
from __future__ import annotations

import ast
import json
import os
import subprocess
import sys
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
PACKAGES = ("cml_dluls", "mfiles_py")
MAX_LINES = 600


@dataclass(frozen=True)
class Module:
    name: str           # dotted name, a package by its own name (its __init__.py)
    path: Path
    is_package: bool

    @property
    def rel(self) -> str:
        return self.path.relative_to(REPO).as_posix()


@dataclass(frozen=True)
class Import:
    source: str         # importing module
    target: str         # imported module of PACKAGES (the most specific one that exists)
    line: int


def _module_name(path: Path) -> tuple[str, bool]:
    parts = list(path.relative_to(REPO).with_suffix("").parts)
    if parts[-1] == "__init__":
        return ".".join(parts[:-1]), True
    return ".".join(parts), False


@lru_cache(maxsize=None)
def modules() -> dict[str, Module]:
    out = {}
    for pkg in PACKAGES:
        for path in sorted((REPO / pkg).rglob("*.py")):
            if "__pycache__" in path.parts:
                continue
            name, is_pkg = _module_name(path)
            out[name] = Module(name, path, is_pkg)
    return out


@lru_cache(maxsize=None)
def tree(name: str) -> ast.Module:
    m = modules()[name]
    return ast.parse(m.path.read_text(encoding="utf-8"), filename=str(m.path))


def _in_packages(name: str) -> bool:
    return name.split(".")[0] in PACKAGES


def _existing(name: str) -> str | None:
    """``name`` or its longest prefix that is a module of PACKAGES."""
    mods = modules()
    parts = name.split(".")
    for k in range(len(parts), 0, -1):
        cand = ".".join(parts[:k])
        if cand in mods:
            return cand
    return None


@lru_cache(maxsize=None)
def imports_of(name: str) -> tuple[Import, ...]:
    """Every import in module ``name`` (anywhere in the file) of a module of PACKAGES."""
    mod = modules()[name]
    found: list[Import] = []
    package = name if mod.is_package else name.rpartition(".")[0]
    for node in ast.walk(tree(name)):
        if isinstance(node, ast.Import):
            for alias in node.names:
                if _in_packages(alias.name):
                    t = _existing(alias.name)
                    if t:
                        found.append(Import(name, t, node.lineno))
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                if node.level > 1:
                    base = base[: len(base) - (node.level - 1)]
                base_name = ".".join(base + ([node.module] if node.module else []))
            else:
                base_name = node.module or ""
            if not _in_packages(base_name):
                continue
            for alias in node.names:
                sub = f"{base_name}.{alias.name}"
                t = sub if sub in modules() else _existing(base_name)
                if t:
                    found.append(Import(name, t, node.lineno))
    return tuple(found)


def _graph() -> dict[str, list[Import]]:
    return {name: [i for i in imports_of(name) if i.target != name] for name in modules()}


def _strongly_connected(graph: dict[str, list[Import]]) -> list[list[str]]:
    """Tarjan's components of more than one module."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    comps: list[list[str]] = []
    counter = [0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on_stack.add(v)
        for e in graph[v]:
            w = e.target
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                comps.append(sorted(comp))

    limit = sys.getrecursionlimit()
    sys.setrecursionlimit(max(limit, 10 * len(graph) + 100))
    try:
        for v in sorted(graph):
            if v not in index:
                visit(v)
    finally:
        sys.setrecursionlimit(limit)
    return comps


def _a_cycle(graph: dict[str, list[Import]], comp: list[str]) -> list[Import]:
    """One shortest circle through the first module of a component (breadth-first)."""
    members = set(comp)
    start = comp[0]
    prev: dict[str, Import] = {}
    frontier = [start]
    while frontier:
        nxt = []
        for v in frontier:
            for e in graph[v]:
                if e.target not in members:
                    continue
                if e.target == start:
                    path = [e]
                    while path[0].source != start:
                        path.insert(0, prev[path[0].source])
                    return path
                if e.target not in prev:
                    prev[e.target] = e
                    nxt.append(e.target)
        frontier = nxt
    raise AssertionError(f"no circle through {start}")


def _where(i: Import) -> str:
    return f"{modules()[i.source].rel}:{i.line}"


def test_the_checks_see_the_package():
    """Not vacuous: the modules are found and their (relative) imports resolved."""
    assert len(modules()) >= 50, sorted(modules())
    assert "cml_dluls.io" in modules() and modules()["cml_dluls.io"].is_package
    edges = {(i.source, i.target) for name in modules() for i in imports_of(name)}
    assert len(edges) >= 100
    assert ("cml_dluls.cli", "cml_dluls.errors") in edges      # from .errors import ...


# ------------------------------------------------------------------------- a. circles
def test_no_import_circles():
    graph = _graph()
    comps = _strongly_connected(graph)
    lines = []
    for comp in comps:
        cyc = _a_cycle(graph, comp)
        chain = " -> ".join([cyc[0].source] + [f"{e.target} ({_where(e)})" for e in cyc])
        lines.append(f"  {len(comp)} modules in a circle: {', '.join(comp)}\n    e.g. {chain}")
    if comps:
        pytest.fail("import circles (module-level and function-local imports):\n"
                    + "\n".join(lines), pytrace=False)


# --------------------------------------------------------------------------- b. layers
IO_MAY_IMPORT = ("cml_dluls.io", "cml_dluls.errors", "cml_dluls.units", "cml_dluls.profiles")
LOWER_LAYERS = ("cml_dluls.geometry", "cml_dluls.airbearing", "cml_dluls.structure",
                "cml_dluls.contact")
UPPER_LAYERS = ("cml_dluls.simulation", "cml_dluls.case", "cml_dluls.commands",
                "cml_dluls.cli", "cml_dluls.api")


def _within(name: str, prefixes) -> bool:
    return any(name == p or name.startswith(p + ".") for p in prefixes)


def test_layers():
    bad = []
    for name in modules():
        for i in imports_of(name):
            if _within(name, ("cml_dluls.io",)) and not _within(i.target, IO_MAY_IMPORT):
                bad.append(f"  {_where(i)}: io module {name} imports {i.target}")
            if _within(name, LOWER_LAYERS) and _within(i.target, UPPER_LAYERS):
                bad.append(f"  {_where(i)}: {name} imports the upper layer {i.target}")
    if bad:
        pytest.fail("layer violations:\n" + "\n".join(bad), pytrace=False)


# ---------------------------------------------------------------------- c. file access
FILE_NAMES = {"open", "loadtxt", "genfromtxt"}
FILE_ATTRS = {"open", "loadtxt", "genfromtxt", "read_text", "write_text", "read_bytes",
              "write_bytes"}
NUMPY_FILE_ATTRS = {"save", "load"}
FILE_LAYERS = ("cml_dluls.io", "cml_dluls.commands")


def _file_access(node: ast.AST) -> str | None:
    if isinstance(node, ast.Name) and isinstance(node.ctx, ast.Load) and node.id in FILE_NAMES:
        return node.id
    if isinstance(node, ast.Attribute):
        if node.attr in FILE_ATTRS:
            return f".{node.attr}"
        if (node.attr in NUMPY_FILE_ATTRS and isinstance(node.value, ast.Name)
                and node.value.id in ("np", "numpy")):
            return f"{node.value.id}.{node.attr}"
    return None


def test_only_io_and_commands_open_files():
    bad = []
    for name, mod in modules().items():
        if _within(name, FILE_LAYERS):
            continue
        for node in ast.walk(tree(name)):
            what = _file_access(node)
            if what:
                bad.append(f"  {mod.rel}:{node.lineno}: {what}")
    if bad:
        pytest.fail("file access outside cml_dluls/io/ and cml_dluls/commands/ "
                    "(move it into an io reader/writer):\n" + "\n".join(sorted(bad)),
                    pytrace=False)


# ------------------------------------------------------------------------ d. lengths
def test_no_module_over_600_lines():
    long = []
    for mod in modules().values():
        n = len(mod.path.read_text(encoding="utf-8").splitlines())
        if n > MAX_LINES:
            long.append(f"  {mod.rel}: {n} lines")
    if long:
        pytest.fail(f"modules over {MAX_LINES} lines:\n" + "\n".join(sorted(long)),
                    pytrace=False)


# ------------------------------------------------------------------ e. no spec citations
SPEC_WORDS = ("shared/spec", "legacy-numerics.md", "legacy-inputs.md", "legacy-outputs.md",
              "rail-dat.md", "dynamics-def-v51.md", "cmlair-vs-lulshock.md",
              "ansys-substructure.md")


def test_the_package_does_not_cite_the_spec_files():
    bad = []
    for pkg in PACKAGES:
        for path in sorted((REPO / pkg).rglob("*")):
            if not path.is_file() or "__pycache__" in path.parts:
                continue
            try:
                text = path.read_text(encoding="utf-8")
            except UnicodeDecodeError:
                continue
            for k, line in enumerate(text.splitlines(), 1):
                hits = [w for w in SPEC_WORDS if w in line]
                if hits:
                    bad.append(f"  {path.relative_to(REPO).as_posix()}:{k}: {', '.join(hits)}")
    if bad:
        pytest.fail("references to the spec files (cite docs/ instead):\n" + "\n".join(bad),
                    pytrace=False)


# ------------------------------------------------------------ f. import has no file I/O
#: third-party packages imported before the audit hook is installed: their own start-up
#: reads (CPU features, configuration, font caches) are theirs, not the package's
THIRD_PARTY = ("numpy", "scipy", "numba", "matplotlib")

_PROBE = r'''
import importlib, json, os, sys
repo, names, pre = sys.argv[1], json.loads(sys.argv[2]), json.loads(sys.argv[3])
for p in pre:
    try:
        importlib.import_module(p)
    except ImportError:
        pass
events = []
current = [None]
def hook(event, args):
    if event != "open" or current[0] is None:
        return
    path, mode, flags = args
    if isinstance(path, int):
        return
    stack = []
    f = sys._getframe(1)
    while f is not None:
        stack.append((f.f_code.co_filename, f.f_lineno))
        f = f.f_back
    numba_cache = any(fn.replace(os.sep, "/").endswith("numba/core/caching.py")
                      for fn, _ in stack)
    # whose open is it: walking outwards, a frame of the repository before any import
    # machinery makes it the package's; the import machinery reached through frames of
    # other code only makes it that other module's import-time work (matplotlib reading
    # its font cache while our module imports it)
    third_party = False
    foreign = False
    for fn, _ in stack:
        if os.path.abspath(fn).startswith(os.path.join(repo, "")):
            break
        if fn.startswith("<frozen importlib"):
            if foreign:
                third_party = True
                break
        elif not fn.startswith("<"):
            foreign = True
    ours = [f"{os.path.relpath(fn, repo)}:{ln}" for fn, ln in stack
            if os.path.abspath(fn).startswith(os.path.join(repo, ""))]
    events.append({"module": current[0], "path": os.fsdecode(path), "mode": mode,
                   "flags": flags, "numba_cache": numba_cache, "third_party": third_party,
                   "from": ours[0] if ours else None})
sys.addaudithook(hook)
errors = {}
for n in names:
    current[0] = n
    try:
        importlib.import_module(n)
    except Exception as exc:
        errors[n] = repr(exc)
current[0] = None
print(json.dumps({"events": events, "errors": errors}))
'''


def _import_targets() -> list[str]:
    """The entry points first (the package, the CLI, each command), then every other module
    of cml_dluls and mfiles_py (what the entry points import lazily)."""
    cmds = sorted(n for n in modules() if n.startswith("cml_dluls.commands."))
    first = ["cml_dluls", "cml_dluls.cli", *cmds]
    return first + sorted(n for n in modules() if n not in first and not n.endswith("__main__"))


def _python_roots() -> list[str]:
    import site
    import sysconfig
    roots = {sys.prefix, sys.base_prefix, sys.exec_prefix, sys.base_exec_prefix}
    roots.update(sysconfig.get_paths().values())
    roots.update(site.getsitepackages())
    roots.add(site.getusersitepackages())
    return sorted(os.path.realpath(r) for r in roots if r)


def _is_write(ev) -> bool:
    mode, flags = ev["mode"], ev["flags"] or 0
    if isinstance(mode, str) and any(c in mode for c in "wax+"):
        return True
    return bool(flags & (os.O_WRONLY | os.O_RDWR | os.O_APPEND | os.O_CREAT | os.O_TRUNC))


def _allowed_read(path: str, roots: list[str]) -> bool:
    real = os.path.realpath(path)
    if any(real == r or real.startswith(os.path.join(r, "")) for r in roots):
        return True
    for pkg in PACKAGES:
        base = os.path.realpath(REPO / pkg)
        if real.startswith(os.path.join(base, "")) and real.endswith((".py", ".pyc")):
            return True
    return False


def test_importing_the_package_does_no_file_io(tmp_path):
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(p for p in (str(REPO), env.get("PYTHONPATH")) if p)
    r = subprocess.run([sys.executable, "-c", _PROBE, str(REPO), json.dumps(_import_targets()),
                        json.dumps(THIRD_PARTY)],
                       capture_output=True, text=True, env=env, cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    result = json.loads(r.stdout.strip().splitlines()[-1])
    assert not result["errors"], f"imports failed: {result['errors']}"
    roots = _python_roots()
    bad = []
    for ev in result["events"]:
        if ev["third_party"]:
            continue
        where = f" (from {ev['from']})" if ev["from"] else ""
        if _is_write(ev):
            # numba's probe of its cache folder (a temporary file opened and deleted while
            # a cache=True kernel is decorated) is numba's, and needed by cache=True
            if ev["numba_cache"]:
                continue
            bad.append(f"  import {ev['module']}: opens {ev['path']} for writing{where}")
        elif not _allowed_read(ev["path"], roots):
            bad.append(f"  import {ev['module']}: reads {ev['path']}{where}")
    if bad:
        pytest.fail("file I/O at import time:\n" + "\n".join(dict.fromkeys(bad)), pytrace=False)
