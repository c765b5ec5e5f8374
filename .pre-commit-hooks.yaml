- id: dgvib-check
  name: dgvib check
  description: Vibration design check of generating-set machine descriptions (frequencies, isolation, response).
  entry: dgvib check
  language: python
  types: [toml]
  exclude: '(^|/)(pyproject|dgvib)\.toml$'
- id: dgvib-validate
  name: dgvib validate
  description: Validate generating-set machine descriptions against dgvib format 1.
  entry: dgvib validate --quiet
  language: python
  types: [toml]
  exclude: '(^|/)(pyproject|dgvib)\.toml$'
