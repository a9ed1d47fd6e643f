"""fmfray: free-molecular-flow aerodynamics of satellites from Python.

The functions are the command line's (`fmfray sweep|tpmc|panels|env|stability|orbit|srp|merge`), run by
the same Rust code, with the same defaults, checks and numbers. `sweep`, `tpmc`, `srp` and `env` take typed
values (numbers, tuples, NumPy arrays, dicts, `Hinge`) and build the library's jobs directly; their
errors name the keyword. The others still take the command line's option names (with `_` for `-`).
Units are SI; angles are degrees at this interface; coefficients and forces are in the body
frame (x forward, y right, z down) unless a name says otherwise. `fmfray.distributed` spreads
sweeps and TPMC runs over a Dask cluster. README, "Python", has examples.
"""

from ._fmfray import (
    Error,
    Hinge,
    Mesh,
    Result,
    Table,
    env,
    merge,
    orbit,
    panels,
    srp,
    stability,
    sweep,
    tpmc,
    version,
)

__all__ = [
    "Error",
    "Hinge",
    "Mesh",
    "Result",
    "Table",
    "env",
    "merge",
    "orbit",
    "panels",
    "srp",
    "stability",
    "sweep",
    "tpmc",
    "version",
]
