"""Type stubs of `fmfray._fmfray`, the Rust extension (python/src/lib.rs) that `import fmfray`
re-exports.

Units are SI; angles are degrees at this interface (as at the command line); forces and
coefficients are in the body frame (x forward, y right, z down) unless a column says otherwise.
"""

from collections.abc import Mapping, Sequence
from os import PathLike
from typing import Any, TypedDict

import numpy as np
import numpy.typing as npt

class Error(ValueError):
    """An input fmfray refuses: the message names the keyword and what it takes."""

class FmfrayWarning(UserWarning):
    """What a user must hear of a job's inputs: a mesh's import warnings, a Knudsen number below
    10 where the panel method is not valid. Issued through `warnings` (once per call site by the
    default filter); `warnings.simplefilter("ignore", fmfray.FmfrayWarning)` silences it."""

class Mesh:
    """A checked triangle mesh: vertices [m] in the mesh frame, CCW triangles, materials."""

    @staticmethod
    def load(path: str | PathLike[str], *, scale: float = ..., flip_normals: bool = ...,
             lenient: bool = ..., drop_degenerate: bool = ..., drop_duplicates: bool = ...) -> Mesh:
        """OBJ or STL with the command line's import checks; `scale` converts file units to m."""
    @staticmethod
    def from_arrays(vertices: npt.ArrayLike, triangles: npt.ArrayLike,
                    materials: Sequence[str] | None = None, **load_options: Any) -> Mesh:
        """(N, 3) float64 vertices [m], (M, 3) integer triangles, optional M material names."""
    @property
    def report(self) -> dict[str, Any]:
        """`fmfray info --format json`: triangles, areas [m²], bounding box [m], volume [m³], warnings."""
    @property
    def vertices(self) -> npt.NDArray[np.float64]:
        """(N, 3) [m], mesh frame."""
    @property
    def triangles(self) -> npt.NDArray[np.int64]:
        """(M, 3) vertex indices."""
    @property
    def material_names(self) -> list[str]: ...
    def __len__(self) -> int: ...
    def __reduce__(self) -> tuple[Any, tuple[bytes]]:
        """Pickles as its checked arrays (for Dask workers): no file read, no checks repeated."""

class Result:
    """A database: float64 columns named as the CSV's (alpha_deg, beta_deg, cd, cs, cl, cx, cy,
    cz, cmx, cmy, cmz, aref_m2, lref_m, aproj_m2, and the dimensional ones with altitude_km)."""

    @property
    def columns(self) -> list[str]: ...
    def __getitem__(self, name: str) -> npt.NDArray[np.float64]: ...
    def __len__(self) -> int: ...
    def to_dict(self) -> dict[str, npt.NDArray[np.float64]]: ...
    def to_pandas(self) -> Any:
        """A pandas.DataFrame of the columns (needs pandas)."""
    def to_csv(self) -> str:
        """Exactly what `fmfray sweep … --format csv` writes."""
    def to_json(self) -> str:
        """Exactly what `--format json` writes (a part for `merge` when run with shard="K/N")."""
    def to_mat(self) -> bytes:
        """Exactly what `--format mat` writes: ADBSat's AEDB struct `aedb` in MAT v7 bytes
        (sweep, tpmc, srp and merge results; `scipy.io.loadmat(io.BytesIO(r.to_mat()))`)."""
    @property
    def inputs(self) -> dict[str, Any]:
        """The inputs' JSON record (`inputs` of --format json)."""
    @property
    def panel_method(self) -> dict[str, npt.NDArray[np.float64]] | None:
        """TPMC: the panel method's columns at the same attitudes; None for a sweep."""

Angles = float | str | npt.ArrayLike
"""Degrees: a number, a sequence or array of numbers, or a 'start:end:step' string."""
Vec3 = tuple[float, float, float] | Sequence[float] | npt.ArrayLike
"""Three numbers (x, y, z)."""

