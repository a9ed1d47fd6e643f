//! Pictures: the render's orientation and colours, the colour map, and the plot reader.

use fmfray::frames::{body_to_mesh, FlowAngles};
use fmfray::mesh::generate;
use fmfray::plot::render::{render, Camera, Style};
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
    let flat = Style {
        shade: false,
        ..Default::default()
    };
    for (view, left_value) in [("+z", 1.0), ("-z", 0.0)] {
        let cam = Camera::parse(view, u).unwrap();
        let pic = render(&p, &values, &cam, 400, "test", "v", Some((0.0, 1.0)), &flat).unwrap();
        let (w, h, px) = decode(&pic.png);
        assert_eq!((w, h), pic.size);
        let at = |x: u32, y: u32| {
            let o = ((y * w + x) * 3) as usize;
            [px[o], px[o + 1], px[o + 2]]
        };
        // The mesh view spans x ∈ [12, 12 + 400) and is centred vertically between the title
        // (50 px) and the triad's strip (110 px).
        let y_mid = 50 + (h - 160) / 2;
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
    let style = Style::default();
    let one = render(&p, &values, &cam, 300, "t", "v", None, &style).unwrap();
    let many = render(&stacked, &stacked_values, &cam, 300, "t", "v", None, &style).unwrap();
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

/// Issue 17: shading shows the shape through brightness only. A constant field on the box-wing,
/// seen obliquely with shading and edges: every mesh pixel has the colour bar's chromaticity at
/// that value (r : g : b kept, within the 8-bit rounding of the darkest pixels), at several
/// brightness levels between the edge-darkened ambient and full; the axis triad is drawn below
/// the mesh in its three colours.
#[test]
fn shading_keeps_the_hue_and_the_triad_is_drawn() {
    use fmfray::plot::render::{AMBIENT, EDGE_DARKEN};
    let (m, _) = generate::box_wing().unwrap();
    let p = m.panels();
    let values = vec![0.5; p.panels.len()];
    let u = FlowAngles::from_degrees(20.0, 30.0).flow_dir_body();
    let cam = Camera::parse("35,25", u).unwrap();
    let style = Style {
        shade: true,
        edges: true,
        flow_dir_body: Some(u),
    };
    let pic = render(&p, &values, &cam, 400, "t", "v", Some((0.0, 1.0)), &style).unwrap();
    let (w, h, px) = decode(&pic.png);
    let want = viridis(0.5).map(f64::from);
    let chroma = |c: [f64; 3]| {
        let s = c[0] + c[1] + c[2];
        [c[0] / s, c[1] / s, c[2] / s]
    };
    let wc = chroma(want);
    let mut levels = std::collections::BTreeSet::new();
    // The mesh view: right of the left pad, left of the colour bar, between title and triad.
    for y in 50..h - 110 {
        for x in 12..w - 150 {
            let o = ((y * w + x) * 3) as usize;
            let c = [px[o], px[o + 1], px[o + 2]].map(f64::from);
            if c == [255.0; 3] {
                continue;
            }
            let pc = chroma(c);
            let f = c[1] / want[1];
            assert!(
                (0..3).all(|k| (pc[k] - wc[k]).abs() < 0.02),
                "pixel ({x}, {y}) = {c:?}: not the hue of {want:?}"
            );
            assert!(
                f > AMBIENT * EDGE_DARKEN - 0.02 && f < 1.0 + 0.01,
                "pixel ({x}, {y}) brightness {f}"
            );
            levels.insert((f * 100.0).round() as i64);
        }
    }
    assert!(levels.len() >= 3, "shading levels {levels:?}");
    // The triad's x (red), y (green), z (blue) arrows in the bottom strip.
    for colour in [[200, 40, 40], [40, 150, 40], [40, 70, 200]] {
        let found = (h - 110..h).any(|y| {
            (0..200).any(|x| {
                let o = ((y * w + x) * 3) as usize;
                px[o..o + 3] == colour
            })
        });
        assert!(found, "triad colour {colour:?} missing");
    }
}

/// Issue 32 item 11: every line colour reads on white (relative luminance at most 0.5, so no
/// bright yellow) and the first three differ clearly.
#[test]
fn line_colours_read_on_white() {
    let lin = |c: u8| {
        let c = c as f64 / 255.0;
        if c <= 0.04045 {
            c / 12.92
        } else {
            ((c + 0.055) / 1.055).powf(2.4)
        }
    };
    for (r, g, b) in fmfray::plot::SERIES_COLOURS {
        let y = 0.2126 * lin(r) + 0.7152 * lin(g) + 0.0722 * lin(b);
        assert!(y <= 0.5, "({r}, {g}, {b}): luminance {y:.2}");
    }
    let c = &fmfray::plot::SERIES_COLOURS[..3];
    for i in 0..3 {
        for j in 0..i {
            let d: i32 = [
                c[i].0 as i32 - c[j].0 as i32,
                c[i].1 as i32 - c[j].1 as i32,
                c[i].2 as i32 - c[j].2 as i32,
            ]
            .iter()
            .map(|x| x.abs())
            .sum();
            assert!(d > 100, "{:?} vs {:?}", c[i], c[j]);
        }
    }
}

/// Issue 32 item 11: stacked charts whose y labels differ in width ("0.0015" above, "0.6"
/// below) put their y axes at the same column, and a chart's bands (the orbit's eclipses) are
/// shaded.
#[test]
fn stacked_charts_line_up_and_shade_their_bands() {
    use fmfray::plot::charts::{LinePlot, Stacked};
    let curve = |scale: f64| -> Vec<(f64, f64)> {
        (0..=72)
            .map(|k| {
                let u = k as f64 * 5.0;
                (u, scale * u.to_radians().sin())
            })
            .collect()
    };
    let plot = |title, scale, bands: Option<(String, Vec<(f64, f64)>)>| LinePlot {
        title,
        x_label: "u [deg]",
        y_label: "y",
        series: vec![("a".into(), curve(scale))],
        markers: false,
        vlines: Vec::new(),
        bands,
    };
    let chart = Stacked(vec![
        plot(
            "small numbers",
            0.0015,
            Some(("eclipse".into(), vec![(140.0, 280.0)])),
        ),
        plot("large numbers", 0.6, None),
    ]);
    let (w, h) = (900u32, 800u32);
    let png = fmfray::plot::draw_image(fmfray::plot::ImageFormat::Png, w, h, &chart).unwrap();
    let (w2, h2, px) = decode(&png);
    assert_eq!((w2, h2), (w, h));
    let at = |x: u32, y: u32| {
        let o = ((y * w + x) * 3) as usize;
        (px[o], px[o + 1], px[o + 2])
    };
    // The y axis of each half: the first column dark over a third of the half's height.
    let axis = |y0: u32, y1: u32| {
        (0..w)
            .find(|&x| {
                (y0..y1)
                    .filter(|&y| {
                        let (r, g, b) = at(x, y);
                        r < 90 && g < 90 && b < 90
                    })
                    .count() as u32
                    > (y1 - y0) / 3
            })
            .expect("a y axis")
    };
    assert_eq!(axis(0, h / 2), axis(h / 2, h), "the x axes line up");
    // The band: bluish-grey pixels (the fill over white) in the upper half only.
    let shaded = |y0: u32, y1: u32| {
        (y0..y1)
            .flat_map(|y| (0..w).map(move |x| (x, y)))
            .filter(|&(x, y)| {
                let (r, g, b) = at(x, y);
                (220..=232).contains(&r) && r == g && b > r && b < 240
            })
            .count()
    };
    assert!(shaded(0, h / 2) > 10_000, "{}", shaded(0, h / 2));
    assert_eq!(shaded(h / 2, h), 0);
}
