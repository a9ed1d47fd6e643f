//! Raw command-line flags (clap). Checked and turned into a run by [`super::config`].
//!
//! Doc comments here are the `--help` text, so unit brackets such as `[m]` stay unescaped.
#![allow(
    rustdoc::broken_intra_doc_links,
    reason = "doc comments are clap help text with unit brackets"
)]

use clap::{Args, Parser, Subcommand};
use std::path::PathBuf;

/// fmfray: free-molecular-flow forces and torques on satellites.
#[derive(Parser, Debug)]
#[command(name = "fmfray", version, about, long_about = None)]
pub struct Cli {
    /// No input echo, notes, progress or summaries on stderr, for every command (before or
    /// after the command name; warnings and errors still print).
    #[arg(long, short, global = true)]
    pub quiet: bool,
    /// The command.
    #[command(subcommand)]
    pub command: Command,
}

/// The commands.
#[derive(Subcommand, Debug)]
pub enum Command {
    /// Print a mesh's triangle count, area, bounding box, closedness, volume, materials, warnings.
    Info(InfoArgs),
    /// Build an aerodynamic database over an α/β grid.
    Sweep(Box<SweepArgs>),
    /// Generate reference meshes (`fmfray mesh all --dir meshes` regenerates the shipped ones).
    Mesh(MeshGenArgs),
    /// The free stream from NRLMSISE-00 at an altitude, date and solar activity.
    Env(EnvArgs),
    /// Trim, stability derivatives, aerodynamic stiffness and the pitch / roll–yaw stability
    /// conditions with gravity gradient (docs/physics.md §9).
    Stability(Box<StabilityArgs>),
    /// Time response of the linearised pitch and roll–yaw equations (CSV on stdout, Floquet
    /// multipliers on stderr).
    Response(ResponseArgs),
    /// Momentum-dumping capacity: torque per axis from attitude offsets or solar-array angles,
    /// momentum per orbit, and the drag it costs (docs/physics.md §9.1).
    Dumping(Box<DumpingArgs>),
    /// One circular orbit with sun-tracking solar arrays: torque per axis along the orbit, the
    /// momentum per orbit, eclipses, and the drag of tracking vs feathered arrays (CSV per
    /// position; summary on stderr or in --format json; docs/physics.md §9.3).
    Orbit(Box<OrbitArgs>),
    /// Test-particle Monte Carlo with multiple reflections: the sweep's CSV plus 1-σ errors,
    /// optionally side by side with the panel method (`--compare`).
    Tpmc(Box<TpmcArgs>),
    /// Per-panel fields at one attitude as a VTK file for ParaView (.vtu or .vtk).
    Panels(Box<PanelsArgs>),
    /// Solar radiation pressure coefficients over the sunlight's α/β grid (the sweep's columns,
    /// with the light's direction of travel in place of the gas velocity; docs/physics.md §11).
    Srp(Box<SrpArgs>),
    /// Plot C_D, C_L, C_S and C_m over α, one curve per β, from a database CSV (.png or .svg).
    Plot(PlotArgs),
    /// Join the parts of `sweep --shard K/N --format json` into the whole run's database.
    Merge(MergeArgs),
    /// A smooth aerodynamic table (tensor not-a-knot cubic splines over α, β and optionally one
    /// hinge angle, with analytic derivatives): `table build` from a database, `table eval` at
    /// points (docs/physics.md §9.4).
    #[command(subcommand)]
    Table(TableCommand),
    /// Optimal attitude manoeuvre through the perigee pass of a transfer orbit (thesis ch. 6):
    /// the Gauss pseudospectral method over a smooth aerodynamic table, reaction wheels,
    /// gravity gradient; CSV history, JSON summary, plots (docs/physics.md §9.2). A pass that
    /// is not accepted (KKT residuals, re-flight or the iteration cap outside tolerance) still
    /// writes its outputs, marked `accepted: false` with the reasons in the JSON and the
    /// summary, says why on stderr (under -q too) and exits with status 3.
    Perigee(Box<PerigeeArgs>),
    /// Picture of the mesh coloured by a panel field, with a colour bar (.png).
    Render(Box<RenderArgs>),
    /// Run a case file (TOML): every option of sweep, tpmc, panels, render, stability, dumping,
    /// orbit, srp and plot from a file.
    Run(RunArgs),
    /// Time every shadow method on meshes and compare them with a high-resolution reference
    /// (a markdown table on stdout).
    BenchShadow(Box<BenchShadowArgs>),
}

/// The body about its centre of mass, shared by the attitude commands (`stability`, `dumping`).
#[derive(Args, Debug, Clone)]
pub struct BodyOpts {
    /// Mesh options.
    #[command(flatten)]
    pub mesh: MeshOpts,
    /// Flow and model.
    #[command(flatten)]
    pub flow: FlowOpts,
    /// Atmosphere and orbit (gives q and the orbit rate).
    #[command(flatten)]
    pub env: EnvOpts,
    /// Centre of mass x,y,z [m], mesh frame (the moment reference point).
    #[arg(long, allow_hyphen_values = true)]
    pub cog: String,
    /// Reference area A_ref [m²] [default: frontal area at α = β = 0].
    #[arg(long)]
    pub aref: Option<f64>,
    /// Reference length L_ref [m] [default: body length along x].
    #[arg(long)]
    pub lref: Option<f64>,
    /// Shadow method: none, panel (ADBSat's rule), panel-strict, raycast, map.
    #[arg(long, default_value = "none")]
    pub shadow: String,
    /// Where raycast and map shadows run: cpu, gpu (any adapter; fails without one), auto (a
    /// hardware GPU when one exists, else the CPU).
    #[arg(long, default_value = "auto")]
    pub backend: String,
}

