"""The layout shows the flow: one import root, faces and internals, no import cycle, each layer
importing only the faces of the layers below it, a CLI without numerical code, imports inside
functions only where they are justified, the wheel holding what a clone has, every public
function documenting its parameters, and no reference to documents a clone does not have."""

import ast
import importlib
import inspect
import re
import shutil
import subprocess
import sys
import tomllib
import zipfile
from pathlib import Path

import pytest
from numpydoc.docscrape import ClassDoc, FunctionDoc

from .conftest import ROOT, docs_module

public_api = docs_module("public_api")

SETUPTOOLS = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]
FOLDERS = SETUPTOOLS["package-dir"]          # import package -> folder of the repository
LAYERS = {"wetclutch.wcdata": 0, "wetclutch.simulate": 1, "wetclutch.calibration": 2,
          "wetclutch.workflows": 3, "wetclutch.cli": 4}
OLD_ROOTS = ("wcdata", "simulate", "calibration", "workflows")
# 250 until the lab loop (issue 40) added update, the exports and the lineage helpers
MAX_PUBLIC_NAMES = 255


def module_of(path: Path) -> str:
    """The dotted module of a file of the packages (``simulate/thermal/_core.py`` ->
    ``wetclutch.simulate.thermal._core``)."""
    rel = path.relative_to(ROOT)
    package = next(p for p, folder in FOLDERS.items() if rel.parts[0] == folder)
    parts = [package, *rel.with_suffix("").parts[1:]]
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def file_of(module: str) -> Path | None:
    top = max((p for p in FOLDERS if module == p or module.startswith(p + ".")), key=len,
              default=None)
    if top is None:
        return None
    base = ROOT.joinpath(FOLDERS[top], *module[len(top):].strip(".").split(".")) \
        if module != top else ROOT / FOLDERS[top]
    for candidate in (base.with_suffix(".py"), base / "__init__.py"):
        if candidate.is_file():
            return candidate
    return None


FILES = sorted(f for folder in set(FOLDERS.values()) for f in (ROOT / folder).rglob("*.py"))
FACE_FILES = [f for f in FILES if f.name == "__init__.py"]


def layer_of(module: str) -> int | None:
    """The layer of a module; None for the root package (``wetclutch/__init__.py``)."""
    return next((n for p, n in LAYERS.items() if module == p or module.startswith(p + ".")),
                None)


def is_face(module: str) -> bool:
    return not any(part.startswith("_") for part in module.split("."))


def imports(path: Path) -> list[tuple[ast.AST, list[Path]]]:
    """Every import statement of ``path`` (those under ``if TYPE_CHECKING`` excepted) with the
    project files it loads."""
    tree = ast.parse(path.read_text())
    me = module_of(path)
    package = me if path.name == "__init__.py" else me.rpartition(".")[0]
    skipped = {id(n) for node in ast.walk(tree) if isinstance(node, ast.If)
               and "TYPE_CHECKING" in ast.unparse(node.test) for n in ast.walk(node)}
    out = []
    for node in ast.walk(tree):
        if id(node) in skipped or not isinstance(node, ast.Import | ast.ImportFrom):
            continue
        if isinstance(node, ast.Import):
            targets = [a.name for a in node.names]
        else:
            base = node.module or ""
            if node.level:
                up = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join(up + ([node.module] if node.module else []))
            targets = [f"{base}.{a.name}" if file_of(f"{base}.{a.name}") else base
                       for a in node.names]
        files = [f for f in map(file_of, targets) if f is not None and f != path]
        out.append((node, files))
    return out


def attached(path: Path) -> list[Path]:
    """The modules a face attaches lazily (``lazy.attach``): its edges that no import
    statement shows, loaded when a name of theirs is used."""
    if path.name != "__init__.py":
        return []
    out = []
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Call) and ast.unparse(node.func).endswith("attach"):
            for kw in node.keywords:
                names = [] if kw.arg not in ("submodules", "submod_attrs") else (
                    ast.literal_eval(kw.value) if kw.arg == "submodules"
                    else list(ast.literal_eval(kw.value)))
                out += [file_of(f"{module_of(path)}.{n}") for n in names]
    return [f for f in out if f is not None]


GRAPH = {f: {g for _, files in imports(f) for g in files} | set(attached(f)) for f in FILES}


