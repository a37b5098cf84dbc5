"""Stand-in for `launch.actions` (see ../README.md)."""


class DeclareLaunchArgument:
    def __init__(self, name, *, default_value=None, description=None, choices=None, **kwargs):
        if not isinstance(name, str) or not name:
            raise TypeError("DeclareLaunchArgument needs a name")
        self.name = name
        self.default_value = default_value
        self.description = description
        self.choices = choices
