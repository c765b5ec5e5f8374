# Hooks for pre-commit. pre-commit names every staged TOML file; --force-exclude skips
# what a directory search skips (mount catalogues, selection templates, dgvib.toml and
# pyproject.toml, other TOML such as ruff.toml, --exclude and .gitignore), and --quiet
# prints one line per finding.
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
