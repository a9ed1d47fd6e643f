//! TPMC batches traced apart and joined: the raw sums of a range of batches per attitude
//! (`BatchSums`, for a cluster's tasks), their interleaving, and the rows they make, bit for bit
//! those of one run.

use super::*;

/// One batch's raw sums (one attitude, one contiguous range of particles): what
/// [`Tpmc::trace_batches`] returns and [`Tpmc::rows_from_batches`] turns into rows, so batches
/// traced apart (on several machines) give the rows of one run bit for bit.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct BatchSums {
    /// Σ of the momentum change per molecule over the batch, body frame (before the flux
    /// weight of the attitude and the division by its particles).
    pub force: [f64; 3],
    /// Σ of the moment of that change about the reference point, body frame.
    pub moment: [f64; 3],
    /// The batch's counts.
    pub stats: TpmcStats,
}

impl BatchSums {
    /// Joins the sums of batch ranges traced apart (each part: its range of batches and its
    /// sums, attitude-major as [`Tpmc::trace_batches`] gives them) into the attitude-major
    /// sums of all `batches` of `attitudes` attitudes that [`Tpmc::rows_from_batches`] takes.
    /// The parts may come in any order; together they must cover `0..batches` once.
    pub fn interleave(
        mut parts: Vec<(std::ops::Range<usize>, Vec<BatchSums>)>,
        attitudes: usize,
        batches: usize,
    ) -> Result<Vec<BatchSums>> {
        parts.sort_by_key(|p| p.0.start);
        let mut next = 0;
        for (r, sums) in &parts {
            if r.start != next || r.end <= r.start {
                return Err(Error::Input(format!(
                    "batch ranges: expected one starting at batch {next}, found {}..{}; the parts must cover 0..{batches} once",
                    r.start, r.end
                )));
            }
            if sums.len() != attitudes * r.len() {
                return Err(Error::Input(format!(
                    "batches {}..{}: {} sums for {attitudes} attitudes × {} batches",
                    r.start,
                    r.end,
                    sums.len(),
                    r.len()
                )));
            }
            next = r.end;
        }
        if next != batches {
            return Err(Error::Input(format!(
                "batch ranges end at {next} of {batches}; the parts must cover 0..{batches} once"
            )));
        }
        let mut out = Vec::with_capacity(attitudes * batches);
        for a in 0..attitudes {
            for (r, sums) in &parts {
                out.extend_from_slice(&sums[a * r.len()..(a + 1) * r.len()]);
            }
        }
        Ok(out)
    }
}

#[derive(Default)]
pub(super) struct Acc {
    pub(super) force: DVec3,
    pub(super) moment: DVec3,
    pub(super) stats: TpmcStats,
}

impl From<&Acc> for BatchSums {
    fn from(a: &Acc) -> Self {
        Self {
            force: a.force.to_array(),
            moment: a.moment.to_array(),
            stats: a.stats,
        }
    }
}

impl From<&BatchSums> for Acc {
    fn from(b: &BatchSums) -> Self {
        Self {
            force: DVec3::from_array(b.force),
            moment: DVec3::from_array(b.moment),
            stats: b.stats,
        }
    }
}

impl Tpmc<'_> {
    /// Traces batches `batches` (of `opts.batches`) of every attitude of `grid` on the CPU
    /// engine, as [`Tpmc::run`] does: the sums of attitude `a`'s batch `j` are element
    /// `a · batches.len() + (j − batches.start)`. [`Tpmc::rows_from_batches`] joins them.
    pub fn trace_batches(
        &self,
        grid: &AngleGrid,
        reference: &Reference,
        opts: &TpmcOptions,
        batches: std::ops::Range<usize>,
        progress: &(dyn Fn(usize) + Sync),
    ) -> Result<Vec<BatchSums>> {
        if batches.start >= batches.end || batches.end > opts.batches {
            return Err(Error::parameter(
                "batches",
                format!("{}..{}", batches.start, batches.end),
                &format!(
                    "a non-empty range within the run's 0..{} batches",
                    opts.batches
                ),
            ));
        }
        let (accs, _, _) = self.trace_inner(grid, reference, opts, batches, progress, false)?;
        Ok(accs.iter().map(BatchSums::from).collect())
    }

    /// The rows of [`Tpmc::run`] from the sums of all its batches (attitude-major, as
    /// [`Tpmc::trace_batches`] gives them for `0..opts.batches`, or its parts over batch
    /// ranges re-interleaved per attitude): bit for bit the same.
    pub fn rows_from_batches(
        &self,
        grid: &AngleGrid,
        reference: &Reference,
        opts: &TpmcOptions,
        sums: &[BatchSums],
    ) -> Result<Vec<TpmcRow>> {
        Self::check(opts)?;
        let want = grid.attitudes().len() * opts.batches;
        if sums.len() != want {
            return Err(Error::Input(format!(
                "{} batch sums for {} attitudes × {} batches; give every batch of every attitude once",
                sums.len(),
                grid.attitudes().len(),
                opts.batches
            )));
        }
        let accs: Vec<Acc> = sums.iter().map(Acc::from).collect();
        let attitudes = grid.attitudes();
        // Each attitude's inflow weight, as the tracing run computed it.
        let weights: Vec<f64> = attitudes
            .par_iter()
            .map(|&(al, be)| {
                self.inflow(
                    FlowAngles::from_degrees(al, be).flow_dir_body(),
                    opts.injection,
                )
                .total
            })
            .collect();
        Ok(self.rows(&attitudes, &weights, &accs, opts, reference))
    }
}
