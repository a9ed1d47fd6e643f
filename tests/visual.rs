//! Pictures: the render's orientation and colours, the colour map, and the plot reader.

use fmfray::frames::{body_to_mesh, FlowAngles};
use fmfray::mesh::generate;
use fmfray::plot::render::{render, Camera};
use fmfray::plot::viridis;

fn decode(png_bytes: &[u8]) -> (u32, u32, Vec<u8>) {
    let mut r = png::Decoder::new(std::io::Cursor::new(png_bytes))
        .read_info()
        .unwrap();
    let mut buf = vec![0; r.output_buffer_size()];
    let info = r.next_frame(&mut buf).unwrap();
    (info.width, info.height, buf)
}

/// Seen from above (`+z`, mesh frame) with forward up on the screen, the box-wing's left array
/// (mesh +y) is on the left of the picture and the right array on the right, each in the colour
/// of its value; from below the sides swap. The centre of the bus shows the bus's value.
#[test]
fn render_orientation_and_colours() {
    let (m, _) = generate::box_wing().unwrap();
    let p = m.panels();
    // 1 on panels left of the body (mesh y > 0.6), 0 on the right, 0.5 on the bus.
    let values: Vec<f64> = p
        .panels
        .iter()
        .map(|x| {
            let y = body_to_mesh(x.centroid).y;
            if y > 0.6 {
                1.0
            } else if y < -0.6 {
                0.0
            } else {
                0.5
            }
        })
        .collect();
    let u = FlowAngles::from_degrees(0.0, 0.0).flow_dir_body();
    for (view, left_value) in [("+z", 1.0), ("-z", 0.0)] {
        let cam = Camera::parse(view, u).unwrap();
        let pic = render(&p, &values, &cam, 400, "test", "v", Some((0.0, 1.0))).unwrap();
        let (w, h, px) = decode(&pic.png);
        assert_eq!((w, h), pic.size);
        let at = |x: u32, y: u32| {
            let o = ((y * w + x) * 3) as usize;
            [px[o], px[o + 1], px[o + 2]]
        };
        // The mesh view spans x ∈ [12, 12 + 400) and is centred vertically below the title.
        let y_mid = 50 + (h - 70) / 2;
        assert_eq!(
            at(12 + 40, y_mid),
            viridis(left_value),
            "{view}: left array"
        );
        assert_eq!(
            at(12 + 360, y_mid),
            viridis(1.0 - left_value),
            "{view}: right array"
        );
        assert_eq!(at(12 + 200, y_mid), viridis(0.5), "{view}: bus");
    }
    // 500 exact copies of every fifth panel, each with its first's value: the same picture
    // (a copy ties with its first at every pixel, and the first is drawn).
    let mut stacked = p.clone();
    let mut stacked_values = values.clone();
    for _ in 0..500 {
        for k in (0..p.panels.len()).step_by(5) {
            stacked.panels.push(p.panels[k]);
            stacked.corners.push(p.corners[k]);
            stacked_values.push(values[k]);
        }
    }
    let cam = Camera::parse("30,20", u).unwrap();
    let one = render(&p, &values, &cam, 300, "t", "v", None).unwrap();
    let many = render(&stacked, &stacked_values, &cam, 300, "t", "v", None).unwrap();
    assert!(one.png == many.png, "stacked copies change the picture");
    // Bad view names are refused.
    assert!(Camera::parse("sideways", u).is_err());
    assert!(Camera::parse("30,", u).is_err());
}

#[test]
fn viridis_ends_and_clamps() {
    assert_eq!(viridis(0.0), [68, 1, 84]);
    assert_eq!(viridis(1.0), [253, 231, 37]);
    assert_eq!(viridis(-3.0), viridis(0.0));
    assert_eq!(viridis(f64::NAN), viridis(0.0));
    assert_eq!(viridis(0.5), [33, 144, 141]);
}
