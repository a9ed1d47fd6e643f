//! `fmfray merge` (`fmfray.merge`): the whole run of a sweep or TPMC from the JSON of its parts
//! (`shard` K/N), checked to be the N parts of one run and rebuilt with the same code as the run,
//! bit for bit.

use super::sweep::SweepOutput;
use crate::error::{Error, Result};

/// The whole run that [`merge_output`] rebuilds from its parts.
pub enum Merged {
    /// Parts of a sweep.
    Sweep(Box<SweepOutput>),
    /// Parts of a TPMC run.
    Tpmc(Box<super::tpmc::TpmcOutput>),
}

impl Merged {
    /// The database as `--format csv` writes it.
    pub fn csv(&self) -> String {
        match self {
            Merged::Sweep(o) => o.csv(),
            Merged::Tpmc(o) => o.csv(),
        }
    }

    /// The database as `--format mat` writes it.
    pub fn mat(&self) -> Result<Vec<u8>> {
        match self {
            Merged::Sweep(o) => o.mat(),
            Merged::Tpmc(o) => o.mat(),
        }
    }

    /// The database as `--format json` writes it.
    pub fn json(&self) -> Result<String> {
        match self {
            Merged::Sweep(o) => o.json(),
            Merged::Tpmc(o) => o.json(),
        }
    }
}

/// `fmfray merge` (and `fmfray.merge` in Python): `parts` are (name for messages, JSON text)
/// of parts written by `sweep|tpmc --shard K/N --format json`, in any order; checks that they
/// are the `N` parts of one run (one command, the same inputs apart from `shard`, the same
/// version, each `K` once, contiguous) and rebuilds the whole run's output with the same code
/// as `sweep` / `tpmc` (rows read back bit for bit: the JSON numbers are shortest round-trip
/// decimals, parsed exactly).
pub fn merge_output(texts: &[(String, String)]) -> Result<Merged> {
    if texts.is_empty() {
        return Err(Error::Input(
            "no parts to merge: give the N parts of one run".into(),
        ));
    }
    struct Part {
        k: usize,
        n: usize,
        first: usize,
        count: usize,
        doc: serde_json::Value,
        inputs: serde_json::Value,
    }
    let mut parts = Vec::with_capacity(texts.len());
    for (name, text) in texts {
        let bad = |what: String| {
            Error::Input(format!(
                "{name}: {what} (expected the JSON of one part of a sweep or tpmc run with a `shard` K/N)"
            ))
        };
        let mut doc: serde_json::Value =
            serde_json::from_str(text).map_err(|e| bad(format!("not JSON: {e}")))?;
        if doc["command"] != "sweep" && doc["command"] != "tpmc" {
            return Err(bad("not a sweep or tpmc database".into()));
        }
        let mut inputs = doc["inputs"].take();
        let shard = inputs
            .as_object_mut()
            .and_then(|o| o.remove("shard"))
            .ok_or_else(|| bad("no inputs.shard: a whole run, not a part".into()))?;
        let num = |key: &str| {
            shard[key]
                .as_u64()
                .map(|x| x as usize)
                .ok_or_else(|| bad(format!("inputs.shard.{key} missing")))
        };
        let rows = doc["rows"].as_array().map_or(0, Vec::len);
        let count = num("count")?;
        if rows != count {
            return Err(bad(format!("{rows} rows for a part of {count}")));
        }
        parts.push(Part {
            k: num("k")?,
            n: num("n")?,
            first: num("first")?,
            count,
            doc,
            inputs,
        });
    }
    parts.sort_by_key(|p| p.k);
    let n = parts[0].n;
    let mut next = 0;
    for (i, p) in parts.iter().enumerate() {
        let what = format!("part {}/{}", p.k, p.n);
        if p.n != n || p.k != i + 1 {
            return Err(Error::Input(format!(
                "parts of {n}: expected part {} next, found {what}; give each of the {n} parts once",
                i + 1
            )));
        }
        if p.first != next {
            return Err(Error::Input(format!(
                "{what}: rows {}..{} do not follow the previous part (row {next})",
                p.first,
                p.first + p.count
            )));
        }
        if p.inputs != parts[0].inputs
            || p.doc["fmfray_version"] != parts[0].doc["fmfray_version"]
            || p.doc["command"] != parts[0].doc["command"]
        {
            return Err(Error::Input(format!(
                "{what} was run with other inputs, command or fmfray version than part 1; parts of one run only"
            )));
        }
        next += p.count;
    }
    if parts.len() != n {
        return Err(Error::Input(format!(
            "{} of {n} parts given; give all {n}",
            parts.len()
        )));
    }
    let inputs = parts[0].inputs.clone();
    let input = |e: serde_json::Error| Error::Input(format!("merging the parts: {e}"));
    let reference: crate::aero::Reference =
        serde_json::from_value(inputs["reference"].clone()).map_err(input)?;
    let q = inputs["environment"]["dynamic_pressure"].as_f64();
    let mesh_report: crate::mesh::MeshReport =
        serde_json::from_value(parts[0].doc["mesh"].clone()).map_err(input)?;
    let joined = |key: &str| -> serde_json::Value {
        serde_json::Value::Array(
            parts
                .iter()
                .flat_map(|p| p.doc[key].as_array().cloned().unwrap_or_default())
                .collect(),
        )
    };
    Ok(if parts[0].doc["command"] == "sweep" {
        let rows: Vec<crate::database::Row> =
            serde_json::from_value(joined("rows")).map_err(input)?;
        crate::database::check_finite(&rows)?;
        let out = SweepOutput {
            rows,
            blocks: None,
            reference,
            q,
            inputs,
            mesh_report,
            title: String::new(),
            timing: Default::default(),
        };
        Merged::Sweep(Box::new(out))
    } else {
        let rows: Vec<crate::tpmc::TpmcRow> =
            serde_json::from_value(joined("rows")).map_err(input)?;
        let panel_rows: Vec<crate::database::Row> =
            serde_json::from_value(joined("panel_method")).map_err(input)?;
        let opts: crate::tpmc::TpmcOptions =
            serde_json::from_value(inputs["tpmc"].clone()).map_err(input)?;
        let mut total = crate::tpmc::TpmcStats::default();
        for r in &rows {
            total += r.stats;
        }
        let out = super::tpmc::TpmcOutput {
            result: crate::tpmc::job::JobResult {
                rows,
                panel_rows,
                total,
                seconds: parts.iter().filter_map(|p| p.doc["seconds"].as_f64()).sum(),
                engine: inputs["backend"].as_str().unwrap_or_default().to_string(),
                fields: None,
            },
            reference,
            q,
            blocks: None,
            opts,
            shadow: inputs["shadow"].as_str().unwrap_or_default().to_string(),
            inputs,
            mesh_report,
            title: String::new(),
        };
        Merged::Tpmc(Box::new(out))
    })
}
