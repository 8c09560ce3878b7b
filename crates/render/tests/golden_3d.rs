//! A small 3D heap on a floor, in perspective and from the side (cut-away), against committed
//! reference images rendered on Vulkan's CPU adapter (Mesa lavapipe), and on GL's (Mesa
//! llvmpipe); and the ambient occlusion's contact shadow. Regenerate the references with
//! `TALUS_BLESS=1 cargo test -p talus-render --test golden_3d`.

mod support;

use support::{
    assert_matches_reference, assert_near_reference, gl, lavapipe, scale_bar, time_stamp,
};
use talus_render::{Camera, Frame, Grain, Segment, Triangle, palette};

/// A square of floor at z = 0, 12 wide.
fn floor() -> Vec<Triangle> {
    let corners = [[-6.0, -6.0], [6.0, -6.0], [6.0, 6.0], [-6.0, 6.0]].map(|[x, y]| [x, y, 0.0]);
    Triangle::quad(corners, [0.6, 0.6, 0.6, 1.0]).to_vec()
}

/// Three layers of unit spheres in a pyramid on the floor, a grid on the floor and a
/// see-through wall behind them.
fn heap(camera: Camera) -> Frame {
    let mut grains = Vec::new();
    for (layer, n) in [(0, 4), (1, 3), (2, 2)] {
        for i in 0..n {
            for j in 0..n {
                let offset = 1.0 - f32::from(n as u8);
                grains.push(Grain {
                    center: [
                        offset + 2.0 * i as f32,
                        offset + 2.0 * j as f32,
                        1.0 + std::f32::consts::SQRT_2 * layer as f32,
                    ],
                    radius: 1.0,
                    color: palette::strata(i + j + layer),
                });
            }
        }
    }
    let grid = (-3..=3).flat_map(|k| {
        let o = 2.0 * k as f32;
        [
            ([o, -6.0, 0.0], [o, 6.0, 0.0]),
            ([-6.0, o, 0.0], [6.0, o, 0.0]),
        ]
    });
    Frame {
        width: 160,
        height: 120,
        background: [1.0; 4],
        camera,
        ground: floor(),
        grains,
        segments: grid
            .map(|(a, b)| Segment {
                a,
                b,
                width: 0.05,
                color: [0.4, 0.4, 0.4, 1.0],
            })
            .collect(),
        triangles: vec![Triangle {
            p: [[-6.0, 6.0, 0.0], [6.0, 6.0, 0.0], [0.0, 6.0, 5.0]],
            color: [0.3, 0.3, 0.8, 0.3],
        }],
        labels: vec![time_stamp()],
        scale_bar: Some(scale_bar()),
        key: None,
    }
}

fn perspective() -> Camera {
    Camera::Perspective {
        eye: [0.0, -16.0, 9.0],
        target: [0.0, 0.0, 1.5],
        fov_y_deg: 40.0,
    }
}

/// The cut-away from the side.
fn side() -> Camera {
    Camera::CutAway {
        origin: [0.0, -100.0, 2.5],
        normal: [0.0, -1.0, 0.0],
        up: [0.0, 0.0, 1.0],
        half_width: 7.0,
    }
}

#[test]
fn heap_in_perspective_matches_reference_image() {
    let renderer = &mut lavapipe();
    let img = renderer.render(&heap(perspective())).expect("render");
    assert_matches_reference(renderer, &img, "scene_3d");
}

#[test]
fn heap_from_the_side_matches_reference_image() {
    let renderer = &mut lavapipe();
    let img = renderer.render(&heap(side())).expect("render");
    assert_matches_reference(renderer, &img, "scene_3d_side");
}

/// wgpu's GL backend, whose GLSL cannot load a depth texture as such, draws the heap and its
/// ambient occlusion as Vulkan does (issue 40: the renderer panicked there).
#[test]
fn heap_on_gl_matches_reference_images() {
    let Some(renderer) = &mut gl() else { return };
    for (camera, name) in [(perspective(), "scene_3d"), (side(), "scene_3d_side")] {
        let img = renderer.render(&heap(camera)).expect("render");
        assert_near_reference(renderer, &img, name);
    }
}

#[test]
fn a_grain_on_the_floor_shades_the_floor_around_its_contact_and_nowhere_else() {
    let renderer = &mut lavapipe();
    let mut bare = heap(perspective());
    (bare.segments, bare.triangles, bare.labels, bare.scale_bar) = (vec![], vec![], vec![], None);
    bare.grains.clear();
    let mut with = bare.clone();
    with.grains.push(Grain {
        center: [0.0, 0.0, 1.0],
        radius: 1.0,
        color: [0.8, 0.05, 0.05, 1.0],
    });
    let (bare, with) = (
        renderer.render(&bare).expect("render"),
        renderer.render(&with).expect("render"),
    );
    // the sphere's pixels (red), their centroid and radius in pixels
    let is_red = |p: &image::Rgba<u8>| u16::from(p[0]) > 2 * u16::from(p[1]).max(10);
    let red: Vec<(f32, f32)> = with
        .enumerate_pixels()
        .filter(|(_, _, p)| is_red(p))
        .map(|(x, y, _)| (x as f32, y as f32))
        .collect();
    let n = red.len() as f32;
    let centre = red
        .iter()
        .fold((0.0, 0.0), |(a, b), (x, y)| (a + x / n, b + y / n));
    let radius = (n / std::f32::consts::PI).sqrt();
    let (mut shaded, mut far) = (0, 0);
    for ((x, y, a), b) in bare.enumerate_pixels().zip(with.pixels()) {
        if is_red(b) {
            continue;
        }
        let distance = (x as f32 - centre.0).hypot(y as f32 - centre.1);
        let darker = i16::from(a[1]) - i16::from(b[1]);
        if darker > 10 {
            shaded += 1;
            assert!(
                distance < 2.0 * radius,
                "shaded at {x}, {y}: {distance} px from the grain"
            );
        }
        if distance > 2.5 * radius {
            far += 1;
            // (depth quantisation on the floor seen at a grazing angle: a level or two)
            assert!(
                darker.abs() <= 3,
                "the open floor at {x}, {y} changed by {darker}"
            );
        }
    }
    assert!(
        shaded > 30 && far > 1000,
        "{shaded} floor pixels shaded, {far} far"
    );
}
