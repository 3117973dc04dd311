"""The drop: cases, the run, the callback's state, the histories and the metrics.

:mod:`~mjgear.simulation.cases` (``DropCase``) → :mod:`~mjgear.simulation.drop`
(``mjgear.drop``: build, run, measure) → :mod:`~mjgear.simulation.runner` (the model run
from touchdown, the energy ledger, the recorder), with :mod:`~mjgear.simulation.controller`
(hinge and damper state), :mod:`~mjgear.simulation.friction` (the ground friction law) and
:mod:`~mjgear.simulation.unloading` (the residual set) → :mod:`~mjgear.simulation.history`
(``DropHistory``) → :mod:`~mjgear.simulation.metrics` (``DropMetrics``);
:mod:`~mjgear.simulation.convergence` runs a drop on three meshes. Imports:
:mod:`mjgear.model` and below, :mod:`mjgear.kernels`.
"""
