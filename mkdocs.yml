site_name: auvtrack
site_description: 3-D trajectory planning and backstepping tracking control of the NPS AUV II
repo_url: ""
docs_dir: docs
strict: true
theme:
  name: mkdocs
  navigation_depth: 3
  highlightjs: false          # no CDN: code blocks are not colour-highlighted (the site works offline)
nav:
  - Home: index.md
  - Tutorial: tutorial.md
  - Models: models.md
  - Vehicles: vehicles.md
  - REMUS 100 flies: remus.md
  - Planning: planning.md
  - Controller: controller.md
  - Nonlinear MPC: nmpc.md
  - Errata of the paper: errata.md
  - Independent check of the printed law: printed-law-independent-check.md
  - Campaigns: campaigns.md
  - Baselines (ALOS): baselines.md
  - Command line: cli.md
  - HTML report: report.md
  - API reference: api.md
plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [src]
          options:
            docstring_style: numpy
            show_source: false
            show_root_heading: true
            show_root_toc_entry: true
            members_order: source
            filters: ["!^_"]
            heading_level: 2
markdown_extensions:
  - admonition
  - toc:
      permalink: true
  - tables
  - fenced_code
  - pymdownx.arithmatex:
      generic: true
extra_css:
  - assets/katex/katex.min.css
extra_javascript:
  - assets/katex/katex.min.js
  - assets/katex-init.js
validation:
  nav:
    omitted_files: info
    not_found: warn
  links:
    not_found: warn
    anchors: warn
