"""Render what is derived into generated/: the kernels (C and Python) and the C headers of the
interface table (gantrytau/core/abi.py).

The geometry is checked first (gantrytau/derive/geometry_check.py: distinct joints, links that reach,
a reachable and well conditioned home pose); a geometry that fails is refused before anything
is derived. Everything is then rendered in memory; files are written only when all of them
rendered, each through a temporary file and a rename, so a failure leaves the previous tree
intact.
"""
from __future__ import annotations

import textwrap
from functools import lru_cache
from pathlib import Path

from gantrytau.core import abi
from gantrytau.core import resources
from gantrytau.derive.kernel_expressions import TRIG_POSE_BETA, GeometryConstant, Kernel, all_kernels, geometry_constants
from gantrytau.derive.kernel_expressions_3dof import all_kernels_3dof
from gantrytau.derive.dynamics_expressions import dynamics_kernels
from gantrytau.derive.identification_expressions import identification_kernel
from gantrytau.core.files import write_atomically
from gantrytau.model.geometry import Geometry
from gantrytau.derive.geometry_check import check_geometry_model

from gantrytau.codegen.expressions import StraightLine, straight_line
from gantrytau.codegen.literals import float_literal
from gantrytau.codegen.printers import print_c, print_python
from gantrytau.codegen.templating import environment

GENERATED = resources.folder("generated")  # the repository's generated/ in a checkout

GEOMETRY_COPY = "geometry.toml"
# output (relative to generated/) -> template (relative to templates/) and its own context
OUTPUTS = (
    ("c/gantrytau.h", "c/interface.h.jinja", {"header": "gantrytau.h"}),
    ("c/gantrytau_path.h", "c/interface.h.jinja", {"header": "gantrytau_path.h"}),
    ("c/gantrytau_batch.h", "c/interface.h.jinja", {"header": "gantrytau_batch.h"}),
    ("c/gantrytau_kernels.h", "c/kernels.h.jinja", {}),
    ("python/__init__.py", "python/__init__.py.jinja", {}),
    ("python/kernels.py", "python/kernels.py.jinja", {}),
    ("python/kernels_3dof.py", "python/kernels.py.jinja", {"model": "3dof"}),
    # the inverse dynamics' kernels (the runtime assembles them: gantrytau/dynamics)
    ("c/gantrytau_dynamics_kernels.h", "c/kernels.h.jinja", {"model": "dynamics"}),
    ("python/dynamics_kernels.py", "python/kernels.py.jinja", {"model": "dynamics"}),
    # the calibration's kernel, the geometry its argument (the same for every machine)
    ("c/gantrytau_identification.h", "c/identification.h.jinja", {"model": "identification"}),
    ("python/identification.py", "python/identification.py.jinja", {"model": "identification"}),
)


def _camel(name: str) -> str:
    return "".join(part.capitalize() for part in name.split("_"))


# A kernel of this few operations is emitted inline: arm3_equations runs once per Newton step, and
# out of line its outputs would go through memory on every step
INLINE_OPS = 40


def _kernel_context(line: StraightLine) -> dict:
    kernel: Kernel = line.kernel
    used = set()
    for _, e in line.temporaries:
        used |= e.free_symbols
    for output in line.outputs:
        for e in output.values:
            used |= e.free_symbols
    args = []
    for name, symbols in kernel.inputs:
        args.append({
            "name": name,
            "size": len(symbols),
            "used": [{"symbol": str(s), "index": i} for i, s in enumerate(symbols) if s in used],
        })
    outs, offset = [], 0
    for output in line.outputs:
        macro = f"GT_{kernel.name.upper()}_{output.name.upper()}"
        outs.append({"name": output.name, "macro": macro, "offset": offset, "size": len(output.values),
                     "scalar": output.is_scalar,
                     "entries": [{"c": print_c(v), "py": print_python(v),
                                  "slot": macro if output.is_scalar else f"{macro} + {i}"}
                                 for i, v in enumerate(output.values)]})
        offset += len(output.values)
    return {
        "name": kernel.name,
        "class_name": _camel(kernel.name),
        "size_macro": f"GT_{kernel.name.upper()}_SIZE",
        "size": offset,
        "doc": kernel.doc,
        "op_count": line.op_count,
        "inline": line.op_count <= INLINE_OPS,
        "args": args,
        "temporaries": [{"symbol": str(t), "c": print_c(e), "py": print_python(e)} for t, e in line.temporaries],
        "outs": outs,
    }


@lru_cache(maxsize=1)
def _identification_context() -> dict:
    return _kernel_context(straight_line(identification_kernel()))


def _c_dims(shape) -> str:
    return "".join(f"[{'' if d == '' else (d if isinstance(d, int) else 'GT_' + d)}]" for d in shape)


def c_declaration(item) -> str:
    """`const double pose5[5]`, `int *count`, `double start[GT_PATH_MAX_PIECES][5]`."""
    const = "const " if getattr(item, "const", False) else ""
    star = "*" if getattr(item, "pointer", False) else ""
    return f"{const}{item.type} {star}{item.name}{_c_dims(item.shape)}"


def _comment(text: str, indent: str = "") -> str:
    lines = textwrap.wrap(text, 96 - len(indent), break_on_hyphens=False) if "\n" not in text else text.splitlines()
    if len(lines) == 1 and not indent:
        return f"/* {lines[0]} */"
    return "\n".join([f"{indent}/*"] + [f"{indent} * {line}".rstrip() for line in lines] + [f"{indent} */"])


