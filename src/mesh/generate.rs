//! Reference-mesh generators (mesh frame: x forward, y left, z up; metres) and an OBJ writer.
//!
//! `fmfray mesh all --dir meshes` regenerates every shipped mesh from these functions; tests
//! and benches build their large meshes here at run time.

use super::load::{assemble, finish, LoadOptions};
use super::{Mesh, MeshReport};
use crate::error::{Error, Result};
use glam::DVec3;
use std::f64::consts::PI;
use std::fmt::Write as _;
use std::path::PathBuf;

/// Accumulates triangles with material names, then welds and checks them.
#[derive(Default)]
pub struct MeshBuilder {
    vertices: Vec<DVec3>,
    triangles: Vec<[u32; 3]>,
    material: Vec<u32>,
    names: Vec<String>,
    current: u32,
}

impl MeshBuilder {
    /// Sets the material of the triangles added next.
    pub fn material(&mut self, name: &str) -> &mut Self {
        self.current = match self.names.iter().position(|n| n == name) {
            Some(i) => i as u32,
            None => {
                self.names.push(name.to_string());
                (self.names.len() - 1) as u32
            }
        };
        self
    }

    /// Adds a vertex \[m\] and returns its index.
    pub fn vertex(&mut self, p: DVec3) -> u32 {
        if self.names.is_empty() {
            self.material("default");
        }
        self.vertices.push(p);
        (self.vertices.len() - 1) as u32
    }

    /// Adds a triangle, counter-clockwise seen from outside.
    pub fn triangle(&mut self, a: u32, b: u32, c: u32) {
        self.triangles.push([a, b, c]);
        self.material.push(self.current);
    }

    /// Adds a quad `a b c d` (counter-clockwise from outside) as two triangles.
    pub fn quad(&mut self, a: u32, b: u32, c: u32, d: u32) {
        self.triangle(a, b, c);
        self.triangle(a, c, d);
    }

    /// Adds a thin plate wetted on both faces: an `nu × nv` grid spanning `origin + i·du/nu +
    /// j·dv/nv`, front face normal along `du × dv`, back face with the opposite winding on the
    /// same vertices.
    pub fn two_sided_grid(&mut self, origin: DVec3, du: DVec3, dv: DVec3, nu: usize, nv: usize) {
        let idx = self.grid_vertices(origin, du, dv, nu, nv);
        for i in 0..nu {
            for j in 0..nv {
                let (a, b, c, d) = (idx[i][j], idx[i + 1][j], idx[i + 1][j + 1], idx[i][j + 1]);
                self.quad(a, b, c, d);
                self.quad(a, d, c, b);
            }
        }
    }

    fn grid_vertices(
        &mut self,
        origin: DVec3,
        du: DVec3,
        dv: DVec3,
        nu: usize,
        nv: usize,
    ) -> Vec<Vec<u32>> {
        (0..=nu)
            .map(|i| {
                (0..=nv)
                    .map(|j| {
                        self.vertex(
                            origin + du * (i as f64 / nu as f64) + dv * (j as f64 / nv as f64),
                        )
                    })
                    .collect()
            })
            .collect()
    }

    /// Adds a closed axis-aligned box from `lo` to `hi`, each face an `n[a] × n[b]` grid.
    /// Coordinates come from one array per axis, so shared edges weld exactly.
    pub fn closed_box(&mut self, lo: DVec3, hi: DVec3, n: [usize; 3]) {
        let axis = |k: usize| -> Vec<f64> {
            (0..=n[k])
                .map(|i| lo[k] + (hi[k] - lo[k]) * (i as f64 / n[k] as f64))
                .collect()
        };
        let c = [axis(0), axis(1), axis(2)];
        for a in 0..3 {
            // (u, v) with u × v = +e_a.
            let (u, v) = ((a + 1) % 3, (a + 2) % 3);
            for (side, outward) in [(0usize, -1.0), (n[a], 1.0)] {
                let point = |i: usize, j: usize| {
                    let mut p = DVec3::ZERO;
                    p[a] = c[a][side];
                    p[u] = c[u][i];
                    p[v] = c[v][j];
                    p
                };
                for i in 0..n[u] {
                    for j in 0..n[v] {
                        let q = [
                            point(i, j),
                            point(i + 1, j),
                            point(i + 1, j + 1),
                            point(i, j + 1),
                        ];
                        let k = q.map(|p| self.vertex(p));
                        if outward > 0.0 {
                            self.quad(k[0], k[1], k[2], k[3]);
                        } else {
                            self.quad(k[0], k[3], k[2], k[1]);
                        }
                    }
                }
            }
        }
    }

