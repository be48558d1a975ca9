"""Impact studies with the PointMassImpact FMU, driven through fmpy.

    >>> from point_mass_impact import run_impacts
    >>> r = run_impacts([{"tangential_damping": "equal_to_normal", "v_i": 10, "alpha_1_deg": 30}])
    >>> float(r.R_et_last[0])   # the DEM default always rebounds backward: R_et = -R_en
    -0.028375...

`run_impacts` runs a table of cases (one impact each) serially, in worker processes or
on a Dask cluster (every value checked against the FMU's ranges first; a bad row is an
error row, `r.error.notna()`); `trajectory` samples one case's time history; `python -m
point_mass_impact.studies NAME` runs the studies (figures, table1, incidence,
design-chart, rockfall, monte-carlo).
"""

from .batch import run_impacts
from .fmu import RESULT_COLUMNS, Runner, default_fmu
from .trajectory import TrajectoryError, trajectory
from .validate import InputError

__all__ = ["run_impacts", "trajectory", "TrajectoryError", "InputError", "Runner", "default_fmu", "RESULT_COLUMNS"]
