# Hooks for pre-commit. pre-commit names every staged TOML file; --force-exclude skips
# what a directory search skips (mount catalogues, dgvib.toml and pyproject.toml, other
# TOML such as ruff.toml, --exclude and .gitignore; dgvib check also selection templates,
# which dgvib validate validates), and --quiet prints one line per finding. A file that
# does not parse or validate as what it looks like is always judged, never skipped.
- id: dgvib-check
  name: dgvib check
  description: Vibration design check of generating-set machine descriptions (frequencies, isolation, response).
  entry: dgvib check --force-exclude --quiet
  language: python
  types: [toml]
- id: dgvib-validate
  name: dgvib validate
  description: Validate generating-set machine descriptions against dgvib format 1.
  entry: dgvib validate --force-exclude --quiet
  language: python
  types: [toml]
