//! The frames' unit tests: clipping, framing and the figures' strips.

use talus_render::Camera;
use talus3d::Vector as DVec3;

use super::draw::{BAND_COLOR, clip, clip_polygon, corners, fan};
use super::framing::scale_bar;
use super::strip::STRIP_BAND_PX;
use super::*;

#[test]
fn segments_are_clipped_to_the_box() {
    let unit = [[-1.0, -1.0, f64::NEG_INFINITY], [1.0, 1.0, f64::INFINITY]];
    let clipped = clip([-3.0, 0.0, 0.0], [3.0, 0.0, 0.0], &unit);
    assert_eq!(clipped, Some([[-1.0, 0.0, 0.0], [1.0, 0.0, 0.0]]));
    assert_eq!(clip([2.0, 0.0, 0.0], [3.0, 1.0, 0.0], &unit), None);
    let inside = [[0.5, 0.5, 0.0], [-0.5, 0.0, 0.0]];
    assert_eq!(clip(inside[0], inside[1], &unit), Some(inside));
}

/// A 2D snapshot of discs of radius 1 mm at `centres` (m), on a floor at height 0.
fn discs(centres: &[[f64; 2]]) -> Snapshot {
    let grains = (0..)
        .zip(centres)
        .map(|(id, &[x, y])| talus_snapshot::GrainState {
            id,
            position: [x, y, 0.0],
            velocity: [0.0; 3],
            angular_velocity: [0.0; 3],
            radius: 1e-3,
            mass: 1e-5,
            origin: [x, y, 0.0],
            wet: false,
            fixed: false,
        })
        .collect();
    let floor = talus_snapshot::WallState {
        id: 1000,
        velocity: [0.0; 3],
        outline: vec![[[-1.0, 0.0, 0.0], [1.0, 0.0, 0.0]]],
    };
    Snapshot {
        dim: 2,
        time: 0.0,
        step: 0,
        grains,
        walls: vec![floor],
        contacts: Vec::new(),
        bridges: Vec::new(),
    }
}

