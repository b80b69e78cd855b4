"""ROS 2 description package: package.xml, the xacro as source of truth, the launch file."""

from __future__ import annotations

import ast
import importlib.util
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

import robokin
from robokin import catalog
from robokin.description.urdf import urdf_from_table
from robokin.export import export

catkin_pkg = pytest.importorskip("catkin_pkg.package", reason="catkin_pkg is in robokin[test]")


@pytest.fixture(scope="module")
def package(tmp_path_factory):
    folder = tmp_path_factory.mktemp("ros2")
    robot = robokin.load("parallelogram")
    written = export(robot, "ros2", folder / "parallelogram_description")
    return folder / "parallelogram_description", robot, written


def launch_dependencies(path: Path) -> set[str]:
    """ROS packages a launch file uses: its imports, Node(package=...) and the xacro command."""
    tree = ast.parse(path.read_text())
    used = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.module:
            used.add(node.module.split(".")[0])
        elif isinstance(node, ast.Import):
            used.update(alias.name.split(".")[0] for alias in node.names)
        elif isinstance(node, ast.keyword) and node.arg == "package":
            used.add(ast.literal_eval(node.value))
        elif isinstance(node, ast.Constant) and isinstance(node.value, str):
            if node.value.strip() == "xacro":
                used.add("xacro")
    return used


def test_package_xml_parses_and_declares_the_launch_dependencies(package):
    folder, _, written = package
    pkg = catkin_pkg.parse_package(str(folder / "package.xml"))
    pkg.validate()
    assert pkg.name == "parallelogram_description"
    assert pkg.package_format == 3
    assert [d.name for d in pkg.buildtool_depends] == ["ament_cmake"]
    assert pkg.get_build_type() == "ament_cmake"
    declared = {d.name for d in pkg.exec_depends}
    used = launch_dependencies(folder / "launch" / "display.launch.py")
    assert {"launch", "launch_ros", "robot_state_publisher", "rviz2", "xacro"} <= used
    assert used <= declared, used - declared
    assert all(path.is_file() for path in written)


def test_cmakelists_installs_every_folder(package):
    folder, _, _ = package
    text = (folder / "CMakeLists.txt").read_text()
    assert "find_package(ament_cmake REQUIRED)" in text and "ament_package()" in text
    assert "project(parallelogram_description)" in text
    for sub in ("urdf", "xacro", "meshes", "launch", "rviz"):
        assert f" {sub}" in text.split("DIRECTORY", 1)[1].split("DESTINATION")[0]
        assert (folder / sub).is_dir() and any((folder / sub).iterdir())


def test_xacro_on_the_package_xacro_gives_its_urdf_byte_for_byte(package):
    folder, robot, _ = package
    command = shutil.which("xacro", path=str(Path(sys.executable).parent))
    assert command, "the xacro command is installed with the xacro package"
    done = subprocess.run(
        [command, "xacro/parallelogram.urdf.xacro"],
        cwd=folder,
        capture_output=True,
        check=True,
        timeout=120,
    )
    urdf = (folder / "urdf" / "parallelogram.urdf").read_bytes()
    assert done.stdout == urdf
    # and it is robokin's URDF of the arm, once xacro's banner comment is set aside
    banner = [line for line in urdf.decode().splitlines() if line.startswith("<!-- ")][:4]
    body = "\n".join(line for line in urdf.decode().splitlines() if line not in banner)
    assert body == urdf_from_table(robot.table).rstrip("\n")


def test_launch_file_is_python_that_builds_a_launch_description(package):
    folder, _, _ = package
    path = folder / "launch" / "display.launch.py"
    compile(path.read_text(), str(path), "exec")
    if importlib.util.find_spec("launch") is None or importlib.util.find_spec("launch_ros") is None:
        pytest.skip("the ROS 2 'launch' and 'launch_ros' modules are not installed here")
    spec = importlib.util.spec_from_file_location("display_launch", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    from launch import LaunchDescription

    assert isinstance(module.generate_launch_description(), LaunchDescription)


def test_rviz_config_and_closed_chain_note(package):
    folder, _, _ = package
    yaml = pytest.importorskip("yaml")
    rviz = yaml.safe_load((folder / "rviz" / "display.rviz").read_text())
    manager = rviz["Visualization Manager"]
    assert manager["Global Options"]["Fixed Frame"] == "base_link"
    assert "rviz_default_plugins/RobotModel" in [d["Class"] for d in manager["Displays"]]
    readme = (folder / "README.md").read_text()
    assert "URDF cannot close the loop" in readme and "joint_2, joint_3" in readme


@pytest.mark.slow
def test_open_chain_package_has_no_loop_note(tmp_path):
    export(robokin.load("ur5"), "ros2", tmp_path / "ur5_description")
    assert "loop" not in (tmp_path / "ur5_description" / "README.md").read_text()


@pytest.mark.slow
@pytest.mark.parametrize("name", catalog.names())
def test_every_catalog_arm_package_reproduces_its_urdf(name, tmp_path):
    folder = tmp_path / f"{name}_description"
    export(robokin.load(name), "ros2", folder)
    pkg = catkin_pkg.parse_package(str(folder / "package.xml"))
    pkg.validate()
    command = shutil.which("xacro", path=str(Path(sys.executable).parent))
    done = subprocess.run(
        [command, f"xacro/{name}.urdf.xacro"], cwd=folder, capture_output=True, check=True
    )
    assert done.stdout == (folder / "urdf" / f"{name}.urdf").read_bytes()


def test_launch_file_runs_against_stand_in_launch_modules(package, monkeypatch):
    """Not ROS 2: recording stand-ins for the launch API, so the function body runs here.

    Shows that generate_launch_description() executes (no NameError, the names it
    imports exist in the API it expects) and what it starts; the real
    LaunchDescription is built by the test above where ROS 2 is installed.
    """
    import types

    class Recorder:
        def __init__(self, *args, **kwargs):
            self.args, self.kwargs = args, kwargs

    api = {
        "launch": ["LaunchDescription"],
        "launch.actions": ["DeclareLaunchArgument"],
        "launch.conditions": ["IfCondition", "UnlessCondition"],
        "launch.substitutions": ["Command", "LaunchConfiguration", "PathJoinSubstitution"],
        "launch_ros.actions": ["Node"],
        "launch_ros.parameter_descriptions": ["ParameterValue"],
        "launch_ros.substitutions": ["FindPackageShare"],
    }
    for module_name in ["launch_ros", *api]:
        module = types.ModuleType(module_name)
        for attr in api.get(module_name, []):
            setattr(module, attr, type(attr, (Recorder,), {}))
        monkeypatch.setitem(sys.modules, module_name, module)
    folder, _, _ = package
    path = folder / "launch" / "display.launch.py"
    spec = importlib.util.spec_from_file_location("display_launch_standin", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    description = module.generate_launch_description()
    assert type(description).__name__ == "LaunchDescription"
    nodes = [a for a in description.args[0] if type(a).__name__ == "Node"]
    assert sorted(n.kwargs["package"] for n in nodes) == [
        "joint_state_publisher",
        "joint_state_publisher_gui",
        "robot_state_publisher",
        "rviz2",
    ]
    rsp = next(n for n in nodes if n.kwargs["package"] == "robot_state_publisher")
    command = rsp.kwargs["parameters"][0]["robot_description"].args[0]
    assert command.args[0][0] == "xacro "
    share = command.args[0][1].args[0][0]
    assert share.args == ("parallelogram_description",)
