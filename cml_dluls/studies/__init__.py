"""Design studies: many runs of one case over parameters, on dask.distributed.

* :mod:`.parameters` -- the parameters a study may vary (names, units, deck fields);
* :mod:`.metrics` -- the metrics of a run from its output tables;
* :mod:`.criterion` -- threshold criteria (expressions of metrics);
* :mod:`.bisection` -- the deterministic bisection of a threshold study;
* :mod:`.definition` -- a study file read and checked (:class:`~.definition.Study`);
* :mod:`.task` -- one run as a worker executes it;
* :mod:`.driver` -- :func:`~.driver.sweep`, the study on a dask cluster;
* :mod:`.progress` -- the progress bar.

``cml-dluls sweep FILE`` and :func:`cml_dluls.sweep` call :func:`.driver.sweep`.
"""
from __future__ import annotations
