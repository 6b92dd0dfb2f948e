"""The generated identification kernel, generated/python/identification.py, as this module
(as gantrytau.machine.default_kernels is the default machine's kernels): the link constraints
with the geometry an argument, and their derivatives (gantrytau/derive/identification_expressions.py)."""
from gantrytau.core import resources

GENERATED_FILE = resources.folder("generated") / "python" / "identification.py"
exec(compile(GENERATED_FILE.read_bytes(), str(GENERATED_FILE), "exec"), globals())  # noqa: S102
