# The checks `make lint` runs (and CI before the tests), on every commit:
#   pip install pre-commit && pre-commit install
# Local hooks with the project's own ruff (the locked version in .venv), so the
# hooks and CI cannot disagree about the linter's version.
repos:
  - repo: local
    hooks:
      - id: ruff-check
        name: ruff check
        entry: .venv/bin/ruff check
        language: system
        types: [python]
        files: ^(htamp|tests|bench|tools)/
      - id: ruff-format
        name: ruff format --check
        entry: .venv/bin/ruff format --check
        language: system
        types: [python]
        files: ^(htamp|tests|bench|tools)/
      - id: mypy
        name: mypy (htamp/)
        entry: .venv/bin/mypy
        language: system
        pass_filenames: false
        files: ^htamp/
