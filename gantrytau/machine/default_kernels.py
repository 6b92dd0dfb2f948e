"""The default machine's generated Python kernels, generated/python/kernels.py, as this module.

The generated file is data of the pipeline (`gantrytau regenerate` writes it into generated/,
beside the C it is the twin of), so it is run here in this module's namespace: its functions
and constants are gantrytau.machine.default_kernels.*, and tracebacks name the generated file.
"""
from gantrytau.core import resources

GENERATED_FILE = resources.folder("generated") / "python" / "kernels.py"
exec(compile(GENERATED_FILE.read_bytes(), str(GENERATED_FILE), "exec"), globals())  # noqa: S102