/// `fmfray stability`.
#[derive(Args, Debug)]
pub struct StabilityArgs {
    /// The body (without --altitude-km: gravity gradient only).
    #[command(flatten)]
    pub body: BodyOpts,
    /// Principal moments of inertia Ix,Iy,Iz [kg·m²] (body axes).
    #[arg(long)]
    pub inertia: String,
    /// Output format: text or json.
    #[arg(long, default_value = "text")]
    pub format: String,
    /// Draw the σ_x–σ_z stability map for this body's aerodynamic stiffness (.png or .svg).
    #[arg(long)]
    pub map: Option<PathBuf>,
    /// Scan the centre of mass along x (mesh frame) x0:x1:dx [m]: C_mα and C_nβ per position
    /// and the neutral point, added to the output.
    #[arg(long, allow_hyphen_values = true)]
    pub cog_scan: Option<String>,
    /// Plot of the --cog-scan (.png or .svg).
    #[arg(long)]
    pub cog_scan_plot: Option<PathBuf>,
    /// Integrate the linearised response with this body's a_p, a_y and write the angles (CSV).
    #[arg(long)]
    pub response: Option<PathBuf>,
    /// Plot of the --response angles (.png or .svg).
    #[arg(long)]
    pub response_plot: Option<PathBuf>,
    /// Time-response settings (with --response).
    #[command(flatten)]
    pub integrate: IntegrateOpts,
}

/// Time-response settings (shared by `response` and `stability --response`).
#[derive(Args, Debug, Clone)]
pub struct IntegrateOpts {
    /// Initial pitch, roll, yaw [deg] as θ,φ,ψ.
    #[arg(long, default_value = "1,1,1", allow_hyphen_values = true)]
    pub initial_deg: String,
    /// Initial rates dθ/dt, dφ/dt, dψ/dt relative to the orbital frame [deg per orbit]
    /// (1 deg/orbit = n·1°/2π).
    #[arg(long, default_value = "0,0,0", allow_hyphen_values = true)]
    pub initial_rates: String,
    /// Orbits to integrate.
    #[arg(long, default_value_t = 10.0)]
    pub orbits: f64,
    /// Output rows per orbit (the integrator picks its own steps: RK4 with error control).
    #[arg(long, default_value_t = 720)]
    pub samples_per_orbit: usize,
    /// Dynamic pressure around the orbit: constant, day-night:R (q ∝ 1 + ε cos τ,
    /// ε = (R−1)/(R+1)), or atmosphere (NRLMSISE-00 along the circular orbit; stability only,
    /// with --altitude-km).
    #[arg(long, default_value = "constant")]
    pub q_orbit: String,
}

/// `fmfray response`.
#[derive(Args, Debug)]
pub struct ResponseArgs {
    /// The global `-q/--quiet` ([`Cli::quiet`]), set by [`crate::cli::run`]: no Floquet summary.
    #[arg(skip)]
    pub quiet: bool,
    /// Principal moments of inertia Ix,Iy,Iz [kg·m²].
    #[arg(long)]
    pub inertia: String,
    /// Mean pitch aerodynamic stiffness a_p (from `fmfray stability`) [–].
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    pub a_p: f64,
    /// Mean yaw aerodynamic stiffness a_y [–].
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    pub a_y: f64,
    /// Time-response settings.
    #[command(flatten)]
    pub integrate: IntegrateOpts,
    /// Plot of the angles over time (.png or .svg).
    #[arg(long)]
    pub plot: Option<PathBuf>,
}

/// `fmfray dumping`.
#[derive(Args, Debug)]
pub struct DumpingArgs {
    /// The body (`--altitude-km` is required: it sets q and the orbit period).
    #[command(flatten)]
    pub body: BodyOpts,
    /// Largest attitude offset from trim in α and β [deg].
    #[arg(long, default_value_t = 5.0, allow_hyphen_values = true)]
    pub offset_limit: f64,
    /// Offsets per angle across ±limit.
    #[arg(long, default_value_t = 11)]
    pub steps: usize,
    /// Spacecraft mass [kg], for the ΔV per year of the drag increment.
    #[arg(long, allow_hyphen_values = true)]
    pub mass: Option<f64>,
    /// An articulated solar array as the control instead of the attitude, repeatable:
    /// MATERIAL[@x>0|@x<0|@y>0|@y<0|@z>0|@z<0]:axis=AX,AY,AZ:point=PX,PY,PZ[:sense=-1]
    /// (mesh frame; @… keeps the panels whose centroid is on that side; two wings with opposite
    /// senses turn differentially), e.g. --array 'array@y>0:axis=0,1,0:point=0,0,0'.
    #[arg(long = "array", value_name = "SPEC", allow_hyphen_values = true)]
    pub arrays: Vec<String>,
    /// Largest array angle θ [deg] for --array (θ runs over ±limit in --steps values).
    #[arg(long, default_value_t = 30.0, allow_hyphen_values = true)]
    pub array_limit: f64,
    /// Output format: text or json.
    #[arg(long, default_value = "text")]
    pub format: String,
    /// The global `-q/--quiet` ([`Cli::quiet`]), set by [`crate::cli::run`]: no progress bar.
    #[arg(skip)]
    pub quiet: bool,
}