    /// Welds and checks the mesh; `name` labels it in messages.
    pub fn build(self, name: &str) -> Result<(Mesh, MeshReport)> {
        let mesh = assemble(
            PathBuf::from(name),
            self.vertices,
            self.triangles,
            self.material,
            self.names,
        );
        finish(mesh, None, &LoadOptions::default())
    }
}

/// Two-sided square flat plate, side `side` \[m\], in the mesh x–y plane (a "wing" at α = 0),
/// centred at the origin; 2 triangles per face.
pub fn flat_plate(side: f64) -> Result<(Mesh, MeshReport)> {
    let mut b = MeshBuilder::default();
    b.material("plate");
    let h = 0.5 * side;
    b.two_sided_grid(
        DVec3::new(-h, -h, 0.0),
        DVec3::X * side,
        DVec3::Y * side,
        1,
        1,
    );
    b.build("flat_plate")
}

/// Closed box of size `size` \[m\] centred at the origin, faces as `n` grids.
pub fn cuboid(
    size: DVec3,
    n: [usize; 3],
    material: &str,
    name: &str,
) -> Result<(Mesh, MeshReport)> {
    let mut b = MeshBuilder::default();
    b.material(material);
    b.closed_box(-0.5 * size, 0.5 * size, n);
    b.build(name)
}

