site_name: confgas
site_description: Hydrodynamics of confined (quasi-2D) granular gases in the Delta model
docs_dir: docs
site_dir: site
strict: true
nav:
  - Overview: README.md
  - Kinetic theory: theory.md
  - Hydrodynamics: hydrodynamics.md
  - Modes: modes.md
  - Finite density (Enskog): enskog.md
  - Fluctuating hydrodynamics: fluctuations.md
  - Molecular dynamics: md.md
  - Scenes: scenes.md
  - Corrections to the seed: corrections.md
  - Approximations: approximations.md
  - Checkpoints: checkpoints.md
  - API reference: api.md
plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          options:
            docstring_style: google
            docstring_options:
              warn_missing_types: false   # the types are in the signatures and the prose
            show_source: false
            members_order: source
            heading_level: 3
validation:
  links:
    anchors: warn
