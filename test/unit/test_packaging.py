"""The catkin package is complete and consistent: manifest, CMakeLists, messages, nodes, launch files.

None of these tests needs a ROS master or a built workspace.
"""
from __future__ import annotations

import os
import re
import subprocess
import sys
import xml.etree.ElementTree as ElementTree

import pytest

from ros_fixtures import PACKAGE, REPO_ROOT, SRC_DIR

CMAKELISTS = (REPO_ROOT / "CMakeLists.txt").read_text()
MSG_FILES = sorted(p.name for p in (REPO_ROOT / "msg").glob("*.msg"))
SRV_FILES = sorted(p.name for p in (REPO_ROOT / "srv").glob("*.srv"))
NODE_FILES = sorted(p for p in (REPO_ROOT / "nodes").glob("*") if p.is_file())
LAUNCH_FILES = sorted((REPO_ROOT / "launch").glob("*.launch")) + sorted((REPO_ROOT / "launch").glob("*.xml"))

# The core must stay importable without ROS (STYLE.md, "Core without ROS").
CORE_PACKAGES = ["drl_nav", "drl_nav.config", "drl_nav.sim", "drl_nav.env", "drl_nav.agents", "drl_nav.eval",
                 "drl_nav.eval.suites.barn", "drl_nav.eval.suites.generalization"]  # suites load on demand
ROS_MODULE_PREFIXES = ("rospy", "roslib", "rosgraph", "genpy", "tf2_ros", "drl_nav.ros", "drl_nav.msg",
                       "drl_nav.srv")

# argv: the ROS prefixes (a tuple literal), then the modules to import; prints the ROS modules loaded.
IMPORT_AND_LIST_ROS_MODULES = """
import ast, importlib, sys
prefixes = ast.literal_eval(sys.argv[1])
for module in sys.argv[2:]:
    importlib.import_module(module)
for name in sorted(sys.modules):
    if name.startswith(prefixes) or name.split(".")[0].endswith(("_msgs", "_srvs")):
        print(name)
"""


def cmake_call_arguments(command: str) -> list:
    """Whitespace-separated arguments of every ``command(...)`` call in CMakeLists.txt."""
    calls = re.findall(r"^\s*%s\s*\((.*?)\)" % re.escape(command), CMAKELISTS, flags=re.S | re.M)
    return [arg for call in calls for arg in re.sub(r"#.*", "", call).split()]


@pytest.fixture(scope="module")
def manifest():
    package = pytest.importorskip("catkin_pkg.package")
    parsed = package.parse_package(str(REPO_ROOT))
    parsed.validate()
    return parsed


def names(dependencies) -> set:
    return {dependency.name for dependency in dependencies}


def test_manifest_is_format_3_named_drl_nav(manifest):
    assert manifest.package_format == 3
    assert manifest.name == PACKAGE


def test_manifest_declares_build_dependencies(manifest):
    assert names(manifest.buildtool_depends) == {"catkin"}
    assert {"message_generation", "std_msgs", "geometry_msgs"} <= names(manifest.build_depends)


def test_manifest_declares_runtime_dependencies(manifest):
    expected = {
        "message_runtime", "rospy", "std_msgs", "sensor_msgs", "nav_msgs", "geometry_msgs",
        "visualization_msgs", "std_srvs", "rosgraph_msgs", "tf2_ros", "rosbag", "rviz",
        "python3-numpy", "python3-yaml", "python3-opencv", "python3-torch",
    }
    assert expected <= names(manifest.exec_depends)
    assert "rostest" in names(manifest.test_depends)


# The rosdep key of each Python library the code imports (rosbags, tensorboard, gymnasium and ray have none:
# requirements.txt installs them); ROS packages are their own keys.
ROSDEP_KEYS = {"numpy": "python3-numpy", "yaml": "python3-yaml", "cv2": "python3-opencv", "torch": "python3-torch",
               "matplotlib": "python3-matplotlib"}
ROS_PACKAGES = ("rospy", "rosgraph", "roslaunch", "tf2_ros", "rosbag")


def imported_top_level_modules() -> set:
    """The top-level names that src/drl_nav and nodes/ import, anywhere in a file (also inside functions)."""
    files = list((SRC_DIR / "drl_nav").rglob("*.py")) + NODE_FILES
    found = set()
    for path in files:
        for match in re.finditer(r"^\s*(?:import|from)\s+([A-Za-z_][A-Za-z0-9_]*)", path.read_text(), re.M):
            found.add(match.group(1))
    return found


def test_manifest_declares_every_imported_ros_package_and_library(manifest):
    imported = imported_top_level_modules()
    needed = {ROSDEP_KEYS[m] for m in imported if m in ROSDEP_KEYS}
    needed |= {m for m in imported if m in ROS_PACKAGES or m.endswith(("_msgs", "_srvs"))}
    declared = names(manifest.exec_depends) | names(manifest.build_export_depends)
    assert {"rospy", "rosgraph", "python3-matplotlib", "sensor_msgs"} <= needed  # the scan sees them
    assert sorted(needed - declared) == []


