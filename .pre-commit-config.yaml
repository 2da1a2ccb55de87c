# The same pinned checkers as CI (the `test` extra pins ruff and mypy). Local hooks only: the
# hook repositories of pre-commit.com cannot be downloaded on the project's machines.
#   pip install -e ".[test]" pre-commit && pre-commit install
repos:
  - repo: local
    hooks:
      - id: ruff
        name: ruff (pinned in pyproject.toml)
        entry: ruff check
        language: system
        types: [python]
      - id: mypy
        name: mypy (pinned in pyproject.toml; checks the files pyproject.toml lists)
        entry: mypy
        language: system
        pass_filenames: false
        types: [python]
