# The documentation site: `make docs` builds it into build/site (CI builds it with --strict, so
# a broken link or a docstring the reference cannot read fails the build).
site_name: gantry-tau codegen
site_description: Verified, reproducible kinematics code generation for the 5-DoF Gantry-Tau
docs_dir: docs
site_dir: build/site
theme:
  name: material
  features: [navigation.sections, content.code.copy]
markdown_extensions:
  - admonition
  - attr_list        # stable heading anchors ({#errata}) that code and geometry files cite
  - tables
  - toc:
      permalink: true
  - pymdownx.superfences
  - pymdownx.snippets:
      base_path: [.]
      check_paths: true
plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          paths: [.]
          options:
            show_source: false
            show_root_heading: true
            show_if_no_docstring: false
            members_order: source
            docstring_style: sphinx
nav:
  - Home: index.md
  - User guides:
      - Kinematics from the command line, Python and C: guides/kinematics.md
      - Your own machine: guides/own-machine.md
      - Calibration: guides/calibration.md
      - Dynamics: guides/dynamics.md
      - Paths: guides/paths.md
      - FMUs and co-simulation: guides/fmus.md
      - Limits and workspace: guides/limits-workspace.md
      - Pictures: guides/pictures.md
      - MuJoCo: guides/mujoco.md
      - How it solves: guides/how-it-solves.md
      - Errors and hostile input: guides/errors.md
  - Model: model.md
  - Benchmarks: benchmarks.md
  - API reference:
      - The package: reference/package.md
      - Kinematics: reference/kinematics.md
      - Machines: reference/machines.md
      - Geometry and drive train: reference/model.md
      - Paths: reference/paths.md
      - FMUs and co-simulation: reference/fmu.md
      - Dynamics: reference/dynamics.md
      - Calibration: reference/calibration.md
      - Studies and pictures: reference/studies.md
  - History: history.md
