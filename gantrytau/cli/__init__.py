"""The `gantrytau` command line: a thin layer over the package that nothing else imports."""
from gantrytau.cli.commands import main

__all__ = ["main"]
