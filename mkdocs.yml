site_name: RBT Arena
site_description: Reconnaissance Blind TicTacToe, a PettingZoo benchmark with exact beliefs, bots and tournaments
repo_name: rbt-arena
docs_dir: docs
strict: true

theme:
  name: material
  font: false  # self-contained: no fonts fetched from elsewhere
  features:
    - navigation.sections
    - navigation.indexes
    - content.code.copy
  palette:
    - scheme: default
      primary: indigo

markdown_extensions:
  - admonition
  - attr_list
  - tables
  - toc:
      permalink: true
  - pymdownx.highlight
  - pymdownx.superfences

plugins:
  - search
  - gen-files:
      scripts:
        - docs/gen_pages.py
  - literate-nav:
      nav_file: SUMMARY.md
  - section-index
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [.]
          options:
            docstring_style: null
            show_source: false
            show_root_heading: true
            show_submodules: false
            show_if_no_docstring: true
            members_order: source
            filters: ["!^_"]
            extensions:
              - docs/griffe_roles.py:SphinxRoles

exclude_docs: |
  SUMMARY.md
  *.py
