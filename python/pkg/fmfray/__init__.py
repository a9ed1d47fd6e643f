"""fmfray: free-molecular-flow aerodynamics of satellites from Python.

Every command of the command line has its function (`sweep`, `tpmc`, `panels`, `render`, `env`,
`srp`, `stability`, `response`, `dumping`, `orbit`, `perigee`, `merge`, and `Table` for `table`),
run by the same Rust code with the same defaults, checks and numbers. Each takes typed values
(numbers, tuples, NumPy arrays, dicts, `Hinge`, enum names as strings), builds the library's job
(`fmfray::jobs`) directly, and raises `fmfray.Error` naming the keyword and what it takes.
Units are SI; angles are degrees at this interface; coefficients and forces are in the body
frame (x forward, y right, z down) unless a name says otherwise. `fmfray.distributed` spreads
sweeps and TPMC runs over a Dask cluster; `fmfray.basilisk` flies the aerodynamics in a Basilisk
simulation; `Result.to_mat()` gives ADBSat's AEDB for MATLAB. README, "Python", has examples.
"""

from ._fmfray import (
    Error,
    FmfrayWarning,
    Hinge,
    Mesh,
    Result,
    Table,
    env,
    dumping,
    merge,
    orbit,
    panels,
    perigee,
    render,
    response,
    srp,
    stability,
    sweep,
    tpmc,
    version,
)

__all__ = [
    "Error",
    "FmfrayWarning",
    "Hinge",
    "Mesh",
    "Result",
    "Table",
    "env",
    "dumping",
    "merge",
    "orbit",
    "panels",
    "perigee",
    "render",
    "response",
    "srp",
    "stability",
    "sweep",
    "tpmc",
    "version",
]
