//! Mesh import end to end (read, parse, weld, every check) on a level-7 icosphere: 327,680
//! triangles, the size of ADBSat's published import time (253 s for 328k triangles), as OBJ,
//! binary STL and ASCII STL written to a temporary folder. `fmfray info MESH --timing` gives
//! the same breakdown for any mesh; the README quotes both, and the 5.24M-triangle level 9.
#![expect(missing_docs, reason = "criterion_group! generates undocumented items")]

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use fmfray::mesh::{generate, load, LoadOptions};
use std::hint::black_box;
use std::time::Duration;

fn bench(c: &mut Criterion) {
    let dir = tempfile::tempdir().unwrap();
    let (m, _) = generate::icosphere(7, 1.0).unwrap();
    let n = m.triangles.len();
    let obj = dir.path().join("ico7.obj");
    std::fs::write(&obj, generate::to_obj(&m, "icosphere 7")).unwrap();
    let stl = dir.path().join("ico7.stl");
    std::fs::write(&stl, generate::to_stl(&m, "icosphere 7")).unwrap();
    let ascii = dir.path().join("ico7_ascii.stl");
    let mut text = String::from("solid ico7\n");
    for i in 0..n {
        text += "facet normal 0 0 0\n outer loop\n";
        for v in m.triangle(i) {
            text += &format!("  vertex {} {} {}\n", v.x as f32, v.y as f32, v.z as f32);
        }
        text += " endloop\nendfacet\n";
    }
    text += "endsolid ico7\n";
    std::fs::write(&ascii, text).unwrap();

    let mut g = c.benchmark_group("mesh_load");
    g.sample_size(10)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(3))
        .throughput(Throughput::Elements(n as u64));
    for (name, path) in [("obj", &obj), ("stl-binary", &stl), ("stl-ascii", &ascii)] {
        let (_, r) = load(path, &LoadOptions::default()).unwrap();
        assert!(r.closed && r.triangles == n, "{name}");
        g.bench_with_input(BenchmarkId::new(name, n), path, |b, p| {
            b.iter(|| black_box(load(p, &LoadOptions::default()).unwrap()))
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
