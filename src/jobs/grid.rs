//! The outer loop of the database jobs (sweep, tpmc, srp): a part of the α/β grid (a shard),
//! each geometry of the hinge angles (its own shadows), and each altitude, in that order; one
//! driver for all three, so that their rows come in one order and their blocks are recorded
//! the same way (`output::Blocks`).

use crate::database::hinge::Hinges;
use crate::database::AngleGrid;
use crate::error::{Error, Result};
use crate::mesh::Panels;

/// Part `k` of `n` of a grid ([`AngleGrid::shard`]): contiguous attitudes, every part within one
/// of the same size.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    /// 1 ≤ k ≤ n.
    pub k: usize,
    /// The number of parts.
    pub n: usize,
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.k, self.n)
    }
}

impl std::str::FromStr for Shard {
    type Err = Error;
    /// `K/N`, e.g. `3/16`.
    fn from_str(text: &str) -> Result<Self> {
        let bad = || Error::parameter("shard", text, "K/N with integers 1 ≤ K ≤ N, e.g. 3/16");
        let (k, n) = text.split_once('/').ok_or_else(bad)?;
        Ok(Shard {
            k: k.trim().parse::<usize>().map_err(|_| bad())?,
            n: n.trim().parse::<usize>().map_err(|_| bad())?,
        })
    }
}

/// The grid to run as pieces, each with its first attitude's index in the whole grid (which
/// keys TPMC's random streams), and the record a part's JSON carries (`inputs.shard`).
pub struct Pieces {
    /// `(first attitude's index, piece)`.
    pub pieces: Vec<(usize, AngleGrid)>,
    /// `{k, n, first, count}` for a part; `None` for the whole grid.
    pub record: Option<serde_json::Value>,
}

impl Pieces {
    /// The whole grid, or part `shard` of it.
    pub fn of(grid: &AngleGrid, shard: Option<Shard>) -> Result<Self> {
        let Some(Shard { k, n }) = shard else {
            return Ok(Pieces {
                pieces: vec![(0, grid.clone())],
                record: None,
            });
        };
        let (first, count, parts) = grid.shard(k, n)?;
        let mut at = first;
        let pieces = parts
            .into_iter()
            .map(|g| {
                let start = at;
                at += g.attitudes().len();
                (start, g)
            })
            .collect();
        let record = serde_json::json!({ "k": k, "n": n, "first": first, "count": count });
        Ok(Pieces {
            pieces,
            record: Some(record),
        })
    }

    /// The number of attitudes in all pieces.
    pub fn attitudes(&self) -> usize {
        self.pieces.iter().map(|p| p.1.attitudes().len()).sum()
    }
}

/// Runs `block` on every combination of hinge angles (first hinge slowest; each geometry and
/// what `build` makes of it — its shadow method — made once), and within it on every element
/// of `heights` (the altitudes, or one element), in that order. Returns the blocks run, as
/// (hinge angles \[deg\], the height's element), in the same order.
pub fn for_each_block<'h, H, S>(
    hinges: &Hinges,
    panels: &Panels,
    heights: &'h [H],
    mut build: impl FnMut(&Panels) -> Result<S>,
    mut block: impl FnMut(&Panels, &S, &'h H) -> Result<()>,
) -> Result<Vec<(Vec<f64>, &'h H)>> {
    let mut runs = Vec::new();
    for c in hinges.combinations() {
        let geometry = hinges.geometry(panels, &c);
        let made = build(&geometry)?;
        for h in heights {
            block(&geometry, &made, h)?;
            runs.push((c.clone(), h));
        }
    }
    Ok(runs)
}

/// One altitude's weighted flows and its environment.
pub type Height = (
    Vec<(f64, super::setup::FlowSetup)>,
    Option<crate::environment::Environment>,
);

/// What the database jobs (sweep, tpmc) are set up from.
pub struct DatabaseInputs<'a> {
    /// The mesh.
    pub mesh: &'a super::setup::MeshInput,
    /// The gas and the surfaces.
    pub flow: &'a super::setup::FlowInputs,
    /// The atmosphere.
    pub atmosphere: &'a super::atmosphere::Atmosphere,
    /// The reference quantities.
    pub reference: &'a super::setup::ReferenceInputs,
    /// Hinged parts as database dimensions.
    pub hinges: &'a [super::setup::HingeInput],
    /// The α/β grid \[deg\].
    pub grid: &'a AngleGrid,
    /// One part of the grid only.
    pub shard: Option<Shard>,
    /// Where it computes.
    pub backend: super::backend::BackendChoice,
}