/// Icosphere of radius `radius` \[m\]: the icosahedron subdivided `level` times, vertices pushed
/// to the sphere; `20·4^level` triangles.
pub fn icosphere(level: u32, radius: f64) -> Result<(Mesh, MeshReport)> {
    if level > 9 {
        return Err(Error::parameter(
            "level",
            level,
            "an icosphere level in 0..=9",
        ));
    }
    let t = (1.0 + 5f64.sqrt()) / 2.0;
    let mut v: Vec<DVec3> = [
        [-1.0, t, 0.0],
        [1.0, t, 0.0],
        [-1.0, -t, 0.0],
        [1.0, -t, 0.0],
        [0.0, -1.0, t],
        [0.0, 1.0, t],
        [0.0, -1.0, -t],
        [0.0, 1.0, -t],
        [t, 0.0, -1.0],
        [t, 0.0, 1.0],
        [-t, 0.0, -1.0],
        [-t, 0.0, 1.0],
    ]
    .iter()
    .map(|p| DVec3::from_array(*p).normalize())
    .collect();
    let mut f: Vec<[u32; 3]> = vec![
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    for _ in 0..level {
        let mut cache = std::collections::HashMap::new();
        let mut mid = |a: u32, b: u32, v: &mut Vec<DVec3>| -> u32 {
            *cache.entry((a.min(b), a.max(b))).or_insert_with(|| {
                v.push((v[a as usize] + v[b as usize]).normalize());
                (v.len() - 1) as u32
            })
        };
        let mut nf = Vec::with_capacity(f.len() * 4);
        for [a, b, c] in f {
            let (ab, bc, ca) = (mid(a, b, &mut v), mid(b, c, &mut v), mid(c, a, &mut v));
            nf.extend([[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]);
        }
        f = nf;
    }
    let n = f.len();
    let mesh = assemble(
        PathBuf::from(format!("icosphere_{level}")),
        v.into_iter().map(|p| p * radius).collect(),
        f,
        vec![0; n],
        vec!["default".into()],
    );
    finish(mesh, None, &LoadOptions::default())
}

/// Closed right circular cylinder along x, radius `radius`, length `length` \[m\], centred at the
/// origin (so the mesh origin is the mid-length point); `segments` around, `rings` along.
pub fn cylinder(
    radius: f64,
    length: f64,
    segments: usize,
    rings: usize,
) -> Result<(Mesh, MeshReport)> {
    let mut b = MeshBuilder::default();
    b.material("default");
    let ring = |k: usize, j: usize| {
        let th = 2.0 * PI * (j % segments) as f64 / segments as f64;
        DVec3::new(
            -0.5 * length + length * k as f64 / rings as f64,
            radius * th.cos(),
            radius * th.sin(),
        )
    };
    let idx: Vec<Vec<u32>> = (0..=rings)
        .map(|k| (0..segments).map(|j| b.vertex(ring(k, j))).collect())
        .collect();
    for k in 0..rings {
        for j in 0..segments {
            let j1 = (j + 1) % segments;
            b.triangle(idx[k][j], idx[k][j1], idx[k + 1][j]);
            b.triangle(idx[k][j1], idx[k + 1][j1], idx[k + 1][j]);
        }
    }
    let front = b.vertex(DVec3::new(0.5 * length, 0.0, 0.0));
    let back = b.vertex(DVec3::new(-0.5 * length, 0.0, 0.0));
    for j in 0..segments {
        let j1 = (j + 1) % segments;
        b.triangle(front, idx[rings][j], idx[rings][j1]);
        b.triangle(back, idx[0][j1], idx[0][j]);
    }
    b.build(&format!("cylinder_r{radius}_l{length}"))
}

/// Closed cone with its apex at the origin pointing +x, half-angle `half_angle` \[rad\], base
/// radius `radius` \[m\] at `x = −radius / tan(half_angle)`.
pub fn cone(
    half_angle: f64,
    radius: f64,
    segments: usize,
    rings: usize,
) -> Result<(Mesh, MeshReport)> {
    let height = radius / half_angle.tan();
    let mut b = MeshBuilder::default();
    b.material("default");
    let apex = b.vertex(DVec3::ZERO);
    let idx: Vec<Vec<u32>> = (1..=rings)
        .map(|k| {
            let f = k as f64 / rings as f64;
            (0..segments)
                .map(|j| {
                    let th = 2.0 * PI * j as f64 / segments as f64;
                    b.vertex(DVec3::new(
                        -height * f,
                        radius * f * th.cos(),
                        radius * f * th.sin(),
                    ))
                })
                .collect()
        })
        .collect();
    for j in 0..segments {
        let j1 = (j + 1) % segments;
        b.triangle(apex, idx[0][j], idx[0][j1]);
        for k in 0..rings - 1 {
            b.triangle(idx[k][j], idx[k + 1][j], idx[k + 1][j1]);
            b.triangle(idx[k][j], idx[k + 1][j1], idx[k][j1]);
        }
    }
    let centre = b.vertex(DVec3::new(-height, 0.0, 0.0));
    for j in 0..segments {
        b.triangle(
            centre,
            idx[rings - 1][(j + 1) % segments],
            idx[rings - 1][j],
        );
    }
    b.build(&format!("cone_{:.1}deg", half_angle.to_degrees()))
}

/// A 3U CubeSat (0.3405 × 0.1 × 0.1 m, long axis x) with four deployed two-sided panels
/// (0.3 × 0.1 m) hinged 1 mm outside its aft edges and swept back 30° from the body axis, like a
/// shuttlecock. Materials `body` and `panel`.
pub fn cubesat_3u_panels() -> Result<(Mesh, MeshReport)> {
    let (l, w) = (0.3405, 0.1);
    let mut b = MeshBuilder::default();
    b.material("body");
    b.closed_box(
        DVec3::new(-l / 2.0, -w / 2.0, -w / 2.0),
        DVec3::new(l / 2.0, w / 2.0, w / 2.0),
        [6, 2, 2],
    );
    b.material("panel");
    let sweep = 30f64.to_radians();
    let (len, gap) = (0.3, 0.001);
    for k in 0..4 {
        // Outward direction of the face the panel hangs from, and the hinge axis along it.
        let th = k as f64 * PI / 2.0;
        let out = DVec3::new(0.0, th.cos(), th.sin());
        let along = DVec3::new(0.0, -th.sin(), th.cos());
        let hinge = DVec3::new(-l / 2.0, 0.0, 0.0) + out * (w / 2.0 + gap);
        let d = DVec3::new(-sweep.cos(), 0.0, 0.0) + out * sweep.sin();
        let (du, dv) = (d * len, along * w);
        let origin = hinge - along * (w / 2.0);
        b.two_sided_grid(origin, du, dv, 6, 2);
    }
    b.build("cubesat_3u_panels")
}

/// A box-wing satellite: a 1.2 × 1.0 × 1.0 m bus and two 2.0 × 1.0 m two-sided solar-array
/// wings in the mesh x–y plane, 0.2 m clear of the bus sides. Materials `bus` and `array`.
pub fn box_wing() -> Result<(Mesh, MeshReport)> {
    let mut b = MeshBuilder::default();
    b.material("bus");
    b.closed_box(
        DVec3::new(-0.6, -0.5, -0.5),
        DVec3::new(0.6, 0.5, 0.5),
        [6, 5, 5],
    );
    b.material("array");
    let (gap, span, chord) = (0.2, 2.0, 1.0);
    for side in [1.0, -1.0] {
        let y0 = side * (0.5 + gap);
        let y_start = if side > 0.0 { y0 } else { y0 - span };
        b.two_sided_grid(
            DVec3::new(-chord / 2.0, y_start, 0.0),
            DVec3::X * chord,
            DVec3::Y * span,
            5,
            10,
        );
    }
    b.build("box_wing")
}

/// A 90° V-groove of two-sided sheets opening towards +x (mesh frame): the apex line along y
/// at the origin, arms of width `arm` \[m\] to `x = arm/√2, z = ±arm/√2`, length `length` \[m\]
/// along y (centred). Its opening is `√2·arm × length`. Facing the flow (α = β = 0) it
/// retro-reflects every molecule under specular hyperthermal reflection: `C_D = 4` on the opening
/// area, twice the single-reflection panel-method value (tests/tpmc.rs).
pub fn v_groove(arm: f64, length: f64) -> Result<(Mesh, MeshReport)> {
    let mut b = MeshBuilder::default();
    b.material("groove");
    let h = arm / 2f64.sqrt();
    let origin = DVec3::new(0.0, -0.5 * length, 0.0);
    let dv = DVec3::Y * length;
    b.two_sided_grid(origin, DVec3::new(h, 0.0, h), dv, 4, 4);
    b.two_sided_grid(origin, DVec3::new(h, 0.0, -h), dv, 4, 4);
    b.build("v_groove_90")
}

/// The box-wing satellite of [`box_wing`] meshed at `n` cells per metre (bus faces and arrays
/// alike): `28 n²` triangles (n = 6: 1,008; 19: 10,108; 60: 100,800; 189: 1,000,188).
pub fn box_wing_refined(n: usize) -> Result<(Mesh, MeshReport)> {
    let n = n.max(1);
    let mut b = MeshBuilder::default();
    b.material("bus");
    b.closed_box(
        DVec3::new(-0.5, -0.5, -0.5),
        DVec3::new(0.5, 0.5, 0.5),
        [n, n, n],
    );
    b.material("array");
    for side in [1.0, -1.0] {
        let y_start = if side > 0.0 { 0.7 } else { -2.7 };
        b.two_sided_grid(
            DVec3::new(-0.5, y_start, 0.0),
            DVec3::X,
            DVec3::Y * 2.0,
            n,
            2 * n,
        );
    }
    b.build(&format!("box_wing_{}k", 28 * n * n / 1000))
}

/// The refinement of [`box_wing_refined`] closest to `triangles` triangles.
pub fn box_wing_cells_for(triangles: usize) -> usize {
    ((triangles as f64 / 28.0).sqrt().round() as usize).max(1)
}

/// Writes a mesh as Wavefront OBJ text, one `usemtl` group per material (no .mtl file is needed:
/// fmfray takes the GSI parameters of each material from the command line).
pub fn to_obj(mesh: &Mesh, comment: &str) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "# {comment}\n# fmfray {} — mesh frame: x forward, y left, z up; metres",
        env!("CARGO_PKG_VERSION")
    );
    for v in &mesh.vertices {
        let _ = writeln!(s, "v {} {} {}", v.x, v.y, v.z);
    }
    for (m, name) in mesh.material_names.iter().enumerate() {
        let _ = writeln!(s, "usemtl {name}");
        for (t, tri) in mesh.triangles.iter().enumerate() {
            if mesh.material[t] == m as u32 {
                let _ = writeln!(s, "f {} {} {}", tri[0] + 1, tri[1] + 1, tri[2] + 1);
            }
        }
    }
    s
}

