"""The README's "Your boat in 5 minutes", as written: its commands are
read out of README.md (the blocks after `<!-- recipe: NAME -->`) and run.

- `guidance`: the node's command line, run as it stands from the
  repository root (only `target/release/guidance_node` becomes the binary
  under test);
- `launch`: the `ros2 launch` line, resolved through the launch file
  (tests/python/launch_stubs without `ros2 launch`), must give the node the
  same namespace, parameters file, parameters and remaps;
- `mission`: the rclpy script, run as its own process;

and an independent REP 105 boat in rclpy closes the loop: ENU `map`
odometry, a `base_link` (FLU) through-the-water twist, a first-order
surge capped at its top speed and a heading that turns at 15 deg/s at
most, in a 0.4 m/s current. It steps in lockstep with the node (each
step's answer steers the next), on its own time base.
"""

import math
import re
import shlex
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pytest
import yaml

from conftest import REPO, RustNode
from node_harness import UP_PATTERN, RosSession, diag_values, guidance_bin, latched_qos, node_env, time_msg

DOMAIN = 64
README = REPO / "README.md"
DT_S = 0.1
TOP_SPEED = 3.0  # m/s through the water
SURGE_TAU_S = 1.0
YAW_RATE_MAX = math.radians(15.0)
HEADING_TAU_S = 1.0
# 0.4 m/s toward 120 deg (NED, clockwise from North): ENU yaw -30 deg.
CURRENT_SPEED = 0.4
CURRENT_YAW_ENU = math.radians(90.0 - 120.0)
CURRENT_ENU = (CURRENT_SPEED * math.cos(CURRENT_YAW_ENU), CURRENT_SPEED * math.sin(CURRENT_YAW_ENU))
START = (-5.0, -10.0, 0.0)  # x East, y North (m), ENU yaw (rad): facing East
MAX_STEPS = 4000


def recipe(name):
    """The fenced block after `<!-- recipe: name -->` in README.md."""
    text = README.read_text()
    m = re.search(r"<!-- recipe: " + re.escape(name) + r" -->\s*```\w*\n(.*?)```", text, re.S)
    assert m, f"README.md has no recipe block {name!r}"
    return m.group(1)


def shell_words(block):
    return shlex.split(block.replace("\\\n", " "))


def ros_args(words):
    """(namespace, params files, {param: value}, {from: to}) of a node
    command line's --ros-args."""
    ns, files, params, remaps = None, [], {}, {}
    it = iter(words[words.index("--ros-args") + 1:])
    for w in it:
        if w == "--params-file":
            files.append(next(it))
        elif w == "-p":
            k, v = next(it).split(":=", 1)
            params[k] = yaml.safe_load(v)
        elif w == "-r":
            k, v = next(it).split(":=", 1)
            if k == "__ns":
                ns = v
            elif k != "__node":
                remaps[k] = v
        elif w == "--log-level":
            next(it)
    return ns, files, params, remaps


def test_the_launch_line_starts_the_node_the_command_line_starts():
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    from test_launch_files import LAUNCH_DIR, load, resolve

    # The package's share folder, as the shell would expand it in a
    # colcon workspace (msg_config and launch_scripts are installed there).
    share = "$(ros2 pkg prefix adaptive_los)/share/adaptive_los"
    block = recipe("launch")
    assert share in block
    words = shell_words(block.replace(share, str(REPO)))
    assert words[:4] == ["ros2", "launch", "adaptive_los", "guidance.launch.py"], words
    args = dict(w.split(":=", 1) for w in words[4:])
    ctx, _, (node,) = resolve(load(LAUNCH_DIR / "guidance.launch.py"), args)
    launched = ros_args(node.command(ctx, "guidance_node"))
    direct = ros_args(shell_words(recipe("guidance")))
    assert launched[0] == direct[0] == "/myboat"
    files = [f for f in launched[1] if "launch_params_" not in f]
    assert [Path(f).resolve() for f in files] == [(REPO / f).resolve() for f in direct[1]]
    # The launch file's own parameters file (a dict) holds the -p values.
    (overrides,) = [yaml.safe_load(Path(f).read_text())["/**"]["ros__parameters"]
                    for f in launched[1] if "launch_params_" in f]
    assert {k: overrides[k] for k in direct[2]} == direct[2]
    assert overrides["use_sim_time"] is False and overrides["autostart"] is True
    moved = {k: v for k, v in launched[3].items() if k != v}
    assert moved == direct[3]


class Rep105Boat:
    """A boat of its own: ENU position, REP 103 yaw; holds the answered
    yaw and surge as an autopilot would (first-order, rate-limited)."""

    def __init__(self):
        self.x, self.y, self.yaw = START
        self.ur = 1.0

    def advance(self, yaw_ref, surge_ref):
        err = math.atan2(math.sin(yaw_ref - self.yaw), math.cos(yaw_ref - self.yaw))
        rate = max(-YAW_RATE_MAX, min(YAW_RATE_MAX, err / HEADING_TAU_S))
        self.yaw += DT_S * rate
        target = max(0.0, min(TOP_SPEED, surge_ref))
        self.ur += DT_S * (target - self.ur) / SURGE_TAU_S
        self.x += DT_S * (self.ur * math.cos(self.yaw) + CURRENT_ENU[0])
        self.y += DT_S * (self.ur * math.sin(self.yaw) + CURRENT_ENU[1])


