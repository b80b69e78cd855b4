"""Declared interfaces only: no getattr(robot, ...) hedges, no reaches into private state.

The robot's interface is :class:`robokin.kinematics.robot.RobotModel`'s public
attributes (``source``, ``table``, ``joint_names``, ``lower``, ``closure`` ...);
the viewer's objects publish what their users need (``ArmView.valid``,
``ArmView.scales``, ``ViewerServer.loop``, ``ViewerServer.jog_worker``).
Read from the syntax tree of every module, without importing anything.
"""

from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1] / "robokin"
#: Private attributes read on purpose on another object: (module path, attribute) -> reason.
EXCEPTIONS = {
    ("kinematics/fastpath.py", "_fid_of"): "the fast paths are RobotModel's own, built with it",
    ("parallel/worker.py", "_exit"): "os._exit: how a forked worker leaves without cleanup",
    ("cli/main.py", "_exit"): "os._exit: a process that killed its worker pool leaves at once",
    ("cli/main.py", "_actions"): "argparse has no public list of a parser's actions",
    ("cli/main.py", "_SubParsersAction"): "argparse's subcommand action has no public name",
    ("kernel_cache.py", "_locator_classes"): "numba's cache impl has no public locator list",
    ("kernel_arrays.py", "_getvalue"): "numba's array struct proxies give their value so (as in"
    " numba's own intrinsics)",
}
ROBOT_NAMES = {"robot", "arm", "model"}


def _modules():
    for path in sorted(ROOT.rglob("*.py")):
        yield path.relative_to(ROOT).as_posix(), ast.parse(path.read_text(), str(path))


def _is_robot(node: ast.AST) -> bool:
    """``robot``, ``self.robot``, ``arm.robot`` ..."""
    if isinstance(node, ast.Name):
        return node.id in ROBOT_NAMES
    return isinstance(node, ast.Attribute) and node.attr in ROBOT_NAMES


def getattr_hedges(rel: str, tree: ast.AST) -> list[str]:
    return [
        f"{rel}:{node.lineno}: {ast.unparse(node)}"
        for node in ast.walk(tree)
        if isinstance(node, ast.Call)
        and isinstance(node.func, ast.Name)
        and node.func.id in ("getattr", "hasattr")
        and node.args
        and _is_robot(node.args[0])
    ]


def private_reaches(rel: str, tree: ast.AST) -> list[str]:
    """``other._name`` where ``_name`` is not defined in this module (not its own state)."""
    own = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name):
            if node.value.id in ("self", "cls"):
                own.add(node.attr)
        if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef | ast.ClassDef):
            own.add(node.name)
    out = []
    for node in ast.walk(tree):
        if not isinstance(node, ast.Attribute):
            continue
        name = node.attr
        if not name.startswith("_") or name.startswith("__") or name in own:
            continue
        if isinstance(node.value, ast.Name) and node.value.id in ("self", "cls"):
            continue
        if (rel, name) not in EXCEPTIONS:
            out.append(f"{rel}:{node.lineno}: {ast.unparse(node)}")
    return out


def test_no_getattr_hedges_on_the_robot():
    bad = [hit for rel, tree in _modules() for hit in getattr_hedges(rel, tree)]
    assert not bad, "\n".join(bad)


def test_no_module_reads_another_objects_private_state():
    bad = [hit for rel, tree in _modules() for hit in private_reaches(rel, tree)]
    assert not bad, "\n".join(bad)


def test_the_checks_find_what_they_look_for():
    source = (
        "class A:\n"
        "    def f(self, robot, server, arm):\n"
        "        self._mine = 1\n"
        "        getattr(robot, 'table', None)\n"
        "        hasattr(self.robot, 'ik_batch')\n"
        "        return server._loop, arm._scales, self._mine, server._mine\n"
    )
    tree = ast.parse(source)
    assert [h.split(": ", 1)[1] for h in getattr_hedges("m.py", tree)] == [
        "getattr(robot, 'table', None)",
        "hasattr(self.robot, 'ik_batch')",
    ]
    assert sorted(h.split(": ", 1)[1] for h in private_reaches("m.py", tree)) == [
        "arm._scales",
        "server._loop",
    ]
