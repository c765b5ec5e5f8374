"""``python -m dgvib``."""

from dgvib.cli import main

main()
