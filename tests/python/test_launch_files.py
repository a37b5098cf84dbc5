"""The launch files, without `ros2 launch` (no wheel on PyPI): each is
imported against the stand-in `launch` / `launch_ros` modules of
launch_stubs/ (unless the real ones are installed), its description built
and checked (every launch argument used is declared, every executable,
parameter file, parameter and remapped topic exists), and resolved to the
command lines launch_ros would run, which are then run: the nodes come up
under the launch arguments' namespace with their parameters.

The ament index side (that `ros2 launch adaptive_los ...` finds the files
in share/adaptive_los) is checked by tests/colcon_package.sh.
"""

import importlib.util
import sys
from pathlib import Path

import pytest
import yaml

from conftest import REPO, RustNode
from node_harness import RosSession, node_env, guidance_bin, sim_bin, UP_PATTERN

STUBS = Path(__file__).resolve().parent / "launch_stubs"
LAUNCH_DIR = REPO / "launch_scripts"
LAUNCH_FILES = sorted(LAUNCH_DIR.glob("*.launch.py"))
DOMAIN = 47

if importlib.util.find_spec("launch_ros") is None:
    sys.path.insert(0, str(STUBS))
import launch  # noqa: E402
from launch.actions import DeclareLaunchArgument, OpaqueFunction  # noqa: E402
from launch_ros.actions import Node  # noqa: E402

REAL_LAUNCH = not hasattr(launch, "perform")
pytestmark = pytest.mark.skipif(REAL_LAUNCH, reason="real launch installed: use ros2 launch itself")

# What each executable is, from the repository's own tables.
PARAM_FILES = {"guidance_node": "guidance_node.yaml", "vessel_sim_node": "vessel_sim_node.yaml"}
TOPIC_KEYS = {"guidance_node": "guidance_node", "vessel_sim_node": "vessel_sim_node"}
DEFAULT_NAMES = {"guidance_node": "los_guidance", "vessel_sim_node": "vessel_sim"}


def node_parameters(executable):
    doc = yaml.safe_load((REPO / "msg_config" / PARAM_FILES[executable]).read_text())
    (section,) = doc.values()
    return set(section["ros__parameters"])


def node_topics(executable):
    doc = yaml.safe_load((REPO / "msg_config" / "topics.yaml").read_text())[TOPIC_KEYS[executable]]
    return set(doc["subscribes"]) | set(doc["publishes"])


