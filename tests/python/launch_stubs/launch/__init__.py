"""Stand-in for ROS 2 `launch` (see ../README.md)."""


class LaunchDescription:
    def __init__(self, initial_entities=None, *, deprecated_reason=None):
        self.entities = list(initial_entities or [])


class Substitution:
    """Something that becomes text once the launch arguments are known."""

    def perform(self, context):
        raise NotImplementedError


def perform(value, context):
    """Text of a substitution, a string, or a list of them joined."""
    if isinstance(value, str):
        return value
    if isinstance(value, Substitution):
        return value.perform(context)
    if isinstance(value, (list, tuple)):
        return "".join(perform(v, context) for v in value)
    raise TypeError(f"not a substitution: {value!r}")


class LaunchContext:
    """The launch arguments in force and where packages are installed."""

    def __init__(self, share_dirs):
        self.launch_configurations = {}
        self.share_dirs = dict(share_dirs)
