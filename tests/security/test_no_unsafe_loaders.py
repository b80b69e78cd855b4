"""The package never unpickles, evaluates or loads YAML unsafely: a scan of its syntax trees.

Allowed, each named here with why: ``fastpath._build`` compiles code robokin
writes itself from float literals and names; ``parse.table_from_yaml`` loads
with its strict safe loader (``_StrictLoader``, a SafeLoader subclass).
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest
import yaml

import robokin
from robokin.dh import parse

PACKAGE = Path(robokin.__file__).parent
UNSAFE_MODULES = {"pickle", "cPickle", "dill", "cloudpickle", "marshal", "shelve", "joblib"}
UNSAFE_CALLS = {"eval", "exec", "compile", "__import__"}
UNSAFE_YAML = {"load", "load_all", "unsafe_load", "unsafe_load_all", "full_load", "full_load_all"}
ALLOWED = {
    ("kinematics/fastpath.py", "_build", "exec"),
    ("kinematics/fastpath.py", "_build", "compile"),
    ("dh/parse.py", "table_from_yaml", "yaml.load"),
}
SAFE_YAML_LOADERS = {"_StrictLoader", "SafeLoader", "CSafeLoader"}
#: Modules that may import a pickle module, and why: jit.py reads numba's own cache
#: index (written by numba beside robokin's kernels, which numba itself unpickles) with
#: an Unpickler whose find_class returns an inert stand-in, so no real object is built.
ALLOWED_IMPORTS = {("jit.py", "pickle")}


def _dotted(node: ast.AST) -> str:
    if isinstance(node, ast.Name):
        return node.id
    if isinstance(node, ast.Attribute):
        return f"{_dotted(node.value)}.{node.attr}"
    return "?"


def findings(tree: ast.AST, rel: str) -> list[str]:
    """Unsafe imports and calls in one module's tree, as 'file:line: what' strings."""
    out = []
    functions = {}  # call node -> enclosing function name
    for fn in ast.walk(tree):
        if isinstance(fn, ast.FunctionDef | ast.AsyncFunctionDef):
            for node in ast.walk(fn):
                functions.setdefault(node, fn.name)
    for node in ast.walk(tree):
        if isinstance(node, ast.Import | ast.ImportFrom):
            names = [a.name for a in node.names]
            if isinstance(node, ast.ImportFrom):
                names = [node.module or ""]
            for name in names:
                if name.split(".")[0] in UNSAFE_MODULES and (rel, name) not in ALLOWED_IMPORTS:
                    out.append(f"{rel}:{node.lineno}: imports {name}")
        if not isinstance(node, ast.Call):
            continue
        name = _dotted(node.func)
        where = (rel, functions.get(node, "<module>"), name)
        keywords = {k.arg: k.value for k in node.keywords}
        if name in UNSAFE_CALLS and where not in ALLOWED:
            out.append(f"{rel}:{node.lineno}: calls {name}")
        if name.split(".")[-1] == "load" and name.split(".")[0] in {"np", "numpy"}:
            flag = keywords.get("allow_pickle")
            if not (isinstance(flag, ast.Constant) and flag.value is False):
                out.append(f"{rel}:{node.lineno}: {name} without allow_pickle=False")
        if name.startswith("yaml.") and name.split(".")[-1] in UNSAFE_YAML:
            loader = keywords.get("Loader")
            if where not in ALLOWED or _dotted(loader).split(".")[-1] not in SAFE_YAML_LOADERS:
                out.append(f"{rel}:{node.lineno}: {name} with Loader={_dotted(loader)}")
        if name.split(".")[-1] in {"UnsafeLoader", "FullLoader", "Loader", "CLoader"}:
            out.append(f"{rel}:{node.lineno}: uses {name}")
    return out


@pytest.mark.slow
def test_the_package_has_no_pickle_eval_exec_or_unsafe_yaml():
    found = []
    for path in sorted(PACKAGE.rglob("*.py")):
        rel = path.relative_to(PACKAGE).as_posix()
        found += findings(ast.parse(path.read_text(encoding="utf-8")), rel)
    assert found == []


@pytest.mark.parametrize(
    "code",
    [
        "import pickle",
        "from cloudpickle import loads",
        "def f(s):\n    return eval(s)",
        "import numpy as np\nnp.load(p)",
        "import numpy as np\nnp.load(p, allow_pickle=True)",
        "import yaml\ndef table_from_yaml(t):\n    return yaml.load(t, Loader=yaml.Loader)",
        "import yaml\nyaml.unsafe_load(t)",
        "import yaml\ndef g(t):\n    return yaml.load(t, Loader=_StrictLoader)",
    ],
)
def test_the_scan_finds_each_unsafe_form(code):
    assert findings(ast.parse(code), "x.py")


def test_the_table_loader_is_a_safe_loader():
    safe = (yaml.SafeLoader, getattr(yaml, "CSafeLoader", yaml.SafeLoader))
    assert issubclass(parse._StrictLoader, safe)
    with pytest.raises(yaml.YAMLError):
        yaml.load("!!python/object/apply:os.system ['true']", Loader=parse._StrictLoader)  # noqa: S506