def load(path):
    spec = importlib.util.spec_from_file_location(path.name.replace(".", "_"), path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module.generate_launch_description()


def resolve(description, overrides=None):
    """The launch arguments (defaults performed in order, then `overrides`)
    and the nodes of a description."""
    ctx = launch.LaunchContext({"adaptive_los": str(REPO)})
    args = [e for e in description.entities if isinstance(e, DeclareLaunchArgument)]
    overrides = dict(overrides or {})
    unknown = set(overrides) - {a.name for a in args}
    assert not unknown, f"no such launch arguments: {unknown}"
    for a in args:
        value = overrides.get(a.name)
        ctx.launch_configurations[a.name] = value if value is not None else launch.perform(a.default_value, ctx)
    # An OpaqueFunction's actions exist once the arguments are known.
    entities = []
    for e in description.entities:
        entities += e.execute(ctx) if isinstance(e, OpaqueFunction) else [e]
    nodes = [e for e in entities if isinstance(e, Node)]
    return ctx, args, nodes


def binary(executable):
    return {"guidance_node": guidance_bin, "vessel_sim_node": sim_bin}[executable]()


@pytest.mark.parametrize("path", LAUNCH_FILES, ids=lambda p: p.name)
def test_description_is_complete_and_consistent(path):
    description = load(path)
    ctx, args, nodes = resolve(description)
    assert nodes, f"{path.name} starts no node"
    assert all(a.description for a in args), [a.name for a in args if not a.description]
    for node in nodes:
        assert node.package == "adaptive_los"
        assert node.executable in PARAM_FILES, node.executable
        assert node.name == DEFAULT_NAMES[node.executable], "the parameter files are keyed by this name"
        # Performing the command line performs every substitution: a
        # misspelt launch argument is a KeyError here.
        cmd = node.command(ctx, node.executable)
        files = [cmd[i + 1] for i, a in enumerate(cmd) if a == "--params-file"]
        for f in files:
            assert Path(f).is_file(), f"{path.name}: {f} does not exist"
        declared = node_parameters(node.executable)
        for p in node.parameters:
            if isinstance(p, dict):
                assert set(p) <= declared, f"{path.name}: {set(p) - declared} are not parameters of {node.executable}"
        topics = node_topics(node.executable)
        for src, _ in node.remappings:
            assert launch.perform(src, ctx) in topics, f"{path.name}: {src} is no topic of {node.executable}"


def test_closed_loop_defaults_follow_time_scale():
    ctx, _, _ = resolve(load(LAUNCH_DIR / "closed_loop.launch.py"))
    assert ctx.launch_configurations["use_sim_time"] == "false"
    ctx, _, _ = resolve(load(LAUNCH_DIR / "closed_loop.launch.py"), {"time_scale": "10.0"})
    assert ctx.launch_configurations["use_sim_time"] == "true"


@pytest.fixture(scope="module")
def session():
    s = RosSession(DOMAIN, "py_launch_check")
    yield s
    s.close()


def start(node, ctx):
    cmd = node.command(ctx, binary(node.executable))
    return RustNode(cmd, env=node_env(DOMAIN), ready_pattern=UP_PATTERN)


def test_closed_loop_launch_runs_both_nodes_in_the_namespace_on_sim_time(session):
    ctx, _, nodes = resolve(load(LAUNCH_DIR / "closed_loop.launch.py"),
                            {"namespace": "boat7", "time_scale": "10.0"})
    running = []
    try:
        for n in nodes:
            running.append(start(n, ctx))
        assert sorted(r.fqn for r in running) == ["/boat7/los_guidance", "/boat7/vessel_sim"]
        got = session.get_parameters("/boat7/los_guidance", ["use_sim_time", "lookahead_m"])
        assert got == {"use_sim_time": True, "lookahead_m": 50.0}
        assert session.get_parameters("/boat7/vessel_sim", ["time_scale"]) == {"time_scale": 10.0}
        from geometry_msgs.msg import Vector3Stamped

        seen = []
        sub = session.node.create_subscription(Vector3Stamped, "/boat7/guidance/tracking_error", seen.append, 10)
        # Sim time runs 10x: 5 simulated seconds well within 5 wall seconds.
        session.spin_until(lambda: seen and seen[-1].header.stamp.sec >= 5, timeout=15.0,
                           what="tracking_error at 5 s of sim time under /boat7")
        session.node.destroy_subscription(sub)
    finally:
        for r in running:
            r.stop()


def test_guidance_launch_remaps_and_waits_for_a_lifecycle_manager(session):
    from lifecycle_msgs.srv import GetState

    ctx, _, (node,) = resolve(load(LAUNCH_DIR / "guidance.launch.py"),
                              {"namespace": "boat8", "autostart": "false", "position_topic": "nav/ned_position",
                               "heading_ref_topic": "/autopilot/psi_ref"})
    g = start(node, ctx)
    try:
        assert g.fqn == "/boat8/los_guidance"
        state = session.call(GetState, "/boat8/los_guidance/get_state", GetState.Request()).current_state
        assert (state.id, state.label) == (1, "unconfigured")
        session.spin_until(
            lambda: dict(session.node.get_topic_names_and_types()).get("/autopilot/psi_ref"),
            timeout=10.0, what="/autopilot/psi_ref in the graph")
        topics = dict(session.node.get_topic_names_and_types())
        assert "/boat8/nav/ned_position" in topics and "/boat8/nav/position" not in topics
        assert "/boat8/guidance/heading_ref" not in topics
        assert session.get_parameters("/boat8/los_guidance", ["autostart"]) == {"autostart": False}
    finally:
        g.stop()


def test_guidance_launch_sets_only_the_parameters_it_is_given():
    """No params_file: the node's defaults (no mission); pose_input and
    output_frame reach the node only when given, so a params file's own
    values are not overridden by the launch file's defaults."""
    ctx, _, (node,) = resolve(load(LAUNCH_DIR / "guidance.launch.py"))
    files = [p for p in node.parameters if not isinstance(p, dict)]
    (given,) = [p for p in node.parameters if isinstance(p, dict)]
    assert files == [] and set(given) == {"use_sim_time", "autostart"}
    ctx, _, (node,) = resolve(load(LAUNCH_DIR / "guidance.launch.py"),
                              {"pose_input": "navsatfix", "fix_topic": "/gps/fix", "imu_topic": "/imu/data"})
    (given,) = [p for p in node.parameters if isinstance(p, dict)]
    assert set(given) == {"use_sim_time", "autostart", "pose_input"}
    assert launch.perform(given["pose_input"], ctx) == "navsatfix"
    remaps = {launch.perform(a, ctx): launch.perform(b, ctx) for a, b in node.remappings}
    assert remaps["nav/fix"] == "/gps/fix" and remaps["nav/imu"] == "/imu/data"
