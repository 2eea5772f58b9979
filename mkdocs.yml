# The book: `mkdocs build --strict` (CI) or `mkdocs serve`. MkDocs rather than mdBook: it
# installs from PyPI in seconds into the venv the tests already have, where mdBook would be
# compiled from the crates registry on every fresh CI machine (cargo install, minutes on 2
# cores), and the suite has a 12-minute budget. --strict fails on any broken link or anchor.
site_name: wormgear
site_description: Nonlinear dynamics of a worm-gear transmission, as FMUs, a library, a command and a Python package
docs_dir: docs
site_dir: target/book
theme:
  name: readthedocs
markdown_extensions:
  - tables
  - toc:
      permalink: false
validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn
nav:
  - Overview: index.md
  - The model: model.md
  - The library and the C API: library.md
  - The FMU: fmu.md
  - Model Exchange: model-exchange.md
  - The drivetrain: drivetrain.md
  - The CLI: cli.md
  - Python: python.md
  - Dask: scaling.md
  - Analysis methods: analysis.md
  - Numerics: numerics.md
  - Parameters: parameters.md
  - Architecture: architecture.md
  - Reproducing the seed's study: reproduction.md
  - Benchmarks: benchmarks.md
exclude_docs: |
  reproduce.py
