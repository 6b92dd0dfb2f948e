"""The one jinja setup of the project (generated code, FMU files and machine folders use it):
templates from the package's templates/ folder, a missing variable is an error."""
from __future__ import annotations

import jinja2

from gantrytau.core import resources


def environment() -> jinja2.Environment:
    return jinja2.Environment(
        loader=jinja2.FileSystemLoader(str(resources.folder("templates"))),
        undefined=jinja2.StrictUndefined,
        trim_blocks=True,
        lstrip_blocks=True,
        keep_trailing_newline=True,
        autoescape=False,
    )
