"""A machine: one geometry and the files made for it, checked to belong together.

machine.py    the Machine (files, geometry, drive train) and the default machine
folder.py     machine folders: the manifest and loading (`--machine DIR`)
generate.py   writing a machine folder (`gantrytau generate`)
default_kernels*.py   the default machine's generated Python kernels, as modules
"""
from gantrytau.machine.folder import file_hashes, folder_machine, load_machine, read_manifest, resolve
from gantrytau.machine.machine import (FOLDER_LAYOUT, FORMAT, FORMAT_IDEAL, FORMATS, GENERATED_GEOMETRY,
                                       KERNELS_MODULE, MANIFEST, GeometryMismatch, Machine, MachineFolderError,
                                       check_same_geometry, default_machine, folder_format, generated_geometry)

__all__ = ["FOLDER_LAYOUT", "FORMAT", "FORMAT_IDEAL", "FORMATS", "GENERATED_GEOMETRY", "KERNELS_MODULE", "MANIFEST", "GeometryMismatch",
           "Machine", "MachineFolderError", "check_same_geometry", "default_machine", "file_hashes",
           "folder_format", "folder_machine", "generated_geometry", "load_machine", "read_manifest", "resolve"]
