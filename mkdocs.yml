# The documentation site: `mkdocs build --strict` (CI builds it; see .ci/run).
# MkDocs + Material: the pages are Markdown like the README, the API pages are generated from the
# numpydoc docstrings by mkdocstrings-python (docs/hooks.py lists each package's public names).
site_name: ltlplan
site_description: Temporal-logic missions to plans, run by a safe, intermittent, learning controller
repo_name: ltlplan
docs_dir: docs
strict: true
validation:
  nav:
    omitted_files: warn
    not_found: warn
  links:
    not_found: warn
    anchors: warn
    unrecognized_links: warn

theme:
  name: material
  features:
    - navigation.sections
    - navigation.indexes
    - toc.follow
    - content.code.copy
    - search.suggest

hooks:
  - docs/hooks.py

plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [.]
          options:
            docstring_style: numpy
            show_source: false
            show_root_heading: true
            show_root_full_path: false
            show_symbol_type_heading: true
            members_order: source
            merge_init_into_class: true
            separate_signature: true
            show_signature_annotations: false
            filters: ["!^_"]
            heading_level: 2

markdown_extensions:
  - admonition
  - tables
  - toc:
      permalink: true
  - attr_list
  - pymdownx.superfences
  - pymdownx.highlight
  - pymdownx.details

exclude_docs: |
  hooks.py

nav:
  - Home: index.md
  - Getting started: getting-started.md
  # the tutorial goes here (issue 25: "write your first mission"; its YAML blocks run as tests)
  - Missions:
      - Mission file reference: missions.md
      - LTL syntax: ltl.md
  - Command line: cli.md
  - How planning works:
      - planning/index.md
      - Automata: planning/automata.md
      - Planning on a workspace: planning/workspace.md
  - Controller theory:
      - theory/index.md
      - Barrier transformation: theory/barrier.md
      - Tracking error and cost: theory/cost.md
      - The trigger: theory/trigger.md
      - Holds: theory/holds.md
      - Learning laws: theory/learning.md
      - Safety and the Simplex backup: theory/safety.md
      - Known answers: theory/known-answers.md
  - Campaigns: campaigns.md
  - Benchmarks: benchmarks.md
  - Library API:
      - api/index.md
      - ltlplan.logic: api/logic.md
      - ltlplan.automata: api/automata.md
      - ltlplan.planning: api/planning.md
      - ltlplan.control: api/control.md
      - ltlplan.mission: api/mission.md
      - ltlplan.execute: api/execute.md
      - ltlplan.campaign: api/campaign.md
  - Development: development.md
