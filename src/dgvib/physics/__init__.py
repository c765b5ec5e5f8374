"""Physics core of dgvib: pure functions over numpy arrays, SI units, no I/O.

- :mod:`~dgvib.physics.frame` – finite-element model of the free–free frame, mode shape g(x)
- :mod:`~dgvib.physics.modal` – the paper's modal constants and natural frequencies
- :mod:`~dgvib.physics.response` – forced response to the rotor unbalance
- :mod:`~dgvib.physics.criteria` – separation and isolation checks

Nothing here imports the config layer, typer or rich.
"""