class Hinge:
    """A hinged part as a database dimension: the panels of `material` (those whose centroid is
    on `side` of the origin, e.g. "y>0", when given) turned by `sense`·θ about `axis` through
    `point` (mesh frame, m) for each θ of `angles` [deg]; the database gains `NAME_deg`."""

    def __init__(self, name: str, *, material: str, axis: Vec3, point: Vec3, angles: Angles,
                 side: str | None = None, sense: float = 1.0) -> None: ...
    @property
    def name(self) -> str: ...
    @property
    def angles(self) -> list[float]: ...

def sweep(mesh: Mesh | str | PathLike[str], alpha: Angles | None = None,
          beta: Angles | None = None, progress: bool = False, *,
          model: str = "sentman", gas: str = "O", speed_ratio: float | None = None,
          velocity: float | None = None, molar_mass: float | None = None, t_inf: float = 1000.0,
          t_wall: float = 300.0, accommodation: float = 1.0, sigma_n: float = 1.0,
          sigma_t: float = 1.0, alpha_n: float = 1.0, nu: float = 1.0, phi0: float = 0.0,
          tr_convention: str = "koppenwallner",
          materials: dict[str, dict[str, float]] | None = None,
          aref: float | None = None, lref: float | None = None, ref_point: Vec3 | None = None,
          altitude_km: float | npt.ArrayLike | None = None, activity: str | None = None,
          date: str | None = None, lat: float = 0.0, lon: float = 0.0, f107: float | None = None,
          f107a: float | None = None, ap: float | None = None, inclination: float | None = None,
          arg_latitude: float = 0.0, species: str = "mean", accommodation_model: str = "constant",
          surface_mass: float = 65.0, ks: float = 2.4, hinges: Sequence[Hinge | Mapping[str, Any]] | None = None,
          shadow: str = "none", shadow_samples: int | None = None, map_res: int | None = None,
          backend: str = "auto", shard: str | tuple[int, int] | None = None,
          scale: float = 1.0, flip_normals: bool = False, drop_degenerate: bool = False,
          drop_duplicates: bool = False, lenient: bool = False) -> Result:
    """`fmfray sweep` on the library's typed job: α × β [deg] (default −30:30:5 × 0); the flow
    (`model`, `speed_ratio` or `velocity` [m/s] with `molar_mass` [g/mol], `t_inf`, `t_wall` [K],
    accommodations, Schamberg's `nu` and `phi0` [deg], per-material
    `materials={"array": {"accommodation": 0.9}}`), the reference (`aref` [m²], `lref` [m],
    `ref_point` [m, mesh frame]), the atmosphere (`altitude_km` [km], a number or an array: a
    database dimension), `hinges`, `shadow`, `backend`, `shard=(k, n)`; load options only with
    a path. Errors name the keyword. The numbers are the command line's, bit for bit; the GIL is
    released while it runs."""

def tpmc(mesh: Mesh | str | PathLike[str], alpha: Angles | None = None,
         beta: Angles | None = None, progress: bool = False, *, particles: int = ...,
         seed: int = 1, max_bounces: int = 100, batches: int = 64, injection: str = "tight",
         shadow: str = "raycast", **sweep_keywords: Any) -> Result:
    """`fmfray tpmc` on the library's typed job: the sweep's keywords (α default 0) plus the
    particles; the sweep's columns plus 1σ errors, particles, rays, multi_hit_frac, and
    `.panel_method` beside them. The same numbers as the command line for the same inputs
    (streams keyed by seed, attitude, particle). The GIL is released while it runs."""

def panels(mesh: Mesh | str | PathLike[str], alpha: float | None = None, beta: float | None = None,
           progress: bool = False, **sweep_keywords: Any) -> dict[str, npt.NDArray[Any]]:
    """`fmfray panels` on the library's typed job (the sweep's flow, atmosphere, shadow and
    backend keywords): per-panel fields of one attitude [deg], triangle order: cp, ctau,
    lit_fraction, incidence_deg [deg], material_id (int64), area_m2 [m²], (M, 3)
    force_per_area_body / force_per_area_mesh (F/q per area, body / mesh frame),
    centroid_body_m [m], normal_body; with altitude_km also pressure_pa, shear_pa [Pa]. The
    numbers of the cells of `--out FILE.vtk`."""