def test_the_walk_sees_the_imports():
    # the walk must find the package's real edges, or the tests below prove nothing
    cli = ROOT / "wetclutch" / "cli" / "_simulate.py"
    assert ROOT / "wetclutch" / "cli" / "_options.py" in GRAPH[cli]
    assert ROOT / "simulate" / "__init__.py" in GRAPH[cli]
    assert ROOT / "wcdata" / "readers" / "_registry.py" in GRAPH[
        ROOT / "wcdata" / "readers" / "_delimited.py"]
    assert module_of(ROOT / "simulate" / "thermal" / "_core.py") == \
        "wetclutch.simulate.thermal._core"
    # a face's lazily attached modules are its edges too
    assert ROOT / "simulate" / "_run.py" in GRAPH[ROOT / "simulate" / "__init__.py"]


def test_no_import_cycle_between_files():
    index, low, stack, on_stack, cycles = {}, {}, [], set(), []

    def visit(v):  # Tarjan's strongly connected components
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in GRAPH[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                cycles.append(sorted(str(c.relative_to(ROOT)) for c in component))

    for v in FILES:
        if v not in index:
            visit(v)
    assert not cycles, cycles


def layering_violations(graph: dict[Path, set[Path]]) -> list[str]:
    """Imports of a higher layer (or of an internal module of a lower one)."""
    wrong = []
    for f, targets in graph.items():
        me = module_of(f)
        mine = layer_of(me)
        for g in targets:
            target = module_of(g)
            theirs = layer_of(target)
            if target == "wetclutch":   # the root holds only the version: below every layer
                continue
            if mine is None:   # the root package: nothing but the faces below it
                if not is_face(target):
                    wrong.append(f"{me} imports the internal {target}")
            elif theirs is None or theirs > mine:
                wrong.append(f"{me} imports the higher layer {target}")
            elif theirs < mine and not is_face(target):
                wrong.append(f"{me} imports {target}, an internal of a lower layer: import "
                             "its face")
    return wrong


def test_each_layer_imports_only_the_faces_of_the_layers_below():
    assert not layering_violations(GRAPH), layering_violations(GRAPH)


def test_the_layering_check_catches_a_planted_violation():
    # one edge of each kind the rule forbids, added to the real graph
    planted = {f: set(g) for f, g in GRAPH.items()}
    calibration = ROOT / "calibration" / "_run.py"
    planted[calibration] |= {ROOT / "workflows" / "_screen.py",       # a higher layer
                             ROOT / "simulate" / "_clutch.py"}        # a lower internal
    found = layering_violations(planted)
    assert any("higher layer wetclutch.workflows._screen" in w for w in found)
    assert any("wetclutch.simulate._clutch, an internal" in w for w in found)


def test_every_module_is_a_face_or_internal():
    public = [str(f.relative_to(ROOT)) for f in FILES
              if f.name not in ("__init__.py", "__main__.py") and not f.name.startswith("_")]
    assert not public, f"modules neither a face (__init__) nor internal (_name): {public}"


FACES = sorted(module_of(f) for f in FACE_FILES if module_of(f) != "wetclutch")


@pytest.mark.parametrize("face", FACES)
def test_each_face_declares_names_that_resolve(face):
    module = importlib.import_module(face)
    names = list(module.__all__)
    assert names, f"{face} declares no public API"
    assert all(not n.startswith("_") or n == "__version__" for n in names)
    missing = [n for n in names if not hasattr(module, n)]
    assert not missing, f"{face}.__all__ names what it does not have: {missing}"


def test_the_public_api_is_small():
    total = sum(len(importlib.import_module(face).__all__) for face in FACES)
    assert 100 < total <= MAX_PUBLIC_NAMES, total


def test_every_package_is_listed_for_the_wheel():
    # an unlisted package imports from a clone (editable install) but is missing from the wheel
    found = sorted(module_of(f) for f in FACE_FILES)
    assert sorted(SETUPTOOLS["packages"]) == found


def test_the_cli_holds_no_numerical_code():
    # what the commands print (_output) reads numbers off the results to format them
    for f in sorted(set((ROOT / "wetclutch" / "cli").glob("*.py"))
                    - {ROOT / "wetclutch" / "cli" / "_output.py"}):
        tree = ast.parse(f.read_text())
        imported = {a.name.split(".")[0] for n in ast.walk(tree) if isinstance(n, ast.Import)
                    for a in n.names}
        imported |= {n.module.split(".")[0] for n in ast.walk(tree)
                     if isinstance(n, ast.ImportFrom) and n.module}
        assert not imported & {"numpy", "scipy", "xarray", "pandas", "lmfit"}, f.name
        # argument conversion is float()/int() of the strings argparse gives; nothing more
        assert not re.search(r"\bnp\.|\bnumpy\b|\bxr\.|\bpd\.", f.read_text()), f.name


def _function_lengths() -> list[tuple[int, str]]:
    out = []
    for f in FILES:
        for node in ast.walk(ast.parse(f.read_text())):
            if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
                out.append((node.end_lineno - node.lineno + 1,
                            f"{f.relative_to(ROOT)}:{node.lineno} {node.name}"))
    return out


def test_functions_are_short():
    lengths = _function_lengths()
    too_long = [(n, where) for n, where in lengths if n > 100]
    commands = [(n, where) for n, where in lengths if " cmd_" in where and n > 60]
    assert not too_long, too_long
    assert not commands, commands


def test_imports_inside_functions_say_why():
    unexplained = []
    for f in FILES:
        lines = f.read_text().splitlines()
        tree = ast.parse("\n".join(lines))
        for fn in ast.walk(tree):
            if not isinstance(fn, ast.FunctionDef | ast.AsyncFunctionDef):
                continue
            for node in ast.walk(fn):
                if not isinstance(node, ast.Import | ast.ImportFrom):
                    continue
                # a comment giving the reason, on the import or the two lines above its block
                first = node.lineno - 1
                while first > 0 and lines[first - 1].strip().startswith(("from ", "import ")):
                    first -= 1
                text = "\n".join(lines[max(first - 2, 0):node.end_lineno])
                if not re.search(r"#.*(start-up time|optional dependency)", text):
                    unexplained.append(f"{f.relative_to(ROOT)}:{node.lineno}")
    assert not unexplained, unexplained


def _python(code: str, cwd: Path, python: str = sys.executable) -> subprocess.CompletedProcess:
    # -P and a folder outside the clone: the repository's folders are not on sys.path, so an
    # old top-level import cannot succeed by accident
    return subprocess.run([python, "-P", "-c", code], cwd=cwd, capture_output=True, text=True)


IMPORT_EVERYTHING = """
import importlib, sys, tomllib, pathlib
modules = {MODULES!r}
for name in modules:
    importlib.import_module(name)
old = sorted(m for m in sys.modules if m.split(".")[0] in {OLD!r})
assert not old, old
print(len(modules))
"""


def _all_modules() -> list[str]:
    return sorted(module_of(f) for f in FILES if f.name != "__main__.py")


@pytest.mark.parametrize("old", OLD_ROOTS)
def test_the_old_top_level_names_are_gone(old, tmp_path):
    done = _python(f"import {old}", tmp_path)
    assert done.returncode != 0 and "ModuleNotFoundError" in done.stderr, done.stderr
    done = _python(f"import wetclutch.{old}; print(wetclutch.{old}.__all__[:1])", tmp_path)
    assert done.returncode == 0, done.stderr


def test_every_module_imports_under_the_root_alone(tmp_path):
    done = _python(IMPORT_EVERYTHING.format(MODULES=_all_modules(), OLD=OLD_ROOTS), tmp_path)
    assert done.returncode == 0, done.stderr
    assert int(done.stdout) == len(_all_modules())


def test_the_command_line_starts_without_the_solvers(tmp_path):
    done = _python("import sys, wetclutch.cli; wetclutch.cli.build_parser(); "
                   "print(sorted(m for m in ('lmfit', 'scipy.sparse', 'papermill', "
                   "'distributed', 'matplotlib.pyplot') if m in sys.modules))", tmp_path)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "[]"


def test_the_wheel_holds_the_root_alone_and_works(tmp_path):
    # built from a copy: the build leaves its build/ folder beside the sources
    source = tmp_path / "source"
    source.mkdir()
    for name in ("pyproject.toml", "README.md", *sorted(set(FOLDERS.values()))):
        copy = shutil.copytree if (ROOT / name).is_dir() else shutil.copy
        copy(ROOT / name, source / name, **({"ignore": shutil.ignore_patterns("__pycache__")}
                                            if (ROOT / name).is_dir() else {}))
    built = subprocess.run([sys.executable, "-m", "pip", "wheel", str(source), "--no-deps",
                            "-q", "-w", str(tmp_path / "dist")], capture_output=True, text=True)
    assert built.returncode == 0, built.stderr
    wheel = next((tmp_path / "dist").glob("wetclutch-*.whl"))
    names = zipfile.ZipFile(wheel).namelist()
    assert {n.split("/")[0] for n in names} == {"wetclutch",
                                                 wheel.name.split("-py")[0] + ".dist-info"}
    # a clean environment: the wheel unpacked into its own site-packages, the dependencies
    # (only) from this one, which holds the editable install that must not be used
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(tmp_path / "env")],
                   check=True)
    python = tmp_path / "env" / "bin" / "python"
    site = Path(_python("import sysconfig; print(sysconfig.get_paths()['purelib'])", tmp_path,
                        str(python)).stdout.strip())
    zipfile.ZipFile(wheel).extractall(site)
    here = Path(inspect.getfile(importlib.import_module("numpy"))).parents[1]
    (site / "dependencies.pth").write_text(f"{here}\n")
    packages = {n.rpartition("/")[0] for n in names if n.endswith("/__init__.py")}
    data = []   # (the package holding it, its path in the package) of every data file
    for n in names:
        if n.startswith("wetclutch/") and not n.endswith(".py"):
            holder = max((p for p in packages if n.startswith(p + "/")), key=len)
            data.append((holder.replace("/", "."), n[len(holder) + 1:]))
    done = _python(IMPORT_EVERYTHING.format(MODULES=_all_modules(), OLD=OLD_ROOTS) + f"""
import wetclutch
assert wetclutch.__file__.startswith({str(site)!r}), wetclutch.__file__
from importlib import resources
for package, file in {data!r}:
    assert resources.files(package).joinpath(file).read_bytes()
from wetclutch.wcdata.readers import profiles
assert len(profiles()) >= 4
""", tmp_path, str(python))
    assert done.returncode == 0, done.stderr
    assert data, "the wheel carries no package data"


