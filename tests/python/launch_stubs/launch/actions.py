"""Stand-in for `launch.actions` (see ../README.md)."""


class DeclareLaunchArgument:
    def __init__(self, name, *, default_value=None, description=None, choices=None, **kwargs):
        if not isinstance(name, str) or not name:
            raise TypeError("DeclareLaunchArgument needs a name")
        self.name = name
        self.default_value = default_value
        self.description = description
        self.choices = choices


class OpaqueFunction:
    """Runs `function(context, *args, **kwargs)` when the description is
    launched; it returns the actions to add (here: performed by the test's
    resolver once the launch arguments are known)."""

    def __init__(self, *, function, args=None, kwargs=None, **unused):
        if unused:
            raise TypeError(f"OpaqueFunction() got unexpected keyword arguments {sorted(unused)}")
        self.function = function
        self.args = list(args or [])
        self.kwargs = dict(kwargs or {})

    def execute(self, context):
        return list(self.function(context, *self.args, **self.kwargs) or [])