/// `fmfray perigee`.
#[derive(Args, Debug)]
pub struct PerigeeArgs {
    /// The aerodynamics: a table (`fmfray table build`, .json) or a database CSV (`fmfray sweep`
    /// or `tpmc`, built into a table here) over α, β and optionally the arrays' hinge angle,
    /// with moments about the centre of mass (give the sweep `--ref-point`).
    pub database: PathBuf,
    /// Perigee altitude [km] over the equatorial radius.
    #[arg(long, default_value_t = 250.0)]
    pub perigee_km: f64,
    /// Apogee altitude [km].
    #[arg(long, default_value_t = 35_786.0)]
    pub apogee_km: f64,
    /// Inclination [deg].
    #[arg(long, default_value_t = 27.0)]
    pub inclination: f64,
    /// Right ascension of the ascending node [deg].
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    pub raan: f64,
    /// Argument of perigee [deg].
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    pub arg_perigee: f64,
    /// The pass is the arc below this altitude [km].
    #[arg(long, default_value_t = 500.0)]
    pub ceiling_km: f64,
    /// Perigee epoch (ISO 8601 UTC): the Sun, the Earth's turn and NRLMSISE-00's solar drivers.
    #[arg(long, default_value = "2024-03-20T12:00:00Z")]
    pub date: String,
    /// Previous day's F10.7 [sfu] (with --f107a and --ap; else the embedded record for --date).
    #[arg(long)]
    pub f107: Option<f64>,
    /// 81-day average F10.7 [sfu].
    #[arg(long)]
    pub f107a: Option<f64>,
    /// Daily Ap.
    #[arg(long)]
    pub ap: Option<f64>,
    /// Inertia about the centre of mass, body axes [kg·m²]: IXX,IYY,IZZ[,IXY,IXZ,IYZ] with
    /// products I_xy = ∫xy dm (the tensor's off-diagonal entries are −I_xy).
    #[arg(long, allow_hyphen_values = true)]
    pub inertia: String,
    /// Wheel set: orthogonal (three on the body axes) or pyramid (four about body z).
    #[arg(long, default_value = "orthogonal")]
    pub wheels: String,
    /// The pyramid's wheel elevation from the x–y plane [deg].
    #[arg(long, default_value_t = 35.26)]
    pub pyramid_deg: f64,
    /// Momentum limit per wheel [N·m·s].
    #[arg(long, default_value_t = 50.0)]
    pub wheel_momentum: f64,
    /// Torque limit per wheel [N·m].
    #[arg(long, default_value_t = 0.2)]
    pub wheel_torque: f64,
    /// Wheel momenta at entry [N·m·s], one per wheel (default: zero).
    #[arg(long, allow_hyphen_values = true)]
    pub wheel_h0: Option<String>,
    /// What to minimise: final (momentum left at exit), integral (mean square through the
    /// pass), peak (largest wheel momentum), effort (½∫|τ|²).
    #[arg(long, default_value = "final")]
    pub cost: String,
    /// Weight of the control-effort term added to the final/integral/peak costs (regularises
    /// singular arcs).
    #[arg(long, default_value_t = 1e-3)]
    pub effort_weight: f64,
    /// Body-rate limit per axis [deg/s].
    #[arg(long, default_value_t = 0.5)]
    pub rate_max: f64,
    /// The arrays: fixed (at --array-angle) or free (the angle a state, its rate a control).
    #[arg(long, default_value = "fixed")]
    pub array: String,
    /// The array angle [deg]: held (fixed) or at entry (free); the table's hinge value.
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    pub array_angle: f64,
    /// Free array: the angle's range LO:HI [deg] (default: the table's hinge range).
    #[arg(long, allow_hyphen_values = true)]
    pub array_range: Option<String>,
    /// Free array: the most rate [deg/s].
    #[arg(long, default_value_t = 1.0)]
    pub array_rate: f64,
    /// Free array: the hinge axis (mesh frame, the table's hinge sense), e.g. 0,1,0.
    #[arg(long, allow_hyphen_values = true)]
    pub array_axis: Option<String>,
    /// Free array: the cells' normal at angle 0 (mesh frame), e.g. 0,0,1.
    #[arg(long, allow_hyphen_values = true)]
    pub sun_face: Option<String>,
    /// Free array: the largest Sun incidence on the cells in sunlight [deg] (90: no constraint).
    #[arg(long, default_value_t = 90.0)]
    pub sun_max_deg: f64,
    /// No aerodynamic torque.
    #[arg(long)]
    pub no_aero: bool,
    /// No gravity-gradient torque.
    #[arg(long)]
    pub no_gravity_gradient: bool,
    /// Collocation intervals.
    #[arg(long, default_value_t = 50)]
    pub intervals: usize,
    /// Legendre–Gauss points per interval.
    #[arg(long, default_value_t = 8)]
    pub nodes: usize,
    /// NLP tolerance.
    #[arg(long, default_value_t = 1e-8)]
    pub tol: f64,
    /// The most NLP iterations.
    #[arg(long, default_value_t = 500)]
    pub max_iter: usize,
    /// Output format: csv (history) or json (inputs, summary, history).
    #[arg(long, default_value = "csv")]
    pub format: String,
    /// Output file (written whole or not at all) [default: stdout].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// The JSON summary to this file too.
    #[arg(long)]
    pub summary: Option<PathBuf>,
    /// Plot wheel momentum (optimal and nominal), attitude and flow angles (.png or .svg).
    #[arg(long)]
    pub plot: Option<PathBuf>,
    /// The global `-q/--quiet`.
    #[arg(skip)]
    pub quiet: bool,
}

/// `fmfray orbit`.
#[derive(Args, Debug)]
pub struct OrbitArgs {
    /// The body (`--altitude-km`, `--inclination` and `--date` are required: they set the
    /// orbit, the Sun and the atmosphere along it).
    #[command(flatten)]
    pub body: BodyOpts,
    /// A sun-tracking array, repeatable: `dumping --array`'s syntax,
    /// MATERIAL[@x>0|…|@z<0]:axis=AX,AY,AZ:point=PX,PY,PZ[:sense=-1] (mesh frame).
    #[arg(long = "track", value_name = "SPEC", allow_hyphen_values = true)]
    pub track: Vec<String>,
    /// The arrays' cell-side normal at θ = 0, NX,NY,NZ (mesh frame; ⟂ every hinge axis).
    #[arg(long, allow_hyphen_values = true)]
    pub sun_face: Option<String>,
    /// Local time of the ascending node [h] (0–24), e.g. 6 for a dawn–dusk orbit.
    #[arg(long, conflicts_with = "raan", allow_hyphen_values = true)]
    pub ltan: Option<f64>,
    /// Right ascension of the ascending node [deg] (equatorial frame of date) instead of --ltan.
    #[arg(long, allow_hyphen_values = true)]
    pub raan: Option<f64>,
    /// Offset of the arrays from sun pointing [deg] (times each array's sense: opposite senses
    /// make it differential), the control.
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    pub track_offset: f64,
    /// Roll offset of the attitude from the orbital frame [deg].
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    pub roll_offset: f64,
    /// Pitch offset [deg].
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    pub pitch_offset: f64,
    /// Yaw offset [deg].
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    pub yaw_offset: f64,
    /// The arrays in the Earth's shadow: track (keep following the Sun's direction), feather
    /// (edge-on to the flow) or hold (the last sunlit angle).
    #[arg(long, default_value = "track")]
    pub night: String,
    /// Positions around the orbit, equally spaced in argument of latitude from the node.
    #[arg(long, default_value_t = 72)]
    pub positions: usize,
    /// Output format: csv (the table; the summary on stderr) or json (summary and table).
    #[arg(long, default_value = "csv")]
    pub format: String,
    /// Output file (written whole or not at all) [default: stdout].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Plot of the torque and accumulated momentum over the orbit (.png or .svg).
    #[arg(long)]
    pub plot: Option<PathBuf>,
    /// The global `-q/--quiet` ([`Cli::quiet`]), set by [`crate::cli::run`].
    #[arg(skip)]
    pub quiet: bool,
}