def _documented(obj) -> set[str]:
    doc = ClassDoc(obj) if isinstance(obj, type) else FunctionDoc(obj)
    return {n.strip().lstrip("*") for p in doc["Parameters"] for n in p.name.split(",")}


def test_every_public_function_documents_its_parameters():
    import warnings

    problems, count = [], 0
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for name, obj in public_api.public_objects():
            count += 1
            if not inspect.getdoc(obj):
                problems.append(f"{name}: no docstring")
                continue
            try:
                params = [p for p in inspect.signature(obj).parameters
                          if p not in ("self", "cls")]
            except (TypeError, ValueError):
                params = []
            if isinstance(obj, type) and obj.__init__ is object.__init__:
                params = []
            missing = [p for p in params if p not in _documented(obj)]
            if missing:
                problems.append(f"{name}: Parameters lacks {', '.join(missing)}")
    assert count > 100  # the walk found the faces' public names
    assert not problems, problems


# the design document and the folder beside the repository that a clone does not have (the
# names are joined here so that this file does not itself point there)
FORBIDDEN = ("DESIGN" + ".md", "/".join(("..", "shared")))


def test_no_file_refers_to_documents_a_clone_does_not_have():
    listed = subprocess.run(["git", "ls-files"], cwd=ROOT, capture_output=True, text=True)
    files = [ROOT / f for f in listed.stdout.splitlines()] if listed.returncode == 0 else \
        [f for f in ROOT.rglob("*") if ".venv" not in f.parts and "_build" not in f.parts]
    offenders = []
    for f in files:
        if f.suffix not in (".py", ".md", ".rst", ".toml", ".txt", ".ipynb", ".json", "") \
                or not f.is_file():
            continue
        text = f.read_text(errors="ignore")
        if any(name in text for name in FORBIDDEN):
            offenders.append(str(f.relative_to(ROOT)))
    assert not offenders, offenders


