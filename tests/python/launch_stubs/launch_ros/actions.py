"""Stand-in for `launch_ros.actions` (see ../README.md): `Node` and
`LifecycleNode` with the real keyword arguments, and what `launch_ros`
makes of them."""

import tempfile

import yaml

from launch import perform


class Node:
    def __init__(self, *, executable, package=None, name=None, namespace=None, exec_name=None,
                 parameters=None, remappings=None, ros_arguments=None, arguments=None,
                 output="log", respawn=False, respawn_delay=None, **kwargs):
        unknown = set(kwargs) - {"emulate_tty", "prefix", "cwd", "env", "additional_env", "sigterm_timeout",
                                 "sigkill_timeout", "on_exit", "condition"}
        if unknown:
            raise TypeError(f"Node() got unexpected keyword arguments {sorted(unknown)}")
        self.package, self.executable, self.name, self.namespace = package, executable, name, namespace
        self.parameters = list(parameters or [])
        self.remappings = list(remappings or [])
        self.ros_arguments = list(ros_arguments or [])
        self.arguments = list(arguments or [])
        self.output = output

    def command(self, context, executable_path):
        """The command line launch_ros runs for this node: its arguments,
        then --ros-args with the ROS arguments, node name, namespace,
        parameter files (a dict becomes a temporary `/**:` file) and
        remappings."""
        cmd = [executable_path] + [perform(a, context) for a in self.arguments] + ["--ros-args"]
        cmd += [perform(a, context) for a in self.ros_arguments]
        if self.name is not None:
            cmd += ["-r", f"__node:={perform(self.name, context)}"]
        if self.namespace is not None:
            ns = perform(self.namespace, context)
            cmd += ["-r", f"__ns:={ns if ns.startswith('/') else '/' + ns}"]
        for p in self.parameters:
            if isinstance(p, dict):
                values = {k: yaml.safe_load(perform(v, context)) if not isinstance(v, (int, float, bool))
                          else v for k, v in p.items()}
                f = tempfile.NamedTemporaryFile("w", suffix=".yaml", prefix="launch_params_", delete=False)
                yaml.safe_dump({"/**": {"ros__parameters": values}}, f)
                f.close()
                cmd += ["--params-file", f.name]
            else:
                cmd += ["--params-file", perform(p, context)]
        for src, dst in self.remappings:
            cmd += ["-r", f"{perform(src, context)}:={perform(dst, context)}"]
        return cmd


class LifecycleNode(Node):
    def __init__(self, *, name, namespace, **kwargs):
        super().__init__(name=name, namespace=namespace, **kwargs)
