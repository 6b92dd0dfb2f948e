"""The default machine's generated inverse-dynamics kernels, generated/python/dynamics_kernels.py,
as this module (as gantrytau.machine.default_kernels is its kinematics)."""
from gantrytau.core import resources

GENERATED_FILE = resources.folder("generated") / "python" / "dynamics_kernels.py"
exec(compile(GENERATED_FILE.read_bytes(), str(GENERATED_FILE), "exec"), globals())  # noqa: S102