/// Writes a mesh as binary STL: an 80-byte header naming the frame, the triangle count, and per
/// triangle the unit normal and three corners as little-endian `f32` (file units = metres). STL
/// has no materials: every face reads back as material `default`.
pub fn to_stl(mesh: &Mesh, comment: &str) -> Vec<u8> {
    let mut out = Vec::with_capacity(84 + 50 * mesh.triangles.len());
    let mut header = format!("{comment}; fmfray mesh frame x fwd y left z up, metres").into_bytes();
    // A binary STL must not start with "solid" (readers would take it for ASCII).
    if header.starts_with(b"solid") {
        header.insert(0, b' ');
    }
    header.resize(80, b' ');
    out.extend_from_slice(&header);
    out.extend_from_slice(&(mesh.triangles.len() as u32).to_le_bytes());
    for i in 0..mesh.triangles.len() {
        let n = mesh.area_vector(i).normalize_or_zero();
        for v in std::iter::once(n).chain(mesh.triangle(i)) {
            for c in v.to_array() {
                out.extend_from_slice(&(c as f32).to_le_bytes());
            }
        }
        out.extend_from_slice(&[0, 0]);
    }
    out
}

/// One shipped reference mesh: file name, description, and the generator.
pub struct Shipped {
    /// File name under `meshes/`.
    pub file: &'static str,
    /// What it is.
    pub description: String,
    /// The mesh.
    pub mesh: Mesh,
}

