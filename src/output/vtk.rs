//! Per-panel fields as a VTK unstructured grid (vtkio): `.vtu` (XML, ParaView's default) or
//! `.vtk` (legacy ASCII). Points are the mesh vertices in the **mesh frame** (as in the CAD
//! file), one triangle cell per panel, in triangle order.
//!
//! Cell data: `cp`, `ctau` (averaged over the panel: `f c_p`, `f c_τ`, so shadowed panels show 0), `lit_fraction`, `incidence_deg`
//! (angle between the outward normal and the oncoming flow), `material_id`,
//! `force_per_area_body` (`f (−c_p n + c_τ t)`, body frame, over `q`) and the same vector in the
//! mesh frame, `force_per_area_mesh`, for glyphs drawn on the mesh-frame geometry. With an
//! atmosphere, `pressure_pa` and `shear_pa` (`q f c_p`, `q f c_τ`) follow.

use crate::aero::PanelField;
use crate::error::{Error, Result};
use crate::frames::body_to_mesh;
use crate::mesh::Mesh;
use std::path::Path;
use vtkio::model::{
    Attribute, Attributes, ByteOrder, CellType, Cells, DataSet, UnstructuredGridPiece, Version,
    VertexNumbers, Vtk,
};

/// The two VTK flavours.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VtkFormat {
    /// XML unstructured grid (`.vtu`).
    Xml,
    /// Legacy ASCII (`.vtk`).
    Legacy,
}

impl VtkFormat {
    /// The format of an output path, from its extension.
    pub fn of(path: &Path) -> Result<Self> {
        match path.extension().and_then(|e| e.to_str()) {
            Some("vtu") => Ok(VtkFormat::Xml),
            Some("vtk") => Ok(VtkFormat::Legacy),
            _ => Err(Error::parameter(
                "out",
                path.display(),
                "a file ending in .vtu (XML, ParaView) or .vtk (legacy)",
            )),
        }
    }
}

/// The cell-data array names, in file order.
pub const CELL_ARRAYS: [&str; 7] = [
    "cp",
    "ctau",
    "lit_fraction",
    "incidence_deg",
    "material_id",
    "force_per_area_body",
    "force_per_area_mesh",
];

/// Builds the file's bytes; `extra` adds named per-cell scalar arrays (TPMC's `hits`).
pub fn panel_vtk(
    mesh: &Mesh,
    fields: &[PanelField],
    q: Option<f64>,
    extra: &[(&str, Vec<f64>)],
    format: VtkFormat,
    title: &str,
) -> Result<Vec<u8>> {
    let n = mesh.triangles.len();
    if fields.len() != n {
        return Err(Error::Output(format!(
            "panels: {} fields for {n} triangles",
            fields.len()
        )));
    }
    let points: Vec<f64> = mesh.vertices.iter().flat_map(|v| v.to_array()).collect();
    let cell_verts = match format {
        VtkFormat::Xml => VertexNumbers::XML {
            connectivity: mesh
                .triangles
                .iter()
                .flat_map(|t| t.map(u64::from))
                .collect(),
            offsets: (1..=n as u64).map(|k| 3 * k).collect(),
        },
        VtkFormat::Legacy => VertexNumbers::Legacy {
            num_cells: n as u32,
            vertices: mesh
                .triangles
                .iter()
                .flat_map(|t| [3, t[0], t[1], t[2]])
                .collect(),
        },
    };
    let scalar = |name: &str, f: &dyn Fn(&PanelField) -> f64| {
        Attribute::scalars(name, 1).with_data(fields.iter().map(f).collect::<Vec<f64>>())
    };
    let mut cell = vec![
        scalar("cp", &|p| p.cp),
        scalar("ctau", &|p| p.ctau),
        scalar("lit_fraction", &|p| p.lit),
        scalar("incidence_deg", &|p| p.incidence_deg),
        Attribute::scalars("material_id", 1).with_data(mesh.material.clone()),
        Attribute::vectors("force_per_area_body").with_data(
            fields
                .iter()
                .flat_map(|p| p.force_per_area.to_array())
                .collect::<Vec<f64>>(),
        ),
        Attribute::vectors("force_per_area_mesh").with_data(
            fields
                .iter()
                .flat_map(|p| body_to_mesh(p.force_per_area).to_array())
                .collect::<Vec<f64>>(),
        ),
    ];
    if let Some(q) = q {
        cell.push(scalar("pressure_pa", &|p| q * p.cp));
        cell.push(scalar("shear_pa", &|p| q * p.ctau));
    }
    for (name, v) in extra {
        if v.len() != n {
            return Err(Error::Output(format!(
                "panels: array {name} has {} values for {n} cells",
                v.len()
            )));
        }
        cell.push(Attribute::scalars(*name, 1).with_data(v.clone()));
    }
    let vtk = Vtk {
        version: match format {
            VtkFormat::Xml => Version::new((1, 0)),
            VtkFormat::Legacy => Version::new((4, 2)),
        },
        byte_order: ByteOrder::LittleEndian,
        title: title.replace('\n', " "),
        file_path: None,
        data: DataSet::inline(UnstructuredGridPiece {
            points: points.into(),
            cells: Cells {
                cell_verts,
                types: vec![CellType::Triangle; n],
            },
            data: Attributes {
                point: Vec::new(),
                cell,
            },
        }),
    };
    let err = |e: vtkio::Error| Error::Output(format!("writing VTK: {e:?}"));
    match format {
        VtkFormat::Xml => {
            let mut out = Vec::new();
            vtk.write_xml(&mut out).map_err(err)?;
            Ok(out)
        }
        VtkFormat::Legacy => {
            let mut s = String::new();
            vtk.write_legacy_ascii(&mut s).map_err(err)?;
            Ok(s.into_bytes())
        }
    }
}