@pytest.fixture(scope="module")
def recipe_run():
    from diagnostic_msgs.msg import DiagnosticStatus
    from geometry_msgs.msg import Quaternion, TwistStamped, Vector3Stamped
    from nav_msgs.msg import Odometry
    from std_msgs.msg import Float64

    words = shell_words(recipe("guidance"))
    assert words[0] == "target/release/guidance_node", words[0]
    session = RosSession(DOMAIN, "py_readme_boat")
    node = session.node
    got = {"yaw_ref": [], "surge_ref": [], "status": [], "current_status": [], "velocity": []}
    subs = [
        node.create_subscription(Float64, "/myboat/autopilot/yaw_ref", got["yaw_ref"].append, 100),
        node.create_subscription(Float64, "/myboat/autopilot/surge_ref", got["surge_ref"].append, 100),
        node.create_subscription(DiagnosticStatus, "/myboat/guidance/path_status", got["status"].append,
                                 latched_qos()),
        node.create_subscription(DiagnosticStatus, "/myboat/guidance/current/status",
                                 got["current_status"].append, latched_qos()),
        node.create_subscription(Vector3Stamped, "/myboat/guidance/current/velocity", got["velocity"].append,
                                 latched_qos()),
    ]
    odom = node.create_publisher(Odometry, "/myboat/odometry/filtered", 10)
    twist = node.create_publisher(TwistStamped, "/myboat/dvl/twist", 10)
    guidance = RustNode([guidance_bin(), *words[1:]], env=node_env(DOMAIN), ready_pattern=UP_PATTERN)
    with tempfile.NamedTemporaryFile("w", suffix=".py", delete=False) as f:
        f.write(recipe("mission"))
    mission = subprocess.Popen([sys.executable, f.name], env=node_env(DOMAIN), cwd=REPO,
                               stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        assert guidance.fqn == "/myboat/los_guidance", guidance.output()
        session.spin_until(lambda: any(s.message.startswith("accepted") for s in got["status"]),
                           timeout=30.0, what="the mission accepted (path_status)")
        session.spin_until(lambda: odom.get_subscription_count() > 0 and twist.get_subscription_count() > 0
                           and subs[0].get_publisher_count() > 0, timeout=20.0, what="discovery")
        boat = Rep105Boat()
        log = []
        for k in range(MAX_STEPS):
            stamp = time_msg(k * DT_S)
            before = (len(got["yaw_ref"]), len(got["surge_ref"]))
            tw = TwistStamped()
            tw.header.stamp, tw.header.frame_id = stamp, "base_link"
            tw.twist.linear.x = boat.ur
            o = Odometry()
            o.header.stamp, o.header.frame_id, o.child_frame_id = stamp, "map", "base_link"
            o.pose.pose.position.x, o.pose.pose.position.y = boat.x, boat.y
            o.pose.pose.orientation = Quaternion(z=math.sin(0.5 * boat.yaw), w=math.cos(0.5 * boat.yaw))

            def answered():
                return len(got["yaw_ref"]) > before[0] and len(got["surge_ref"]) > before[1]

            for _ in range(10):  # best-effort inputs: re-send a lost step
                twist.publish(tw)
                odom.publish(o)
                deadline = time.monotonic() + 0.5
                while not answered() and time.monotonic() < deadline:
                    session.spin_once(0.005)
                if answered():
                    break
            else:
                pytest.fail(f"no answer to the step at {k * DT_S:.1f} s\n" + guidance.output())
            yaw_ref, surge_ref = got["yaw_ref"][-1].data, got["surge_ref"][-1].data
            log.append((k * DT_S, boat.x, boat.y, yaw_ref, surge_ref))
            if any(s.message.startswith("route complete") for s in got["status"]):
                break
            boat.advance(yaw_ref, surge_ref)
        session.spin_for(0.5)
        yield {"log": log, "got": got, "boat": boat, "guidance": guidance}
    finally:
        mission.kill()
        mission.wait()
        for s in subs:
            node.destroy_subscription(s)
        guidance.stop()
        session.close()


def test_the_mission_script_delivers_the_route(recipe_run):
    accepted = [s for s in recipe_run["got"]["status"] if s.message.startswith("accepted")][0]
    v = diag_values(accepted)
    assert accepted.message.startswith("accepted: 3 waypoints"), accepted.message
    assert v["frame_id"] == "map"


def test_the_boat_ends_the_route_on_the_line_with_the_current_found(recipe_run):
    log, got, boat = recipe_run["log"], recipe_run["got"], recipe_run["boat"]
    t_end = log[-1][0]
    done = [s for s in got["status"] if s.message.startswith("route complete")]
    assert done, f"no 'route complete' after {t_end:.0f} s; boat at ({boat.x:.1f}, {boat.y:.1f})"
    # The route is 300 m at the particle's 1.5 m/s, plus the start.
    assert 180.0 < t_end < 260.0, t_end
    # Past the last waypoint (150, 150), on the last leg's line x = 150.
    assert boat.y >= 150.0 - 0.5 and abs(boat.x - 150.0) < 0.5, (boat.x, boat.y)
    # On the line through the last 60 s of the second leg (x = 150).
    tail = [abs(x - 150.0) for t, x, y, *_ in log if t > t_end - 60.0]
    assert max(tail) < 0.5, max(tail)
    assert got["surge_ref"][-1].data == 0.0
    # The estimate: 0.4 m/s toward ENU yaw -30 deg, in map (x East, y North).
    v = got["velocity"][-1]
    assert v.header.frame_id == "map"
    speed = math.hypot(v.vector.x, v.vector.y)
    yaw = math.degrees(math.atan2(v.vector.y, v.vector.x))
    print(f"route complete at {t_end:.1f} s; estimate {speed:.3f} m/s toward ENU yaw {yaw:.1f} deg")
    assert speed == pytest.approx(CURRENT_SPEED, abs=0.03)
    assert yaw == pytest.approx(math.degrees(CURRENT_YAW_ENU), abs=5.0)
    status = diag_values(got["current_status"][-1])
    assert status["status"] in ("converged", "held"), status
