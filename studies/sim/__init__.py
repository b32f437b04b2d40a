"""The RF validation simulator: radio model, patrol traversals, RSS logs.

The planner never simulates radio; the simulator exists to validate plans and estimators.

- :mod:`studies.sim.rf`: Friis free-space power, the sinc² antenna pattern, noisy readings;
- :mod:`studies.sim.traversal`: the reading poses of one loop of a patrol;
- :mod:`studies.sim.lines`: the noise-free raw-maximum bearing lines of a traversal, one
  emitter at a time or vectorised over many;
- :mod:`studies.sim.channel`: correlated shadowing and a transient emitter;
- :mod:`studies.sim.simulate`: the RSS log of a whole plan (:func:`simulate_log`) and its
  CSV (:func:`write_log`);
- :mod:`studies.sim.bags`: the same log as a ROS 2 bag (:func:`write_bag`).
"""

from .bags import BAG_FORMATS, write_bag
from .channel import DROPOUT_MEAN_OFF_S, SHADOWING_FEATURES, ShadowingField, emitter_off
from .lines import count_independent, raw_max_lines, simulate_lines_batch
from .rf import MIN_DISTANCE, antenna_gain_dbi, observe, received_power_dbm, wavelength, wrap_angle
from .simulate import LOG_COLUMNS, TRUTH_COLUMNS, Emitter, SimOptions, simulate_log, write_log
from .traversal import DEFAULT_EDGE_STEP, DEFAULT_TURN_STEP, Poses, antenna_ids, traverse

__all__ = [
    "BAG_FORMATS", "DEFAULT_EDGE_STEP", "DEFAULT_TURN_STEP", "DROPOUT_MEAN_OFF_S", "LOG_COLUMNS",
    "MIN_DISTANCE", "SHADOWING_FEATURES", "TRUTH_COLUMNS",
    "Emitter", "Poses", "ShadowingField", "SimOptions",
    "antenna_gain_dbi", "antenna_ids", "count_independent", "emitter_off", "observe",
    "raw_max_lines", "received_power_dbm", "simulate_lines_batch", "simulate_log", "traverse",
    "wavelength", "wrap_angle", "write_bag", "write_log",
]