/// A database job's checked set-up: the grid's pieces, the mesh (loaded or lent), the hinges
/// resolved, the flows and environment at every altitude, the reference chosen and the backend
/// opened.
pub struct DatabaseSetup<'m> {
    /// The grid, or its part.
    pub pieces: Pieces,
    /// The mesh.
    pub loaded: super::setup::MeshOf<'m>,
    /// The hinges.
    pub hinges: Hinges,
    /// Each altitude's flows and environment (one element without several altitudes).
    pub heights: Vec<Height>,
    /// How the accommodation model set `α_E` (first altitude).
    pub accommodation_note: Option<String>,
    /// The reference quantities and where they came from.
    pub choice: crate::database::ReferenceChoice,
    /// The backend.
    pub backend: super::backend::Backend,
    /// What the set-up decided that a user may want to know.
    pub notices: Vec<String>,
    /// The time the mesh took to load (zero when lent).
    pub load_time: std::time::Duration,
}

impl<'m> DatabaseSetup<'m> {
    /// Checks and sets up `inputs`: the grid, a shard only of a plain grid, the mesh (`lent`
    /// or loaded), hinges, flows at every altitude, reference, backend.
    pub fn new(
        inputs: DatabaseInputs<'_>,
        lent: Option<&'m super::setup::LoadedMesh>,
    ) -> Result<Self> {
        let t0 = std::time::Instant::now();
        inputs.grid.check()?;
        let pieces = Pieces::of(inputs.grid, inputs.shard)?;
        // Outer dimensions: hinge angles (each combination a geometry with its own shadows) and
        // several altitudes (the environment beside the coefficients).
        let outer = inputs.atmosphere.several_altitudes().is_some() || !inputs.hinges.is_empty();
        if let (true, Some(k)) = (outer, inputs.shard) {
            return Err(Error::parameter(
                "shard",
                k,
                "one geometry and altitude per part: run the parts per hinge angle and altitude (`shard` splits only the α/β grid)",
            ));
        }
        let loaded = super::setup::MeshOf::load(inputs.mesh, lent)?;
        let load_time = t0.elapsed();
        let hinges = super::setup::resolve_hinges(inputs.hinges, &loaded)?;
        let mut heights = Vec::new();
        let mut accommodation_note = None;
        for (i, h) in inputs.atmosphere.per_altitude().iter().enumerate() {
            let (f, e, note) = super::atmosphere::flows(inputs.flow, h, &loaded.mesh)?;
            if i == 0 {
                accommodation_note = note;
            }
            heights.push((f, e));
        }
        let choice = inputs.reference.resolve(&loaded)?;
        let chosen = super::backend::choose(inputs.backend)?;
        Ok(Self {
            pieces,
            loaded,
            hinges,
            heights,
            accommodation_note,
            choice,
            backend: chosen.backend,
            notices: chosen.notice.into_iter().collect(),
            load_time,
        })
    }

    /// What the record holds and the CLI echoes, for `command` on `mesh` (as given) over
    /// `grid` with the `shadow` method.
    pub fn echo<'s>(
        &'s self,
        command: &'s str,
        mesh: &'s std::path::Path,
        grid: &'s AngleGrid,
        shadow: &'s str,
    ) -> super::record::Echo<'s> {
        super::record::Echo {
            command,
            mesh,
            loaded: &self.loaded,
            flows: &self.heights[0].0,
            environment: self.heights[0].1.as_ref(),
            accommodation_note: self.accommodation_note.as_deref(),
            choice: &self.choice,
            grid,
            shadow,
        }
    }

    /// The blocks run, as `output::Blocks` records them (`None` for a plain grid).
    pub fn blocks(&self, runs: Vec<(Vec<f64>, &Height)>) -> Option<crate::output::Blocks> {
        let runs = runs.into_iter().map(|(c, h)| (c, h.1.clone())).collect();
        crate::output::Blocks::of_runs(self.hinges.columns(), runs, self.heights.len() > 1)
    }

    /// The flow in a picture's words ([`super::setup::flow_caption`]).
    pub fn flow_caption(&self) -> String {
        let altitudes: Vec<f64> = self
            .heights
            .iter()
            .filter_map(|(_, e)| e.as_ref().map(|e| e.inputs.altitude_km))
            .collect();
        super::setup::flow_caption(&self.heights[0].0, &altitudes)
    }

    /// The dynamic pressure \[Pa\] at the first altitude, with an atmosphere.
    pub fn q(&self) -> Option<f64> {
        self.heights[0].1.as_ref().map(|e| e.dynamic_pressure)
    }
}