/// `fmfray bench-shadow`.
#[derive(Args, Debug)]
pub struct BenchShadowArgs {
    /// Meshes [default: generated box-wings of ~1k, 10k, 100k and 1M triangles, then the shipped
    /// box_wing.obj and cubesat_3u_panels.obj].
    pub meshes: Vec<PathBuf>,
    /// Factor from file units to metres for the given meshes.
    #[arg(long, default_value_t = 1.0)]
    pub scale: f64,
    /// Flow and model.
    #[command(flatten)]
    pub flow: FlowOpts,
    /// Attitudes per mesh (the time is their median).
    #[arg(long, default_value_t = 5)]
    pub attitudes: usize,
    /// Time cap per attitude [s]: slower methods are marked instead of run.
    #[arg(long, default_value_t = 10.0)]
    pub time_cap: f64,
    /// Only the generated meshes up to 100k triangles.
    #[arg(long)]
    pub quick: bool,
    /// Compute backend for the shadow map: cpu (twin), gpu (any adapter), auto (hardware only).
    #[arg(long, default_value = "auto")]
    pub backend: String,
}

/// How to read the mesh (shared by every command that loads one).
#[derive(Args, Debug, Clone)]
pub struct MeshOpts {
    /// Mesh file (.obj or .stl), in the mesh frame: x forward, y left, z up.
    pub mesh: PathBuf,
    /// Factor from file units to metres (0.001 for a CAD mesh in mm).
    #[arg(long, default_value_t = 1.0)]
    pub scale: f64,
    /// Reverse the winding of every triangle (for meshes whose normals point inward).
    #[arg(long)]
    pub flip_normals: bool,
    /// Drop zero-area triangles with a warning instead of failing.
    #[arg(long)]
    pub drop_degenerate: bool,
    /// Drop faces that repeat an earlier face (same three vertices, same winding) with a
    /// warning; without it they are kept and counted in the warning.
    #[arg(long)]
    pub drop_duplicates: bool,
    /// Report inconsistent winding as a warning instead of an error.
    #[arg(long)]
    pub lenient: bool,
}

/// The flow and the gas–surface interaction model (shared by every command that integrates).
#[derive(Args, Debug, Clone)]
pub struct FlowOpts {
    /// GSI model: newton, maxwell, schaaf-chambre, storch, sentman, cook, dria, cll, schamberg.
    #[arg(long, default_value = "sentman")]
    pub model: String,
    /// Speed ratio s = V / sqrt(2kT∞/m) [default 8, the thesis reference case].
    #[arg(long, conflicts_with = "velocity", allow_hyphen_values = true)]
    pub speed_ratio: Option<f64>,
    /// Relative speed V [m/s]; s then follows from --molar-mass and --t-inf.
    #[arg(long, allow_hyphen_values = true)]
    pub velocity: Option<f64>,
    /// Molar mass M [g/mol] for --velocity [default: that of --gas].
    #[arg(long, requires = "velocity", allow_hyphen_values = true)]
    pub molar_mass: Option<f64>,
    /// Free-stream temperature T∞ [K].
    #[arg(long, default_value_t = 1000.0, allow_hyphen_values = true)]
    pub t_inf: f64,
    /// Wall temperature T_w [K].
    #[arg(long, default_value_t = 300.0, allow_hyphen_values = true)]
    pub t_wall: f64,
    /// Energy accommodation α_E in [0, 1] (maxwell: diffuse fraction; sentman, cook, dria,
    /// schamberg).
    #[arg(long, default_value_t = 1.0, allow_hyphen_values = true)]
    pub accommodation: f64,
    /// Normal momentum accommodation σ_n (schaaf-chambre, storch).
    #[arg(long, default_value_t = 1.0, allow_hyphen_values = true)]
    pub sigma_n: f64,
    /// Tangential momentum accommodation σ_t (schaaf-chambre, storch, cll).
    #[arg(long, default_value_t = 1.0, allow_hyphen_values = true)]
    pub sigma_t: f64,
    /// CLL normal energy accommodation α_n in (0, 1].
    #[arg(long, default_value_t = 1.0, allow_hyphen_values = true)]
    pub alpha_n: f64,
    /// Schamberg's beam-direction exponent ν ≥ 0: cos θ_r = (cos θ)^ν with θ, θ_r from the
    /// surface plane (1 specular, large ν toward the normal).
    #[arg(long, default_value_t = 1.0, allow_hyphen_values = true)]
    pub nu: f64,
    /// Schamberg's beam half-width φ₀ [deg] in [0, 90] (0 a pencil beam, 90 the cosine law).
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    pub phi0: f64,
    /// Sentman T_r convention: koppenwallner (T_r/T∞ = (1−α_E)s²/2 + α_E τ_w) or moe (2s²/3).
    #[arg(long, default_value = "koppenwallner")]
    pub tr_convention: String,
    /// Gas species: O, N2, O2, N, He, H, Ar (CLL fit; molar mass for --velocity).
    #[arg(long, default_value = "O")]
    pub gas: String,
    /// Per-material parameters, repeatable: NAME:key=value[,key=value...] with keys
    /// accommodation, sigma-n, sigma-t, alpha-n, t-wall, nu, phi0 (e.g. --material array:accommodation=0.9).
    #[arg(long = "material", value_name = "NAME:KEY=VALUE,...")]
    pub materials: Vec<String>,
}