#[test]
fn a_2d_floor_slab_is_one_band_cut_to_the_view_and_an_open_wall_its_lines() {
    // a box's edges as a 2D outline gives them: corner pairs, not in loop order
    let [a, b, c, d] = [
        [-1.0, -0.1, 0.0],
        [1.0, -0.1, 0.0],
        [-1.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
    ];
    let slab = vec![[a, b], [a, c], [b, d], [c, d]];
    assert_eq!(corners(&slab), Some(vec![a, b, d, c]));
    assert_eq!(corners(&[[a, b]]), None);
    assert_eq!(corners(&[[a, c], [b, d]]), None, "an enclosure's two sides");
    let view = [[-0.5, -0.05, f64::NEG_INFINITY], [0.5, 1.0, f64::INFINITY]];
    let cut = clip_polygon(corners(&slab).unwrap(), &view);
    let area: f64 = fan(&cut, BAND_COLOR)
        .iter()
        .map(|t| {
            let [p, q, r] = t.p.map(|v| v.map(f64::from));
            0.5 * ((q[0] - p[0]) * (r[1] - p[1]) - (r[0] - p[0]) * (q[1] - p[1])).abs()
        })
        .sum();
    assert!((area - 1.0 * 0.05).abs() < 1e-6, "{area}");

    let mut snapshot = discs(&[[0.0, 0.001]]);
    snapshot.walls.push(talus_snapshot::WallState {
        id: 1001,
        velocity: [0.0; 3],
        outline: slab,
    });
    let style = FrameStyle::default();
    let frame = frame(&snapshot, &Framing::new(&snapshot, &style), &style);
    assert!(!frame.triangles.is_empty(), "the slab is filled");
    let wall_lines = frame.segments.iter().filter(|s| s.a[1] == s.b[1]).count();
    assert_eq!(wall_lines, 1, "the open floor line alone is a line");
}

#[test]
fn the_strips_of_a_spread_pile_are_cropped_to_its_grains() {
    // a column 20 mm wide and high, then spread 100 mm wide and 10 mm high, one disc
    // rolled 400 mm away
    let row = |n: usize, width: f64, y: f64| {
        (0..n).map(move |k| [width * (k as f64 / (n - 1) as f64 - 0.5), y])
    };
    let column: Vec<[f64; 2]> = (0..10)
        .flat_map(|j| row(10, 0.02, 1e-3 + 2e-3 * j as f64))
        .collect();
    let mut spread: Vec<[f64; 2]> = (0..5)
        .flat_map(|j| row(20, 0.1, 1e-3 + 2e-3 * j as f64))
        .collect();
    spread[0] = [0.4, 1e-3];
    let style = FrameStyle {
        size: (1280, 720),
        ..FrameStyle::default()
    };
    let (first, last) = (discs(&column), discs(&spread));
    let framing = Framing::new(&first, &style);
    let (strip, (w, h)) = framing
        .strip(&[first, last], style.size, PANEL_ROOM)
        .expect("a 2D pile");
    assert_eq!(w, 1280);
    // 122 mm of view over the 102 mm spread; the column's 20 mm, 15 % above it, and
    // the band for the scale bar
    let px = 0.6 * 0.102 * 2.0 / 1280.0;
    assert!((strip.px - px).abs() < 1e-3 * px, "{} m a pixel", strip.px);
    let expected = (1.15 * 0.020 / px + STRIP_BAND_PX).ceil();
    assert_eq!(f64::from(h), expected);
    assert!(h < 720 / 2, "a wide strip");
    // a pile higher than wide has no strip
    let tall: Vec<[f64; 2]> = (0..40)
        .flat_map(|j| row(3, 0.004, 1e-3 + 2e-3 * j as f64))
        .collect();
    let tall = discs(&tall);
    assert!(
        Framing::new(&tall, &style)
            .strip(&[tall], style.size, PANEL_ROOM)
            .is_none()
    );
}

/// Spheres 1 mm across at `points`, on a floor at z = 0.
fn spheres(points: Vec<[f64; 3]>) -> Snapshot {
    let mut s = discs(&[]);
    s.dim = 3;
    s.walls[0].outline = vec![[[-0.05, -0.05, 0.0], [0.05, 0.05, 0.0]]];
    s.grains = (0..)
        .zip(points)
        .map(|(id, position)| talus_snapshot::GrainState {
            id,
            position,
            radius: 5e-4,
            origin: position,
            ..discs(&[[0.0, 0.0]]).grains[0].clone()
        })
        .collect();
    s
}

/// The points of a square grid 1 mm apart within `half` of the axis, at height `z`.
fn disc(half: f64, z: f64) -> impl Iterator<Item = [f64; 3]> {
    let n = (half / 1e-3) as i32;
    (-n..=n)
        .flat_map(move |i| (-n..=n).map(move |j| [f64::from(i) * 1e-3, f64::from(j) * 1e-3, z]))
        .filter(move |p| p[0].hypot(p[1]) <= half)
}

/// A column of spheres `across` wide and `layers` mm high.
fn column(across: f64, layers: u32) -> Snapshot {
    spheres(
        (0..layers)
            .flat_map(|k| disc(0.5 * across, 5e-4 + 1e-3 * f64::from(k)))
            .collect(),
    )
}

/// The lowest and highest pixels (x, y; y down) of the grains of `panels` in a perspective
/// `strip` of `size`, each checked to be inside it.
fn pixel_bounds(strip: &Framing, (w, h): (u32, u32), panels: &[Snapshot]) -> ([f64; 2], [f64; 2]) {
    let Camera::Perspective {
        eye,
        target,
        fov_y_deg,
    } = strip.camera
    else {
        panic!("a perspective");
    };
    let (eye, target) = (
        DVec3::from(eye.map(f64::from)),
        DVec3::from(target.map(f64::from)),
    );
    let forward = (target - eye).normalize();
    let right = forward.cross(DVec3::Z).normalize();
    let up = right.cross(forward);
    let per_tan = 0.5 * f64::from(h) / (0.5 * f64::from(fov_y_deg).to_radians()).tan();
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for g in panels.iter().flat_map(|s| &s.grains) {
        let q = DVec3::from(g.position) - eye;
        let x = 0.5 * f64::from(w) + q.dot(right) / q.dot(forward) * per_tan;
        let y = 0.5 * f64::from(h) - q.dot(up) / q.dot(forward) * per_tan;
        assert!(
            (0.0..f64::from(w)).contains(&x) && (0.0..f64::from(h)).contains(&y),
            "{x}, {y}"
        );
        (lo, hi) = ([lo[0].min(x), lo[1].min(y)], [hi[0].max(x), hi[1].max(y)]);
    }
    (lo, hi)
}

#[test]
fn a_3d_strip_holds_every_panel_close_up() {
    // a column of spheres 4 mm across and 12 mm high, then spread 16 mm across and 2 mm
    // high, on a floor at z = 0
    let column = column(4e-3, 12);
    let spread = spheres(disc(8e-3, 5e-4).chain(disc(4e-3, 1.5e-3)).collect());
    let style = FrameStyle::default();
    let framing = Framing::new(&column, &style);
    let panels = [column, spread];
    let (strip, (w, h)) = framing
        .strip(&panels, style.size, PANEL_ROOM)
        .expect("a 3D pile");
    assert_eq!(w, 1280);
    assert!(h <= 720, "{h} px high");
    let (lo, hi) = pixel_bounds(&strip, (w, h), &panels);
    // the grains fill the frame's width, or its whole height (but its margins and the
    // room above): no closer camera holds them
    let (wide, tall) = (hi[0] - lo[0], hi[1] - lo[1]);
    assert!(
        wide > 0.8 * f64::from(w) || (h == 720 && tall > 0.7 * 720.0),
        "{wide} x {tall} px of {w} x {h}"
    );
}

#[test]
fn a_standing_column_fills_its_final_figure_below_the_labels() {
    // a wet column 6 mm across and 8 mm high, standing: as tall as the frame holds it,
    // its top below the band of the time stamp and the flank labels (the top sixth)
    let style = FrameStyle::default();
    let column = column(6e-3, 8);
    let (strip, (w, h)) = Framing::new(&column, &style)
        .final_strip(&column, style.size)
        .expect("a 3D pile");
    assert_eq!((w, h), (1280, 720));
    let (lo, hi) = pixel_bounds(&strip, (w, h), std::slice::from_ref(&column));
    assert!(lo[1] > 720.0 / 6.0, "its top at {} px", lo[1]);
    assert!(hi[1] - lo[1] > 0.6 * 720.0, "{} px high", hi[1] - lo[1]);
}

#[test]
fn world_points_map_to_their_pixels_in_2d_only() {
    let style = FrameStyle::default();
    let framing = Framing::new(&discs(&[[0.0, 1e-3], [0.01, 1e-3]]), &style);
    let Camera::Ortho2d { center, half_width } = framing.camera else {
        panic!("a 2D camera");
    };
    let (cx, cy, hw) = (
        f64::from(center[0]),
        f64::from(center[1]),
        f64::from(half_width),
    );
    let centre = framing.to_pixel([cx, cy, 0.0], style.size).unwrap();
    assert!((centre[0] - 640.0).abs() < 1e-3 && (centre[1] - 360.0).abs() < 1e-3);
    // the top-right corner: a 16:9 frame is 0.5625 half widths high from its centre
    let corner = framing
        .to_pixel([cx + hw, cy + 0.5625 * hw, 0.0], style.size)
        .unwrap();
    assert!(
        (corner[0] - 1280.0).abs() < 1e-2 && (corner[1] - 0.0).abs() < 1e-2,
        "{corner:?}"
    );
    let mut sphere = discs(&[[0.0, 1e-3]]);
    sphere.dim = 3;
    let perspective = Framing::new(&sphere, &style);
    assert_eq!(perspective.to_pixel([0.0; 3], style.size), None);
}

#[test]
fn scale_bars_are_round_lengths() {
    assert_eq!(scale_bar(0.0081).label, "5 mm");
    assert_eq!(scale_bar(0.0031).label, "2 mm");
    assert_eq!(scale_bar(0.15).label, "100 mm");
    assert_eq!(scale_bar(2.5).label, "2 m");
    assert_eq!(scale_bar(0.00012).label, "100 \u{b5}m");
}