/// Every shipped reference mesh, as `fmfray mesh all` writes it.
pub fn shipped() -> Result<Vec<Shipped>> {
    let mut out = Vec::new();
    let mut add =
        |file: &'static str, description: String, r: Result<(Mesh, MeshReport)>| -> Result<()> {
            out.push(Shipped {
                file,
                description,
                mesh: r?.0,
            });
            Ok(())
        };
    add(
        "flat_plate.obj",
        "two-sided 1 m square plate in the x-y plane".into(),
        flat_plate(1.0),
    )?;
    add(
        "cube.obj",
        "unit cube centred at the origin".into(),
        cuboid(DVec3::ONE, [1, 1, 1], "default", "cube"),
    )?;
    add(
        "cuboid_3u.obj",
        "3U CubeSat body 0.3405 x 0.1 x 0.1 m, long axis x".into(),
        cuboid(
            DVec3::new(0.3405, 0.1, 0.1),
            [1, 1, 1],
            "default",
            "cuboid_3u",
        ),
    )?;
    const ICO: [&str; 6] = [
        "icosphere_0.obj",
        "icosphere_1.obj",
        "icosphere_2.obj",
        "icosphere_3.obj",
        "icosphere_4.obj",
        "icosphere_5.obj",
    ];
    for (level, file) in ICO.iter().enumerate() {
        add(
            file,
            format!("icosphere level {level}, radius 1 m"),
            icosphere(level as u32, 1.0),
        )?;
    }
    add(
        "cylinder_ld1.obj",
        "closed cylinder D = 1 m, L = 1 m, axis x, 128 segments".into(),
        cylinder(0.5, 1.0, 128, 4),
    )?;
    add(
        "cylinder_ld5.obj",
        "closed cylinder D = 1 m, L = 5 m, axis x, 128 segments".into(),
        cylinder(0.5, 5.0, 128, 20),
    )?;
    add(
        "cone_18.5deg.obj",
        "cone half-angle 18.5 deg, base radius 0.5 m, apex at origin pointing +x".into(),
        cone(18.5f64.to_radians(), 0.5, 128, 4),
    )?;
    add(
        "cone_45deg.obj",
        "cone half-angle 45 deg, base radius 0.5 m, apex at origin pointing +x".into(),
        cone(45f64.to_radians(), 0.5, 128, 4),
    )?;
    add(
        "cubesat_3u_panels.obj",
        "3U CubeSat with four deployed panels swept back 30 deg".into(),
        cubesat_3u_panels(),
    )?;
    add(
        "box_wing.obj",
        "box-wing satellite: 1.2 x 1 x 1 m bus, two 2 x 1 m arrays".into(),
        box_wing(),
    )?;
    add(
        "v_groove_90.obj",
        "90 deg V-groove of two-sided 1 m sheets opening towards +x, 2 m long".into(),
        v_groove(1.0, 2.0),
    )?;
    Ok(out)
}