/// `--altitude-km`: one altitude \[km\], or a list `a,b,c` / range `start:end:step` (a
/// database dimension of `sweep`; `env` takes it as a profile; the other commands one value).
#[derive(Clone, Debug, PartialEq)]
pub struct Altitudes(pub Vec<f64>);

impl std::str::FromStr for Altitudes {
    type Err = String;
    fn from_str(text: &str) -> std::result::Result<Self, String> {
        if text.contains([',', ':']) {
            return crate::database::parse_range("--altitude-km", text)
                .map(Altitudes)
                .map_err(|e| e.to_string().replace("-30:30:5", "150:600:50 km"));
        }
        text.trim()
            .parse::<f64>()
            .map(|h| Altitudes(vec![h]))
            .map_err(|_| {
                format!("'{text}': an altitude in km, a list a,b,c or a range start:end:step")
            })
    }
}

/// The atmosphere (NRLMSISE-00, in process) and orbit. Giving `--altitude-km` replaces
/// `--speed-ratio`, `--velocity` and `--t-inf`.
#[derive(Args, Debug, Clone)]
pub struct EnvOpts {
    /// Geodetic altitude [km] (80–1000): derive V, T∞ and the composition from NRLMSISE-00.
    /// `sweep` also takes a list a,b,c or a range start:end:step: the database gains an
    /// altitude_km column and the environment beside the coefficients.
    #[arg(long, conflicts_with_all = ["speed_ratio", "velocity"], allow_hyphen_values = true)]
    pub altitude_km: Option<Altitudes>,
    /// Solar and geomagnetic activity: low (F10.7 = F10.7A = 65, Ap = 0), moderate (140, 15) or
    /// high (250, 45), ECSS-E-ST-10-04C's levels; instead of --f107/--f107a/--ap.
    #[arg(long, conflicts_with_all = ["f107", "f107a", "ap"])]
    pub activity: Option<String>,
    /// Date and time, ISO 8601 UTC (e.g. 2024-05-10T12:00:00Z) [default: day 172, 29000 s UT].
    /// (Needs `--altitude-km`, or `fmfray env --profile`; checked by `EnvOpts::resolve`.)
    #[arg(long)]
    pub date: Option<String>,
    /// Latitude [deg north].
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    pub lat: f64,
    /// Longitude [deg east].
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    pub lon: f64,
    /// Previous day's F10.7 [sfu] (with --f107a and --ap; else the embedded record for --date,
    /// or 150/150/4 without a date).
    #[arg(long, allow_hyphen_values = true)]
    pub f107: Option<f64>,
    /// 81-day centred average F10.7 [sfu].
    #[arg(long, allow_hyphen_values = true)]
    pub f107a: Option<f64>,
    /// Daily Ap.
    #[arg(long, allow_hyphen_values = true)]
    pub ap: Option<f64>,
    /// Orbit inclination [deg]: the atmosphere co-rotates with the Earth (docs/physics.md §8).
    #[arg(long, allow_hyphen_values = true)]
    pub inclination: Option<f64>,
    /// Argument of latitude [deg] along the orbit (sets the cross-track wind).
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    pub arg_latitude: f64,
    /// mean: one mean gas at s(m̄); each: every species at its own s_j, summed by mass fraction.
    #[arg(long, default_value = "mean")]
    pub species: String,
    /// Energy accommodation: constant (--accommodation), goodman (mass ratio), sesam (Goodman +
    /// atomic-oxygen Langmuir adsorption), docs/physics.md §5.
    #[arg(long, default_value = "constant")]
    pub accommodation_model: String,
    /// Surface molar mass for goodman/sesam [g/mol] (ADBSat: 65).
    #[arg(long, default_value_t = 65.0)]
    pub surface_mass: f64,
    /// Goodman's K_s (2.4 Goodman & Wachman; 3.6 Cook).
    #[arg(long, default_value_t = 2.4)]
    pub ks: f64,
}

/// `fmfray env`.
#[derive(Args, Debug)]
pub struct EnvArgs {
    /// Atmosphere and orbit.
    #[command(flatten)]
    pub env: EnvOpts,
    /// Reference length for the Knudsen number [m].
    #[arg(long, default_value_t = 1.0)]
    pub lref: f64,
    /// A table over altitude instead: start:end:step [km].
    #[arg(long)]
    pub profile: Option<String>,
    /// Output format: text, csv or json.
    #[arg(long, default_value = "text")]
    pub format: String,
}

/// Reference quantities.
#[derive(Args, Debug, Clone)]
pub struct RefOpts {
    /// Reference area A_ref [m²] [default: frontal area at α = β = 0].
    #[arg(long, allow_hyphen_values = true)]
    pub aref: Option<f64>,
    /// Reference length L_ref [m] [default: body length along x].
    #[arg(long, allow_hyphen_values = true)]
    pub lref: Option<f64>,
    /// Moment reference point x,y,z [m], mesh frame [default: 0,0,0].
    #[arg(long, allow_hyphen_values = true)]
    pub ref_point: Option<String>,
}

/// `fmfray info`.
#[derive(Args, Debug)]
pub struct InfoArgs {
    /// Mesh options.
    #[command(flatten)]
    pub mesh: MeshOpts,
    /// Output format: text or json.
    #[arg(long, default_value = "text")]
    pub format: String,
    /// Print where the load spent its time (read, parse, weld, checks) on stderr.
    #[arg(long)]
    pub timing: bool,
}

