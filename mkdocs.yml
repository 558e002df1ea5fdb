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
      - Architecture: architecture.md
      - User guide: user-guide.md
      - Case files: case-files.md
      - Conventions: conventions.md
      - Floquet stability: floquet.md
      - Breathing cracks: cracks.md
      - Contacts and safety bearings: contacts.md
      - Time domain: time-domain.md
      - Distributed mass and ROSS: distributed.md
      - ROSS models in: ross.md
      - The web app: app.md
      - "Sweeps: from a laptop to a cluster": sweeps.md
  - API reference:
      - Overview: api/index.md
      - anisorotor: api/anisorotor.md
      - Model:
          - model.contacts: api/model.contacts.md
          - model.cracks: api/model.cracks.md
          - model.damping: api/model.damping.md
          - model.elements: api/model.elements.md
          - model.journal: api/model.journal.md
          - model.options: api/model.options.md
          - model.rotor: api/model.rotor.md
          - model.sections: api/model.sections.md
          - model.speed_table: api/model.speed_table.md
      - Equations:
          - equations: api/equations.md
          - equations.assembly: api/equations.assembly.md
          - equations.damping: api/equations.damping.md
          - equations.frames: api/equations.frames.md
          - equations.periodic: api/equations.periodic.md
          - equations.phase: api/equations.phase.md
          - equations.pipeline: api/equations.pipeline.md
          - equations.protocol: api/equations.protocol.md
          - equations.reduction: api/equations.reduction.md
          - equations.system: api/equations.system.md
          - equations.tabulated: api/equations.tabulated.md
      - Cases:
          - cases.files: api/cases.files.md
          - cases.requests: api/cases.requests.md
          - cases.ross: api/cases.ross.md
      - Numerics:
          - numerics.chart_boundaries: api/numerics.chart_boundaries.md
          - numerics.few_modes: api/numerics.few_modes.md
          - numerics.scanning: api/numerics.scanning.md
      - Reduction:
          - reduction.growth: api/reduction.growth.md
          - reduction.ladder: api/reduction.ladder.md
          - reduction.modal_space: api/reduction.modal_space.md
          - reduction.time_histories: api/reduction.time_histories.md
      - Plotting:
          - plotting.floquet: api/plotting.floquet.md
          - plotting.modal: api/plotting.modal.md
          - plotting.time_domain: api/plotting.time_domain.md
      - Time domain:
          - timedomain.implicit: api/timedomain.implicit.md
          - timedomain.pieces: api/timedomain.pieces.md
          - timedomain.simulate: api/timedomain.simulate.md
          - timedomain.spectral: api/timedomain.spectral.md
      - Analysis:
          - analysis.dominant: api/analysis.dominant.md
          - analysis.eigen_stability: api/analysis.eigen_stability.md
          - analysis.floquet: api/analysis.floquet.md
          - analysis.hill: api/analysis.hill.md
          - analysis.modal: api/analysis.modal.md
          - analysis.periodic_orbits: api/analysis.periodic_orbits.md
          - analysis.monodromy: api/analysis.monodromy.md
          - analysis.reduced_floquet: api/analysis.reduced_floquet.md
          - analysis.response: api/analysis.response.md
          - analysis.stability: api/analysis.stability.md
          - analysis.stability_results: api/analysis.stability_results.md
          - analysis.tongues: api/analysis.tongues.md
      - Sweeps:
          - sweeps: api/sweeps.md
          - sweeps.compute: api/sweeps.compute.md
          - sweeps.run: api/sweeps.run.md
          - sweeps.space: api/sweeps.space.md
          - sweeps.store: api/sweeps.store.md
          - sweeps.summary: api/sweeps.summary.md
      - Web app:
          - app: api/app.md
          - app.analyses: api/app.analyses.md
          - app.cases: api/app.cases.md
          - app.jobs: api/app.jobs.md
          - app.render: api/app.render.md
          - app.schema: api/app.schema.md
          - app.server: api/app.server.md
          - app.views: api/app.views.md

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
