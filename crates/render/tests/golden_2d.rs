//! A tiny 2D scene against a committed reference image, rendered on Vulkan's CPU adapter
//! (Mesa lavapipe), and the same scene on GL's (Mesa llvmpipe). Regenerate the reference with
//! `TALUS_BLESS=1 cargo test -p talus-render --test golden_2d`.

mod support;

use support::{
    assert_matches_reference, assert_near_reference, gl, lavapipe, scale_bar, time_stamp,
};
use talus_render::{Camera, Frame, Grain, Segment, palette};

fn scene() -> Frame {
    let grain = |x, y, radius, color| Grain {
        center: [x, y, 0.0],
        radius,
        color,
    };
    Frame {
        width: 128,
        height: 96,
        background: [0.9, 0.9, 0.9, 1.0],
        camera: Camera::Ortho2d {
            center: [0.0, 0.0],
            half_width: 4.0,
        },
        ground: Vec::new(),
        grains: vec![
            grain(-2.0, -1.5, 1.0, palette::strata(0)),
            grain(0.0, -1.5, 1.0, palette::strata(1)),
            grain(-1.0, 0.2, 1.0, palette::viridis(0.2)),
            grain(2.2, -1.2, 1.3, palette::viridis(0.9)),
        ],
        segments: vec![Segment {
            a: [-2.0, -1.5, 0.0],
            b: [-1.0, 0.2, 0.0],
            width: 0.25,
            color: [0.8, 0.05, 0.05, 1.0],
        }],
        triangles: Vec::new(),
        labels: vec![time_stamp()],
        scale_bar: Some(scale_bar()),
        key: None,
    }
}

#[test]
fn scene_2d_matches_reference_image() {
    let renderer = &mut lavapipe();
    let img = renderer.render(&scene()).expect("render");
    assert_matches_reference(renderer, &img, "scene_2d");
}

/// wgpu's GL backend draws the scene as Vulkan does (issue 40: the renderer works on every
/// backend wgpu offers).
#[test]
fn scene_2d_on_gl_matches_reference_image() {
    let Some(renderer) = &mut gl() else { return };
    let img = renderer.render(&scene()).expect("render");
    assert_near_reference(renderer, &img, "scene_2d");
}

#[test]
fn disc_edges_are_anti_aliased() {
    let mut frame = scene();
    frame.labels.clear();
    frame.scale_bar = None;
    frame.segments.clear();
    frame.background = [1.0; 4];
    frame.grains = vec![Grain {
        center: [0.0, 0.0, 0.0],
        // Edges off the pixel grid (16 px a unit), so edge pixels are partly covered.
        radius: 2.03,
        color: [0.0, 0.0, 0.0, 1.0],
    }];
    let img = lavapipe().render(&frame).expect("render");
    // Along the middle row the disc's edge crosses from white to black through greys.
    let row = img.height() / 2;
    let greys = (0..img.width())
        .map(|x| img.get_pixel(x, row)[0])
        .filter(|&v| (40..215).contains(&v))
        .count();
    assert!(
        (1..=6).contains(&greys),
        "{greys} grey pixels across two disc edges"
    );
}
