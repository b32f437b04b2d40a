"""studies: the RF validation simulator and, on top of it, Monte Carlo studies.

The simulator exists to validate plans and estimators; the planner never simulates radio.
``studies`` may import every other package of the toolkit, and nothing imports ``studies``.

- :mod:`studies.rf`: Friis free-space power, the sinc² antenna pattern, noisy readings.
- :mod:`studies.traversal`: the reading poses of a patrol loop and the raw RSS-maximum
  bearing lines they give, one emitter at a time or vectorised over many.
"""

from .rf import antenna_gain_dbi, observe, received_power_dbm, wavelength, wrap_angle
from .traversal import (
    Line,
    Poses,
    count_independent,
    raw_max_lines,
    simulate_lines_batch,
    traverse,
)

__all__ = [
    "antenna_gain_dbi", "observe", "received_power_dbm", "wavelength", "wrap_angle",
    "Line", "Poses", "count_independent", "raw_max_lines", "simulate_lines_batch", "traverse",
]