/// Hinged parts turned through lists of angles: database dimensions of `sweep` and `tpmc`.
#[derive(Args, Debug, Clone, Default)]
pub struct HingeOpts {
    /// A hinged part, repeatable: NAME=MATERIAL[@x>0|@x<0|@y>0|@y<0|@z>0|@z<0]:axis=AX,AY,AZ:
    /// point=PX,PY,PZ[:sense=-1] (mesh frame, right-handed about the axis; `dumping --array`'s
    /// syntax after the name), e.g. --hinge 'flap=flap@y>0:axis=0,1,0:point=-0.15,0,0.05'. The
    /// database gains a column NAME_deg and runs over every combination of the hinges' angles.
    #[arg(long = "hinge", value_name = "NAME=SPEC", allow_hyphen_values = true)]
    pub hinge: Vec<String>,
    /// A hinge's angles [deg], repeatable, one per --hinge: NAME=start:end:step or NAME=a,b,c.
    #[arg(
        long = "hinge-angles",
        value_name = "NAME=LIST",
        allow_hyphen_values = true
    )]
    pub hinge_angles: Vec<String>,
}

/// `fmfray sweep`.
#[derive(Args, Debug)]
pub struct SweepArgs {
    /// Mesh options.
    #[command(flatten)]
    pub mesh: MeshOpts,
    /// Flow and model.
    #[command(flatten)]
    pub flow: FlowOpts,
    /// Reference quantities.
    #[command(flatten)]
    pub reference: RefOpts,
    /// Atmosphere and orbit (instead of --speed-ratio/--velocity).
    #[command(flatten)]
    pub env: EnvOpts,
    /// Angles of attack [deg]: start:end:step or a,b,c.
    #[arg(long, default_value = crate::jobs::sweep::DEFAULT_ALPHA, allow_hyphen_values = true)]
    pub alpha: String,
    /// Sideslip angles [deg]: start:end:step or a,b,c.
    #[arg(long, default_value = "0", allow_hyphen_values = true)]
    pub beta: String,
    /// Hinge angles as database dimensions.
    #[command(flatten)]
    pub hinges: HingeOpts,
    /// Shadow method and its settings.
    #[command(flatten)]
    pub shadows: ShadowOpts,
    /// Output format: csv, json, or mat (ADBSat's AEDB struct in a MAT file for MATLAB/Octave; needs --out FILE.mat).
    #[arg(long, default_value = "csv")]
    pub format: String,
    /// Output file (written whole or not at all) [default: stdout].
    #[arg(long)]
    pub out: Option<std::path::PathBuf>,
    /// Also plot the database (.png or .svg), as `fmfray plot` does.
    #[arg(long)]
    pub plot: Option<std::path::PathBuf>,
    /// Compute backend: cpu (f64 reference), gpu (WGSL kernels via wgpu, any adapter including
    /// software ones; fails without one), auto (a hardware GPU adapter when one exists, else the
    /// CPU, saying which on stderr).
    #[arg(long, default_value = "auto")]
    pub backend: String,
    /// Print stage times to stderr (load, setup, upload, shadow, dispatch, readback, output, total;
    /// on the CPU the dispatch stage holds the shadows too).
    #[arg(long)]
    pub timing: bool,
    /// Compute only part K of N of the attitudes (K/N, 1 ≤ K ≤ N): contiguous ranges of the
    /// β-major list, for a job array on a cluster; `fmfray merge` joins the parts (written with
    /// `--format json`) into the whole run's database, bit for bit.
    #[arg(long)]
    pub shard: Option<String>,
    /// The global `-q/--quiet` ([`Cli::quiet`]), set by [`crate::cli::run`].
    #[arg(skip)]
    pub quiet: bool,
}

/// `fmfray srp`.
#[derive(Args, Debug)]
pub struct SrpArgs {
    /// Mesh options.
    #[command(flatten)]
    pub mesh: MeshOpts,
    /// Reference quantities (as the sweep's).
    #[command(flatten)]
    pub reference: RefOpts,
    /// Angles of the sunlight's direction of travel in the body frame, as the sweep's flow
    /// angles [deg]: start:end:step or a,b,c (α = β = 0: the light travels along −x, the Sun
    /// is ahead of the nose).
    #[arg(long, default_value = "0", allow_hyphen_values = true)]
    pub sun_alpha: String,
    /// Sideslip angles of the sunlight's direction of travel [deg].
    #[arg(long, default_value = "0", allow_hyphen_values = true)]
    pub sun_beta: String,
    /// Specular reflectivity ρ_s of every material (0…1) [default: 0, a black absorber].
    #[arg(long, default_value_t = 0.0)]
    pub specular: f64,
    /// Diffuse (Lambertian) reflectivity ρ_d of every material (0…1, ρ_s + ρ_d ≤ 1).
    #[arg(long, default_value_t = 0.0)]
    pub diffuse: f64,
    /// Optical properties of one material, NAME:specular=…,diffuse=… (repeatable).
    #[arg(long)]
    pub material: Vec<String>,
    /// Shadow method along the sunlight, and its settings.
    #[command(flatten)]
    pub shadows: ShadowOpts,
    /// Total solar irradiance at 1 AU [W/m²].
    #[arg(long, default_value_t = crate::srp::SOLAR_FLUX_1AU)]
    pub solar_flux: f64,
    /// Distance from the Sun [AU] (the pressure falls with its square).
    #[arg(long, default_value_t = 1.0)]
    pub distance_au: f64,
    /// Output format: csv, json, or mat (ADBSat's AEDB with the solar fields; needs --out FILE.mat).
    #[arg(long, default_value = "csv")]
    pub format: String,
    /// Output file (written whole or not at all) [default: stdout].
    #[arg(long)]
    pub out: Option<std::path::PathBuf>,
    /// Also plot the database (.png or .svg).
    #[arg(long)]
    pub plot: Option<std::path::PathBuf>,
    /// Per-panel fields of a single attitude as VTK (.vtu or .vtk; pressure_pa, shear_pa in Pa).
    #[arg(long)]
    pub panel_out: Option<std::path::PathBuf>,
    /// The global `-q/--quiet` ([`Cli::quiet`]), set by [`crate::cli::run`].
    #[arg(skip)]
    pub quiet: bool,
}