/// The sizes of the generators that take them ([`of_kind`]); `None` is the default shown, and
/// a size given to a kind that has none is refused.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Sizes {
    /// Icosphere subdivision level (20·4^level triangles; default 3).
    pub level: Option<u32>,
    /// Segments around a cylinder or cone, 3 … 2^20 (a million segments is already 16M
    /// triangles, 1.5 GB of panels; default 128).
    pub segments: Option<usize>,
    /// Cylinder length over diameter (diameter 1 m), > 0 (default 5).
    pub length_over_diameter: Option<f64>,
    /// Cone half-angle \[deg\], in (0, 90) (base radius 0.5 m; default 18.5).
    pub half_angle_deg: Option<f64>,
}

/// The generated mesh of `kind` (`fmfray mesh KIND`): flat-plate, cube, cuboid-3u, icosphere,
/// cylinder, cone, cubesat-3u-panels, box-wing, v-groove.
pub fn of_kind(kind: &str, sizes: &Sizes) -> Result<Mesh> {
    let takes: &[&str] = match kind {
        "icosphere" => &["level"],
        "cylinder" => &["segments", "length_over_diameter"],
        "cone" => &["segments", "half_angle"],
        _ => &[],
    };
    for (name, given) in [
        ("level", sizes.level.map(|v| v.to_string())),
        ("segments", sizes.segments.map(|v| v.to_string())),
        (
            "length_over_diameter",
            sizes.length_over_diameter.map(|v| v.to_string()),
        ),
        ("half_angle", sizes.half_angle_deg.map(|v| v.to_string())),
    ] {
        if let Some(v) = given.filter(|_| !takes.contains(&name)) {
            let which = match name {
                "level" => "icosphere",
                "segments" => "cylinder and cone",
                "length_over_diameter" => "cylinder",
                _ => "cone",
            };
            return Err(Error::parameter(
                name,
                v,
                &format!("no value for {kind}: it sizes the {which} only"),
            ));
        }
    }
    let segments = || {
        let n = sizes.segments.unwrap_or(128);
        if (3..=1 << 20).contains(&n) {
            Ok(n)
        } else {
            Err(Error::parameter(
                "segments",
                n,
                "3 to 1048576 segments around",
            ))
        }
    };
    let (mesh, _) = match kind {
        "flat-plate" => flat_plate(1.0)?,
        "cube" => cuboid(DVec3::ONE, [1, 1, 1], "default", "cube")?,
        "cuboid-3u" => cuboid(DVec3::new(0.3405, 0.1, 0.1), [1, 1, 1], "default", "cuboid_3u")?,
        "icosphere" => icosphere(sizes.level.unwrap_or(3), 1.0)?,
        "cylinder" => {
            let lod = sizes.length_over_diameter.unwrap_or(5.0);
            if !(lod.is_finite() && lod > 0.0) {
                return Err(Error::parameter("length_over_diameter", lod, "a value > 0"));
            }
            cylinder(0.5, lod, segments()?, 4)?
        }
        "cone" => {
            let h = sizes.half_angle_deg.unwrap_or(18.5);
            if !(h > 0.0 && h < 90.0) {
                return Err(Error::parameter(
                    "half_angle",
                    h,
                    "a half-angle in (0, 90) degrees",
                ));
            }
            cone(h.to_radians(), 0.5, segments()?, 4)?
        }
        "cubesat-3u-panels" => cubesat_3u_panels()?,
        "box-wing" => box_wing()?,
        "v-groove" => v_groove(1.0, 2.0)?,
        other => {
            return Err(Error::parameter(
                "kind",
                other,
                "all, flat-plate, cube, cuboid-3u, icosphere, cylinder, cone, cubesat-3u-panels, box-wing, v-groove",
            ))
        }
    };
    Ok(mesh)
}