def _requirement_names(requirements: list[str]) -> set[str]:
    return {re.split(r"[<>=!~\[; ]", r, maxsplit=1)[0].lower().replace("_", "-")
            for r in requirements}


def test_every_import_is_a_declared_requirement():
    # an undeclared import works in this environment and fails on a fresh install
    from importlib.metadata import packages_distributions

    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    required = _requirement_names(project["dependencies"])
    optional = set().union(*map(_requirement_names, project["optional-dependencies"].values()))
    providers = packages_distributions()
    undeclared = []
    for f in FILES:
        source = f.read_text()
        tree = ast.parse(source)
        # an import under ``try: ... except ImportError`` is optional by construction
        guarded = {id(n) for t in ast.walk(tree) if isinstance(t, ast.Try)
                   and any("ImportError" in ast.unparse(h.type or ast.Name("")) for h in t.handlers)
                   for n in ast.walk(t)}
        for node in ast.walk(tree):
            if id(node) in guarded:
                continue
            if isinstance(node, ast.Import):
                names = [a.name.split(".")[0] for a in node.names]
            elif isinstance(node, ast.ImportFrom) and node.module and not node.level:
                names = [node.module.split(".")[0]]
            else:
                continue
            line = source.splitlines()[node.lineno - 1]
            for name in names:
                if name in sys.stdlib_module_names or name in ("wetclutch", "__future__"):
                    continue
                dists = {d.lower().replace("_", "-") for d in providers.get(name, [name])}
                allowed = required | (optional if "optional dependency" in line
                                      or "optional dependency" in source else set())
                if not dists & allowed:
                    undeclared.append(f"{f.relative_to(ROOT)}:{node.lineno} {name}")
    assert not undeclared, undeclared
