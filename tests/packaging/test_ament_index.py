"""The install space of `colcon build` (tests/colcon_package.sh), seen the
way the ROS 2 command line sees it, through ament_index_python:
`ros2 run adaptive_los <exe>` looks for an executable file in
<prefix>/lib/adaptive_los, `ros2 launch adaptive_los <file>` for exactly
one file of that name under share/adaptive_los."""

import os
import re
import subprocess
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

PACKAGE = "adaptive_los"
REPO = Path(os.environ.get("ADAPTIVE_LOS_REPO", Path(__file__).resolve().parents[2]))

pytestmark = pytest.mark.skipif(
    PACKAGE not in os.environ.get("AMENT_PREFIX_PATH", ""),
    reason="run by tests/colcon_package.sh on a colcon install space",
)


def executables():
    """What `ros2 run` lists for the package (ros2pkg's get_executable_paths)."""
    from ament_index_python.packages import get_package_prefix

    base = Path(get_package_prefix(PACKAGE)) / "lib" / PACKAGE
    found = {}
    for dirpath, _, files in os.walk(base):
        for f in files:
            p = Path(dirpath) / f
            if os.access(p, os.X_OK):
                found[f] = p
    return found


def launch_file(name):
    """What `ros2 launch` opens (ros2launch's get_share_file_path_from_package)."""
    from ament_index_python.packages import get_package_share_directory

    share = get_package_share_directory(PACKAGE)
    matches = [Path(d) / name for d, _, files in os.walk(share) if name in files]
    assert len(matches) == 1, f"{name}: {matches}"
    return matches[0]


def test_the_package_is_in_the_ament_index():
    from ament_index_python import get_resource

    _, prefix = get_resource("packages", PACKAGE)
    assert Path(prefix) == Path(os.environ["AMENT_PREFIX_PATH"])


@pytest.mark.parametrize("exe", ["guidance_node", "vessel_sim_node"])
def test_ros2_run_finds_the_nodes(exe):
    path = executables().get(exe)
    assert path is not None, f"ros2 run would not find {exe}: {sorted(executables())}"
    version = re.search(r'^version = "(.+)"', (REPO / "Cargo.toml").read_text(), re.M).group(1)
    out = subprocess.run([str(path), "--version"], capture_output=True, text=True, timeout=10)
    assert (out.returncode, out.stdout) == (0, f"{exe} {version}\n"), out


@pytest.mark.parametrize("name", sorted(p.name for p in (REPO / "launch_scripts").glob("*.launch.py")))
def test_ros2_launch_finds_the_launch_files(name):
    assert launch_file(name).read_text() == (REPO / "launch_scripts" / name).read_text()


@pytest.mark.parametrize("name", ["guidance_node.yaml", "vessel_sim_node.yaml", "topics.yaml"])
def test_the_parameter_files_are_installed(name):
    from ament_index_python.packages import get_package_share_directory

    installed = Path(get_package_share_directory(PACKAGE)) / "msg_config" / name
    assert installed.read_text() == (REPO / "msg_config" / name).read_text()


def test_package_xml_is_format_3_ament_cargo_with_the_message_packages():
    from ament_index_python.packages import get_package_share_directory

    root = ET.parse(Path(get_package_share_directory(PACKAGE)) / "package.xml").getroot()
    assert root.get("format") == "3"
    assert root.findtext("name") == PACKAGE
    version = re.search(r'^version = "(.+)"', (REPO / "Cargo.toml").read_text(), re.M).group(1)
    assert root.findtext("version") == version, "package.xml and Cargo.toml versions differ"
    assert root.findtext("export/build_type") == "ament_cargo"
    depends = {e.text for e in root.findall("exec_depend")}
    # Every message package of the topic table, and what the launch files use.
    topics = (Path(__file__).resolve().parents[2] / "msg_config" / "topics.yaml").read_text()
    used = set(re.findall(r"type: (\w+)/msg/", topics))
    assert {"sensor_msgs", "nav_msgs", "geometry_msgs"} <= used, used
    for pkg in sorted(used | {"rcl_interfaces", "lifecycle_msgs", "launch_ros"}):
        assert pkg in depends, pkg