def env(*, altitude_km: float | str | npt.ArrayLike | None = None, profile: str | None = None,
        date: str | None = None, lat: float = 0.0, lon: float = 0.0, activity: str | None = None,
        f107: float | None = None, f107a: float | None = None, ap: float | None = None,
        inclination: float | None = None, arg_latitude: float = 0.0,
        lref: float = 1.0) -> Result:
    """`fmfray env` (NRLMSISE-00) on the library's typed job: the atmosphere at `altitude_km`
    [km] (a number, an array, or 'start:end:step'; `profile` the same); columns as --format csv
    (rho_kg_m3 [kg/m³], t_k [K], s, q_pa [Pa], kn for `lref` [m], n_<species>_m3 [1/m³],
    s_<species>); `.inputs` is --format json's list."""

def srp(mesh: Mesh | str | PathLike[str], sun_alpha: Angles | None = None,
        sun_beta: Angles | None = None, progress: bool = False, *, specular: float = 0.0,
        diffuse: float = 0.0, materials: dict[str, dict[str, float]] | None = None,
        shadow: str = "none", shadow_samples: int | None = None, map_res: int | None = None,
        solar_flux: float = 1361.0, distance_au: float = 1.0, aref: float | None = None,
        lref: float | None = None, ref_point: Vec3 | None = None, scale: float = 1.0,
        flip_normals: bool = False, drop_degenerate: bool = False,
        drop_duplicates: bool = False, lenient: bool = False) -> Result:
    """`fmfray srp` on the library's typed job: solar radiation pressure over the sunlight's
    direction of travel [deg] (the sweep's flow angles); reflectivities `specular`, `diffuse`
    and `materials={"array": {"specular": 0.05, "diffuse": 0.15}}`, `solar_flux` [W/m²],
    `distance_au` [AU]; the sweep's columns (cd along the light) and fd_n … mz_nm [N, N·m] at
    P = Φ/c."""

class Drive(TypedDict, total=False):
    """A turning part (the arrays of `dumping`, the tracking arrays of `orbit`): `material`'s
    panels (those on `side` of the origin, e.g. "y>0", when given) turned by `sense` (1 or −1)
    times the angle about `axis` through `point` [m] (mesh frame)."""
    material: str
    axis: Vec3
    point: Vec3
    side: str
    sense: float

def stability(mesh: Mesh | str | PathLike[str], *, cog: Vec3, inertia: Vec3,
              cog_scan: float | str | npt.ArrayLike | None = None, response: bool = False,
              initial_deg: Vec3 = (1, 1, 1), initial_rates: Vec3 = (0, 0, 0),
              orbits: float = 10.0, samples_per_orbit: int = 720, q_orbit: str = "constant",
              aref: float | None = None, lref: float | None = None, shadow: str = "none",
              backend: str = "auto", **flow_and_atmosphere: Any) -> dict[str, Any]:
    """`fmfray stability` on the library's typed job: --format json's document (trim [deg],
    derivatives [1/rad], k1–k3, a_p, a_y, conditions, verdict, reference, environment); `cog`
    [m, mesh frame] and `inertia` (Ix, Iy, Iz) [kg·m²] required; `altitude_km` gives q (else
    gravity gradient only); `cog_scan` x positions [m]; `response=True` integrates the
    linearised response (`initial_deg` [deg], `initial_rates` [deg/orbit], `orbits`,
    `samples_per_orbit`, `q_orbit` "constant" | "day-night:R" | "atmosphere"): its multipliers
    under "response", its angles (orbit, theta_deg, phi_deg, psi_deg arrays) under
    "response_rows"."""

def response(*, inertia: Vec3, a_p: float = 0.0, a_y: float = 0.0,
             initial_deg: Vec3 = (1, 1, 1), initial_rates: Vec3 = (0, 0, 0),
             orbits: float = 10.0, samples_per_orbit: int = 720,
             q_orbit: str = "constant") -> Result:
    """`fmfray response` on the library's typed job: the linearised attitude response of a given
    stiffness; columns orbit, theta_deg, phi_deg, psi_deg [deg]; `.inputs` holds the Floquet
    multipliers over one orbit."""

