"""Stand-in for `launch_ros.substitutions` (see ../README.md)."""

from launch import Substitution, perform


class FindPackageShare(Substitution):
    def __init__(self, package):
        self.package = package

    def perform(self, context):
        name = perform(self.package, context)
        try:
            return context.share_dirs[name]
        except KeyError:
            raise LookupError(f"package {name!r} not found") from None
