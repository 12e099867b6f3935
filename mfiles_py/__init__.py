"""Python/matplotlib equivalents of the v5.1 MATLAB post-processors.

``displaceLUL(n1, n2, comment1..4)``, ``displaceSHOCK(n1, n2)``, ``force(n1, n2)``,
``cestat(n1, n2)``, ``lulbehav(n1, n2)``, ``actmot(n1, n2)``: same names and arguments as
the m-files (manual Appendix A.7); each reads the output files of the current directory
(or ``path=``), returns the matplotlib Figure and writes a PNG with ``save=``.
"""
from ._data import RunOutputs
from .figures import actmot, cestat, displaceLUL, displaceSHOCK, force, lulbehav
from .timestep import timestep

#: The m-file figures by name, as ``cml-dluls plot --what NAME`` selects them (``timestep``,
#: the steps of an adaptive run, has no m-file counterpart and is not listed here).
FIGURES = {f.__name__: f for f in (displaceLUL, displaceSHOCK, force, cestat, lulbehav, actmot)}

__all__ = ["displaceLUL", "displaceSHOCK", "force", "cestat", "lulbehav", "actmot", "timestep", "FIGURES", "RunOutputs"]