def _interface_context() -> dict:
    headers = {}
    for header, doc in abi.HEADERS.items():
        headers[header] = {
            "doc": _comment(doc),
            "guard": header.upper().replace(".", "_"),
            "geometry": header == abi.GEOMETRY_HEADER,
            "includes": abi.INCLUDES[header],
            "constants": [{"name": "GT_" + c.name, "value": c.value, "doc": c.doc} for c in abi.CAPACITIES[header]],
            "enums": [{"type": type_, "members": [
                {"name": f"GT_{prefix}{m.name.upper()}", "value": m.value, "doc": m.doc} for m in members]}
                for type_, prefix, members in abi.ENUMS.get(header, ())],
            "opaques": [{"name": o.name, "doc": o.doc} for o in abi.OPAQUES[header]],
            "structs": [{"name": s.name, "doc": s.doc,
                         "fields": [{"declaration": c_declaration(f), "doc": f.doc} for f in s.fields]}
                        for s in abi.STRUCTS[header]],
            "functions": [{"doc": _comment(f.doc), "prototype":
                           f"{f.returns}{'' if f.returns.endswith('*') else ' '}{f.name}("
                           + (", ".join(c_declaration(p) for p in f.params) or "void") + ");"}
                          for f in abi.FUNCTIONS[header]],
        }
    return {"headers": headers}


def _settings_context() -> list[dict]:
    return [{"name": "GT_" + s.name, "python_name": s.name, "doc": s.doc,
             "c": s.c_value or (str(s.value) if isinstance(s.value, int) else float_literal(s.value)),
             "py": str(s.value) if isinstance(s.value, int) else float_literal(s.value)} for s in abi.SETTINGS]


def _preamble(template: str, comment: str) -> str:
    lines = [
        f"Generated by `gantrytau regenerate` from templates/{template}.",
        "Do not edit by hand: change the geometry, gantrytau/derive/, gantrytau/core/abi.py or templates/ and regenerate.",
    ]
    if comment == "c":
        return "/*\n" + "".join(f" * {line}\n" for line in lines) + " */"
    return "".join(f"# {line}\n" for line in lines).rstrip("\n")


def _constants_context(constants: list[GeometryConstant]) -> list[dict]:
    return [{"name": g.name, "doc": g.doc, "values": [float_literal(v) for v in g.values], "overridable": g.overridable}
            for g in constants]


def _locked_lengths(geometry: Geometry) -> list[GeometryConstant]:
    """What the 3-DoF model takes besides its kernels: the lengths C and F are locked at (and, for
    a machine with encoder offsets, what their encoders read there: the length minus the offset)."""
    constants = [GeometryConstant(f"locked_length_{name.lower()}", (float(geometry.link(name).locked_length),),
                                  f"m, link {name} in the 3-DoF configuration") for name in "CF"]
    if not geometry.ideal_tracks:
        constants += [GeometryConstant(f"locked_reading_{name.lower()}",
                                       (float(geometry.link(name).locked_length - geometry.encoder_offset(actuator)),),
                                       f"m, q{actuator} when link {name} is locked (its length minus the encoder offset)")
                      for name, actuator in (("C", 4), ("F", 5))]
    return constants


def render_all(geometry: Geometry) -> dict[str, str]:
    """Relative output path -> file text."""
    models = {
        None: {"kernels": [_kernel_context(straight_line(k)) for k in all_kernels(geometry)],
               "geometry_constants": _constants_context(geometry_constants(geometry))},
        "3dof": {"kernels": [_kernel_context(straight_line(k)) for k in all_kernels_3dof(geometry)],
                 "geometry_constants": _constants_context(geometry_constants(geometry) + _locked_lengths(geometry))},
        "dynamics": {"kernels": [_kernel_context(straight_line(k)) for k in dynamics_kernels(geometry)],
                     "geometry_constants": []},
        "identification": {"kernels": [_identification_context()], "geometry_constants": []},
    }
    context = {
        "geometry_file": geometry.source_file,
        "geometry_hash": geometry.content_hash(),
        "pose_layout": [{"name": str(s), "index": i} for i, s in enumerate(TRIG_POSE_BETA)],
        "settings": _settings_context(),
        "status_names": abi.STATUS_NAMES,
        "link_labels": [abi.LINK_LABELS[code] or "" for code in sorted(abi.LINK_LABELS) if code >= 0],
        "limit_labels": [abi.LIMIT_LABELS[code] for code in sorted(abi.LIMIT_LABELS) if code >= 0],
        **_interface_context(),
    }
    env = environment()
    rendered = {}
    for output, template, own in OUTPUTS:
        kind = "c" if output.startswith("c/") else "python"
        model = own.get("model")
        rendered[output] = env.get_template(template).render(
            preamble=_preamble(template, kind), **context, **models[model], **{"model": model, **own})
    if geometry.source_text:
        # the geometry itself, so that every consumer reads the one the code was made from
        rendered[GEOMETRY_COPY] = (f"# Generated by `gantrytau regenerate`: a copy of {geometry.source_file}, the geometry\n"
                                   "# the code beside it was made from. Do not edit by hand: edit the original and regenerate.\n"
                                   + geometry.source_text)
    return rendered


def regenerate(geometry: Geometry, destination: Path = GENERATED) -> list[Path]:
    """Check the geometry (ModelCheckError names the failed check), render everything, then write."""
    check_geometry_model(geometry)
    rendered = render_all(geometry)
    return [write_atomically(destination / relative, text, make_folder=True)
            for relative, text in sorted(rendered.items())]
