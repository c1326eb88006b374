# The API reference, built from the docstrings: `.venv/bin/mkdocs build --strict` (CI does; warnings are errors),
# or `.venv/bin/mkdocs serve -a 127.0.0.1:8000` to read it while editing. Needs the docs extra: pip install -e '.[docs]'.
site_name: ffsr_pin API reference
site_description: Path planning for free-floating space robots that avoids dynamic singularities, on Pinocchio
docs_dir: docs
site_dir: site
strict: true
use_directory_urls: false
exclude_docs: |
  rst_roles.py
theme:
  name: mkdocs
nav:
  - Home: index.md
  - Python API and the problem: api/top.md
  - model (section II): api/model.md
  - paths: api/paths.md
  - follow (section III): api/follow.md
  - planners (sections IV, V): api/planners.md
  - analysis: api/analysis.md
  - config: api/config.md
  - manoeuvre: api/manoeuvre.md
  - campaign: api/campaign.md
  - report, plots, viz: api/output.md
  - cli: api/cli.md
plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [.]
          options:
            extensions: [docs/rst_roles.py:RstRoles]
            docstring_style: sphinx
            show_submodules: true
            show_source: false
            show_root_heading: true
            show_root_full_path: true
            heading_level: 2
            members_order: source
            filters: ["!^_"]
            merge_init_into_class: true
            show_if_no_docstring: false