def dumping(mesh: Mesh | str | PathLike[str], progress: bool = False, *, cog: Vec3,
            altitude_km: float, offset_limit: float = 5.0, steps: int = 11,
            mass: float | None = None, arrays: Sequence[Drive] = (), array_limit: float = 30.0,
            aref: float | None = None, lref: float | None = None, shadow: str = "none",
            backend: str = "auto", **flow_and_atmosphere: Any) -> dict[str, Any]:
    """`fmfray dumping` on the library's typed job: --format json's document (trim [deg], q [Pa],
    period [s], per axis the torque range [N·m] at its attitude or array angle, the momentum per
    orbit [N·m·s] and drag increment [N], ΔV per year [m/s] with `mass` [kg])."""

def orbit(mesh: Mesh | str | PathLike[str], progress: bool = False, *, cog: Vec3,
          altitude_km: float, inclination: float, date: str, ltan: float | None = None,
          raan: float | None = None, track: Sequence[Drive] = (), sun_face: Vec3 | None = None,
          track_offset: float = 0.0, roll_offset: float = 0.0, pitch_offset: float = 0.0,
          yaw_offset: float = 0.0, night: str = "track", positions: int = 72,
          **flow_and_body: Any) -> dict[str, Any]:
    """`fmfray orbit` on the library's typed job: one circular orbit with sun-tracking arrays,
    --format json's document (inputs; summary: momentum per orbit [N·m·s], eclipse fraction,
    drag as flown and feathered [N], the offsets' effect; points: one dict per position).
    Angles [deg], `ltan` [h], `sun_face` mesh frame."""

def perigee(database: str | PathLike[str], progress: bool = False, *,
            inertia: Sequence[float], **options: Any) -> Result:
    """`fmfray perigee` on the library's typed job: the optimal manoeuvre through one perigee pass
    (docs/physics.md §9.2) from a table JSON or database CSV; `inertia` (Ixx, Iyy, Izz[, Ixy,
    Ixz, Iyz]) [kg·m²]; the command line's options as keywords with their units (`perigee_km`,
    `wheel_h0`, `cost`, `array="free"`, `array_range=(lo, hi)` [deg], `array_axis`, `sun_face`,
    `aero=False`, `intervals`, `tol`, …). Columns of the optimal history (t_s, altitude_km,
    q_pa, quaternion, Euler angles [deg], rates [deg/s], wheel momenta [N·m·s] and torques
    [N·m], array and flow angles [deg], torques [N·m]); `.to_json()` is --format json's
    document (inputs, summary, rows)."""

def render(mesh: Mesh | str | PathLike[str], alpha: float | None = None,
           beta: float | None = None, *, field: str = "cp",
           view: str | tuple[float, float] = "flow", size: int = 700,
           range: tuple[float, float] | None = None, shade: bool = True, edges: bool = False,
           **panels_keywords: Any) -> bytes:
    """`fmfray render` on the library's typed job: a PNG (bytes) of one per-panel field (cp,
    ctau, lit, incidence [deg], pressure, shear [Pa]: these need altitude_km) at α, β [deg],
    seen from `view` ("flow", "+x" … "-z", or (azimuth, elevation) [deg], mesh frame)."""

def merge(parts: Sequence[str]) -> Result:
    """`fmfray merge`: the whole run from its parts' JSON (`Result.to_json()` of runs with
    shard="K/N", any order), bit for bit the whole run's database."""

class Table:
    """`fmfray table`: coefficients over α, β (and one hinge) as tensor not-a-knot cubic splines
    with analytic derivatives [per radian]."""
    @staticmethod
    def build(database: Result | str | PathLike[str]) -> Table: ...
    @staticmethod
    def load(path: str | PathLike[str]) -> Table: ...
    def to_json(self) -> str: ...
    @property
    def aref_m2(self) -> float:
        """Reference area [m²] of the coefficients."""
    @property
    def lref_m(self) -> float:
        """Reference length [m] of the coefficients."""
    @property
    def axes(self) -> list[tuple[str, list[float]]]: ...
    def eval(self, alpha_deg: Any, beta_deg: Any, hinge_deg: Any = None) -> dict[str, Any]:
        """cd … cmz and d{coefficient}_d{axis} per radian at the points [deg]."""

def version() -> str: ...