/// `fmfray tpmc`.
#[derive(Args, Debug)]
pub struct TpmcArgs {
    /// Mesh options.
    #[command(flatten)]
    pub mesh: MeshOpts,
    /// Flow and model (maxwell: specular/diffuse mix, --accommodation 0 = specular; sentman,
    /// dria: diffuse at T_r; cll: Cercignani–Lampis–Lord kernel).
    #[command(flatten)]
    pub flow: FlowOpts,
    /// Reference quantities.
    #[command(flatten)]
    pub reference: RefOpts,
    /// Atmosphere and orbit (instead of --speed-ratio/--velocity; mean gas only).
    #[command(flatten)]
    pub env: EnvOpts,
    /// Angles of attack [deg]: start:end:step or a,b,c.
    #[arg(long, default_value = "0", allow_hyphen_values = true)]
    pub alpha: String,
    /// Sideslip angles [deg]: start:end:step or a,b,c.
    #[arg(long, default_value = "0", allow_hyphen_values = true)]
    pub beta: String,
    /// Hinge angles as database dimensions (as `sweep`'s).
    #[command(flatten)]
    pub hinges: HingeOpts,
    /// Test particles per attitude.
    #[arg(long, default_value_t = crate::tpmc::DEFAULT_PARTICLES)]
    pub particles: usize,
    /// Random seed (results are identical for a seed whatever the thread count).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Wall hits after which a molecule is dropped (and counted).
    #[arg(long, default_value_t = 100)]
    pub max_bounces: u32,
    /// Batches for the batch-means 1-σ errors.
    #[arg(long, default_value_t = 64)]
    pub batches: usize,
    /// Where the particles fly: cpu (parry3d BVH, f64 positions, the reference), gpu (the
    /// `tpmc` kernel of shaders/raytrace.wgsl on any adapter, f32, Philox4x32 streams; fails
    /// without one), auto (a hardware GPU when one exists, else the CPU).
    #[arg(long, default_value = "auto")]
    pub backend: String,
    /// Injection surface: tight (up to 16 tight boxes around the parts of the body, chosen per
    /// attitude, entry points stratified per batch: exact weights, far less noise per second)
    /// or box (the mesh's bounding box, as before).
    #[arg(long, default_value = "tight")]
    pub injection: String,
    /// Print the panel method and TPMC side by side (a markdown table on stdout; the database
    /// then goes only to --out).
    #[arg(long)]
    pub compare: bool,
    /// Shadow method of the panel method in --compare: none, panel, panel-strict, raycast, map.
    #[arg(long, default_value = "raycast")]
    pub shadow: String,
    /// Per-panel TPMC loads for a single attitude: .csv, or .vtu/.vtk for ParaView (the
    /// `panels` cell data with TPMC's c_p, c_τ and force per area, plus `tpmc_hits`).
    #[arg(long)]
    pub panel_out: Option<PathBuf>,
    /// Also plot the database with error bars (.png or .svg).
    #[arg(long)]
    pub plot: Option<PathBuf>,
    /// Output format: csv, json, or mat (ADBSat's AEDB, 1 σ errors in aedb.fmfray.err; needs --out FILE.mat).
    #[arg(long, default_value = "csv")]
    pub format: String,
    /// Output file (written whole or not at all) [default: stdout].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Compute only part K of N of the attitudes (K/N), as `sweep --shard`; the random
    /// streams stay keyed by each attitude's index in the whole grid, so `fmfray merge` of the
    /// parts gives the whole run's CSV bit for bit.
    #[arg(long)]
    pub shard: Option<String>,
    /// The global `-q/--quiet` ([`Cli::quiet`]), set by [`crate::cli::run`].
    #[arg(skip)]
    pub quiet: bool,
}

/// The shadow method of the panel method (shared by `sweep`, `panels` and `render`).
#[derive(Args, Debug, Clone)]
pub struct ShadowOpts {
    /// Shadow method: none (back-face rule only), panel (thesis binary test), raycast (BVH,
    /// lit fraction and lit centroid), map (shadow map on the GPU, or its CPU twin).
    #[arg(long, default_value = "none")]
    pub shadow: String,
    /// Rays per forward-facing panel for --shadow raycast (a perfect square: 1, 4, 9, 16, …)
    /// [default: about 10⁶/N, a square between 4 and 64].
    #[arg(long)]
    pub shadow_samples: Option<usize>,
    /// Shadow-map resolution in pixels along the longer side for --shadow map [default:
    /// adaptive, so that the median forward-facing panel covers ~4 pixels, and at least 512].
    #[arg(long)]
    pub map_res: Option<u32>,
}

impl ShadowOpts {
    /// The shadow methods' options (the file unit comes from the mesh, in the job).
    pub fn options(&self) -> crate::shadow::ShadowOptions {
        crate::shadow::ShadowOptions {
            samples: self.shadow_samples,
            map_res: self.map_res,
            file_unit: None,
        }
    }
}

/// One attitude of one body (shared by `panels` and `render`).
#[derive(Args, Debug, Clone)]
pub struct AttitudeOpts {
    /// Mesh options.
    #[command(flatten)]
    pub mesh: MeshOpts,
    /// Flow and model.
    #[command(flatten)]
    pub flow: FlowOpts,
    /// Atmosphere and orbit (adds pressure and shear in Pa).
    #[command(flatten)]
    pub env: EnvOpts,
    /// Angle of attack [deg].
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    pub alpha: f64,
    /// Sideslip [deg].
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    pub beta: f64,
    /// Shadow method and its settings.
    #[command(flatten)]
    pub shadows: ShadowOpts,
    /// Where raycast and map shadows run: cpu, gpu (any adapter; fails without one), auto (a
    /// hardware GPU when one exists, else the CPU).
    #[arg(long, default_value = "auto")]
    pub backend: String,
    /// The global `-q/--quiet` ([`Cli::quiet`]), set by [`crate::cli::run`].
    #[arg(skip)]
    pub quiet: bool,
}

/// `fmfray panels`.
#[derive(Args, Debug)]
pub struct PanelsArgs {
    /// The body and attitude.
    #[command(flatten)]
    pub at: AttitudeOpts,
    /// Output file: .vtu (XML unstructured grid) or .vtk (legacy ASCII).
    #[arg(long)]
    pub out: PathBuf,
}

