"""Stand-in for `launch.substitutions` (see ../README.md)."""

import os

from launch import Substitution, perform


class LaunchConfiguration(Substitution):
    def __init__(self, variable_name, *, default=None):
        self.variable_name = variable_name
        self.default = default

    def perform(self, context):
        try:
            return context.launch_configurations[self.variable_name]
        except KeyError:
            if self.default is not None:
                return perform(self.default, context)
            raise KeyError(f"launch configuration {self.variable_name!r} is not declared") from None


class PythonExpression(Substitution):
    def __init__(self, expression):
        self.expression = expression

    def perform(self, context):
        return str(eval(perform(self.expression, context), {}, {}))


class PathJoinSubstitution(Substitution):
    def __init__(self, substitutions):
        self.substitutions = list(substitutions)

    def perform(self, context):
        return os.path.join(*(perform(s, context) for s in self.substitutions))


class TextSubstitution(Substitution):
    def __init__(self, *, text):
        self.text = text

    def perform(self, context):
        return self.text
