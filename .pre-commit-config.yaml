# The same checks as .ci/run, with the tools pinned in the dev extra:
#   pip install -e ".[dev]" && pre-commit install
# Local hooks run the installed tools (no download of hook repositories needed).
repos:
  - repo: local
    hooks:
      - id: ruff-check
        name: ruff check
        entry: ruff check --fix --force-exclude
        language: system
        types_or: [python, pyi]
      - id: ruff-format
        name: ruff format
        entry: ruff format --force-exclude
        language: system
        types_or: [python, pyi]
      - id: mypy
        name: mypy (the package, as configured in pyproject.toml)
        entry: mypy
        language: system
        pass_filenames: false
        files: ^(graspq_verify/|pyproject\.toml$)