def test_message_dependencies_are_exported(manifest):
    exported = cmake_call_arguments("catkin_package")
    assert {"message_runtime", "std_msgs", "geometry_msgs"} <= set(exported)
    assert {"std_msgs", "geometry_msgs"} <= set(cmake_call_arguments("generate_messages"))


def test_cmakelists_lists_every_message_file():
    assert MSG_FILES, "msg/ is empty"
    listed = [arg for arg in cmake_call_arguments("add_message_files") if arg != "FILES"]
    assert sorted(listed) == MSG_FILES


def test_cmakelists_lists_every_service_file():
    assert SRV_FILES, "srv/ is empty"
    listed = [arg for arg in cmake_call_arguments("add_service_files") if arg != "FILES"]
    assert sorted(listed) == SRV_FILES


def test_cmakelists_installs_every_node():
    arguments = cmake_call_arguments("catkin_install_python")
    programs = arguments[arguments.index("PROGRAMS") + 1:arguments.index("DESTINATION")]
    assert sorted(programs) == sorted("nodes/%s" % node.name for node in NODE_FILES)


def test_message_files_parse():
    msg_loader = pytest.importorskip("genmsg.msg_loader")
    context = msg_loader.MsgContext.create_default()
    for name in MSG_FILES:
        full_name = "%s/%s" % (PACKAGE, name[: -len(".msg")])
        spec = msg_loader.load_msg_from_file(context, str(REPO_ROOT / "msg" / name), full_name)
        assert spec.names, name
    for name in SRV_FILES:
        full_name = "%s/%s" % (PACKAGE, name[: -len(".srv")])
        spec = msg_loader.load_srv_from_file(context, str(REPO_ROOT / "srv" / name), full_name)
        assert spec.request.names and spec.response.names, name


@pytest.mark.parametrize("node", NODE_FILES, ids=[node.name for node in NODE_FILES])
def test_node_is_a_thin_executable(node):
    """Each node is ``#!/usr/bin/env python3`` plus an import of ``main`` from drl_nav and its call."""
    assert os.access(str(node), os.X_OK), "%s is not executable (chmod +x)" % node.name
    lines = node.read_text().splitlines()
    assert lines[0] == "#!/usr/bin/env python3"
    code = [line for line in lines[1:] if line.strip() and not line.lstrip().startswith("#")]
    assert len(code) <= 2, "%s holds code; move it into drl_nav.ros and call main()" % node.name
    assert re.search(r"from drl_nav\.[\w.]+ import main", "\n".join(code)), code
    assert "main()" in code[-1], code


def test_every_python_directory_is_a_package():
    """setup.py finds packages by their __init__.py; a directory without one is not installed."""
    missing = [
        str(directory.relative_to(SRC_DIR))
        for directory in [SRC_DIR / PACKAGE] + sorted((SRC_DIR / PACKAGE).rglob("*"))
        if directory.is_dir() and directory.name != "__pycache__" and any(directory.glob("*.py"))
        and not (directory / "__init__.py").is_file()
    ]
    assert not missing, "no __init__.py in %s" % ", ".join(missing)


@pytest.mark.skipif(not LAUNCH_FILES, reason="no launch files yet")
@pytest.mark.parametrize("launch_file", LAUNCH_FILES, ids=[path.name for path in LAUNCH_FILES])
def test_launch_arguments_are_documented(launch_file):
    """Every argument a user can set (no ``value=``) carries a ``doc=``, shown by ``roslaunch --ros-args``."""
    root = ElementTree.parse(str(launch_file)).getroot()
    undocumented = [
        arg.get("name") for arg in root.iter("arg")
        if arg.get("value") is None and not (arg.get("doc") or "").strip()
    ]
    assert not undocumented, "%s: <arg> without doc: %s" % (launch_file.name, ", ".join(undocumented))


def test_core_imports_without_ros():
    """In a fresh interpreter, importing the core loads neither rospy nor any message module."""
    module_paths = {module: SRC_DIR.joinpath(*module.split(".")) for module in CORE_PACKAGES}
    present = [
        module for module, path in module_paths.items() if path.is_dir() or path.with_suffix(".py").is_file()
    ]
    env = dict(os.environ)
    # After any sourced devel space, as in conftest.py.
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [env.get("PYTHONPATH"), str(SRC_DIR)]))
    result = subprocess.run(
        [sys.executable, "-c", IMPORT_AND_LIST_ROS_MODULES, repr(ROS_MODULE_PREFIXES)] + present,
        env=env, capture_output=True, text=True, timeout=120,
    )
    assert result.returncode == 0, result.stderr
    loaded = result.stdout.split()
    assert not loaded, "importing %s loaded ROS modules: %s" % (", ".join(present), ", ".join(loaded))


def test_torch_is_pinned_to_the_cpu_wheel():
    """Only exactly torch==2.13.0 resolves to the CPU build; any other pin pulls a multi-GB CUDA build."""
    pins = [line.split("#")[0].strip() for line in (REPO_ROOT / "requirements.txt").read_text().splitlines()]
    assert "torch==2.13.0" in pins


def test_ci_entry_point_runs_make_test():
    ci_run = REPO_ROOT / ".ci" / "run"
    assert os.access(str(ci_run), os.X_OK)
    assert "make test" in ci_run.read_text()
