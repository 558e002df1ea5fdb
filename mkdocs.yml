# The documentation site: `mkdocs build --strict` (the 'docs' extra; warnings are errors, CI runs it in
# tests/test_docs_build.py). The API reference is rendered from the numpydoc docstrings by
# mkdocstrings-python; the tutorial notebook is rendered by mkdocs-jupyter, with its stored outputs.
site_name: anisorotor
site_description: Dynamics of anisotropic rotors, after Malta (TU Darmstadt, 2009)
docs_dir: docs
# the griffe extension of the API pages (docs/_ext) is build code, not a page
exclude_docs: |
  /_ext/
# under build/, which git ignores
site_dir: build/site
# page.html rather than page/: the built site also works opened from disk (file://)
use_directory_urls: false

theme:
  name: material
  features:
    - navigation.sections
    - navigation.top
    - content.code.copy
    - search.highlight

nav:
  - Home: index.md
  - Tutorials:
      - A first rotor (notebook): tutorials/first-rotor.ipynb
  - Guides:
      - User guide: user-guide.md
      - Case files: case-files.md
      - Conventions: conventions.md
      - Floquet stability: floquet.md
      - Breathing cracks: cracks.md
      - Time domain: time-domain.md
      - Distributed mass and ROSS: distributed.md
      - ROSS models in: ross.md
      - The web app: app.md
      - "Sweeps: from a laptop to a cluster": sweeps.md
  - API reference:
      - Overview: api/index.md
      - anisorotor: api/anisorotor.md
      - Model:
          - sections: api/sections.md
          - elements: api/elements.md
          - damping: api/damping.md
          - options: api/options.md
          - speed_table: api/speed_table.md
          - journal: api/journal.md
          - cracks: api/cracks.md
          - rotor: api/rotor.md
          - io: api/io.md
          - ross_import: api/ross_import.md
      - Equations:
          - equations: api/equations.md
          - equations.assembly: api/equations.assembly.md
          - equations.frames: api/equations.frames.md
          - equations.phase: api/equations.phase.md
          - equations.damping: api/equations.damping.md
          - equations.reduction: api/equations.reduction.md
          - equations.system: api/equations.system.md
          - equations.periodic: api/equations.periodic.md
          - equations.pipeline: api/equations.pipeline.md
          - equations.tabulated: api/equations.tabulated.md
      - Analyses:
          - modal: api/modal.md
          - few_modes: api/few_modes.md
          - stability: api/stability.md
          - growth_reduction: api/growth_reduction.md
          - chart_boundaries: api/chart_boundaries.md
          - scanning: api/scanning.md
          - floquet: api/floquet.md
          - tongues: api/tongues.md
          - hill: api/hill.md
          - response: api/response.md
          - simulate: api/simulate.md
          - time_reduction: api/time_reduction.md
          - implicit: api/implicit.md
          - spectral: api/spectral.md
      - Sweeps:
          - sweeps: api/sweeps.md
          - sweeps.space: api/sweeps.space.md
          - sweeps.compute: api/sweeps.compute.md
          - sweeps.store: api/sweeps.store.md
          - sweeps.run: api/sweeps.run.md
          - sweeps.summary: api/sweeps.summary.md
      - Plotting:
          - plotting: api/plotting.md
          - plotting_floquet: api/plotting_floquet.md
          - plotting_time: api/plotting_time.md
      - Front ends:
          - frontend: api/frontend.md
          - app: api/app.md
          - app.server: api/app.server.md
          - app.cases: api/app.cases.md
          - app.analyses: api/app.analyses.md
          - app.views: api/app.views.md
          - app.jobs: api/app.jobs.md
          - app.render: api/app.render.md
          - app.schema: api/app.schema.md

markdown_extensions:
  - admonition
  - attr_list
  - toc:
      permalink: true
  - pymdownx.highlight
  - pymdownx.superfences
  - pymdownx.details

plugins:
  - search
  - mkdocs-jupyter:
      # rendered with the outputs stored in the notebook: the build does not re-run it (the tests do)
      execute: false
      include_source: true
      include: ["*.ipynb"]
      # no cache directory left behind (one notebook converts in a second)
      cache: false
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [src]
          options:
            extensions:
              - docs/_ext/sphinx_roles.py:SphinxRoles
            docstring_style: numpy
            docstring_section_style: table
            show_source: false
            show_root_heading: true
            show_root_full_path: true
            show_signature_annotations: true
            separate_signature: true
            members_order: source
            filters: ["!^_"]
            show_submodules: false
            merge_init_into_class: true
            heading_level: 1