/// `fmfray table build|eval`.
#[derive(clap::Subcommand, Debug)]
pub enum TableCommand {
    /// Builds a table (JSON) from a database CSV of `sweep` or `tpmc` (any model, shadow method
    /// or particles) over α × β, or α × β × one hinge's NAME_deg; the rows must fill the grid.
    Build(TableBuildArgs),
    /// Interpolates a table at points: the coefficients and their derivatives per radian (CSV).
    Eval(TableEvalArgs),
}

/// `fmfray table build`.
#[derive(Args, Debug)]
pub struct TableBuildArgs {
    /// Database CSV from `fmfray sweep` or `fmfray tpmc`.
    pub database: PathBuf,
    /// The table file (.json), written whole or not at all.
    #[arg(long)]
    pub out: PathBuf,
}

/// `fmfray table eval`.
#[derive(Args, Debug)]
pub struct TableEvalArgs {
    /// A table from `fmfray table build`.
    pub table: PathBuf,
    /// Angles of attack [deg]: start:end:step or a,b,c.
    #[arg(long, allow_hyphen_values = true)]
    pub alpha: String,
    /// Sideslip angles [deg].
    #[arg(long, allow_hyphen_values = true)]
    pub beta: String,
    /// The hinge angles [deg], for a table with a hinge axis.
    #[arg(long, allow_hyphen_values = true)]
    pub hinge: Option<String>,
}

/// `fmfray merge`.
#[derive(Args, Debug)]
pub struct MergeArgs {
    /// The parts: JSON databases of `fmfray sweep --shard K/N --format json`, in any order.
    #[arg(required = true)]
    pub parts: Vec<PathBuf>,
    /// Output format of the whole database: csv, json, or mat (ADBSat's AEDB; needs --out FILE.mat).
    #[arg(long, default_value = "csv")]
    pub format: String,
    /// Output file [default: stdout].
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// `fmfray plot`.
#[derive(Args, Debug)]
pub struct PlotArgs {
    /// Database CSV from `fmfray sweep` or `fmfray tpmc`.
    pub database: PathBuf,
    /// Output image (.png or .svg).
    #[arg(long)]
    pub out: PathBuf,
    /// Title [default: the database file name].
    #[arg(long)]
    pub title: Option<String>,
    /// Image size WIDTHxHEIGHT [px].
    #[arg(long, default_value = super::visual::PLOT_SIZE)]
    pub size: String,
    /// The dimension along the x axis: alpha_deg, beta_deg, altitude_km (a sweep over
    /// altitude) or a hinge's NAME_deg; the other dimensions make one curve each.
    #[arg(long, default_value = super::visual::PLOT_X)]
    pub x: String,
}

/// `fmfray render`.
#[derive(Args, Debug)]
pub struct RenderArgs {
    /// The body and attitude.
    #[command(flatten)]
    pub at: AttitudeOpts,
    /// Field: cp, ctau (averaged over each panel, so shadows show), lit (fraction), incidence
    /// (deg), pressure, shear (Pa, need --altitude-km).
    #[arg(long, default_value = "cp")]
    pub field: String,
    /// View direction: flow (from upstream), +x, -x, +y, -y, +z, -z (mesh axes), or AZ,EL [deg]
    /// (mesh frame: azimuth from +x towards +y, elevation towards +z).
    #[arg(long, default_value = "flow", allow_hyphen_values = true)]
    pub view: String,
    /// Pixels along the longer side of the mesh's view (16–4096).
    #[arg(long, default_value_t = 700)]
    pub size: u32,
    /// Colour-bar range LO,HI [default: the field's min and max].
    #[arg(long, allow_hyphen_values = true)]
    pub range: Option<String>,
    /// Flat colours: no light shading (by default each panel's brightness, never its hue,
    /// follows its angle to the viewer).
    #[arg(long)]
    pub flat: bool,
    /// Darken the panels' edges (same hue).
    #[arg(long)]
    pub edges: bool,
    /// Output image (.png).
    #[arg(long)]
    pub out: PathBuf,
}

/// `fmfray run`.
#[derive(Args, Debug)]
pub struct RunArgs {
    /// The case file (TOML).
    pub case: PathBuf,
    /// Folder for relative output paths (out, plot, panel-out, map, …) and the [plot] database
    /// [default: the current folder; `mesh` is relative to the case file's folder]; made when
    /// missing (its parent must exist).
    #[arg(long)]
    pub out_dir: Option<PathBuf>,
    /// Build every section (every key checked) and print what each job is given, without
    /// running them.
    #[arg(long)]
    pub dry_run: bool,
    /// The global `-q/--quiet` ([`Cli::quiet`]), set by [`crate::cli::run`].
    #[arg(skip)]
    pub quiet: bool,
}

/// `fmfray mesh`.
#[derive(Args, Debug)]
pub struct MeshGenArgs {
    /// The global `-q/--quiet` ([`Cli::quiet`]), set by [`crate::cli::run`].
    #[arg(skip)]
    pub quiet: bool,
    /// What to generate: all, flat-plate, cube, cuboid-3u, icosphere, cylinder, cone,
    /// cubesat-3u-panels, box-wing, v-groove.
    pub kind: String,
    /// Output file for one mesh: .obj (Wavefront, with materials) or .stl (binary STL, f32);
    /// OBJ on stdout without it.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Output folder for `all` [default: meshes]; `all` only.
    #[arg(long)]
    pub dir: Option<PathBuf>,
    /// Icosphere subdivision level (20·4^level triangles) [default: 3]; icosphere only.
    #[arg(long)]
    pub level: Option<u32>,
    /// Segments around [default: 128]; cylinder and cone only.
    #[arg(long)]
    pub segments: Option<usize>,
    /// Cylinder length / diameter (diameter 1 m) [default: 5]; cylinder only.
    #[arg(long)]
    pub length_over_diameter: Option<f64>,
    /// Cone half-angle [deg] (base radius 0.5 m) [default: 18.5]; cone only.
    #[arg(long)]
    pub half_angle: Option<f64>,
}
