"""Renderers: results in, text / JSON / SARIF / JUnit / markdown / HTML out (no analysis here)."""
