//! Sphere impostors write their true depth: what is nearer hides what is farther, per pixel.

use talus_render::{Camera, Frame, Grain, Renderer};

const RED: [f32; 4] = [1.0, 0.0, 0.0, 1.0];
const BLUE: [f32; 4] = [0.0, 0.0, 1.0, 1.0];

fn renderer() -> Renderer {
    Renderer::new().unwrap_or_else(|e| panic!("{e}"))
}

fn sphere(center: [f32; 3], radius: f32, color: [f32; 4]) -> Grain {
    Grain {
        center,
        radius,
        color,
    }
}

fn frame(camera: Camera, grains: Vec<Grain>) -> Frame {
    Frame {
        width: 160,
        height: 120,
        background: [0.0, 0.0, 0.0, 1.0],
        camera,
        ground: Vec::new(),
        grains,
        segments: Vec::new(),
        triangles: Vec::new(),
        labels: Vec::new(),
        scale_bar: None,
        key: None,
    }
}

/// Looking along +y from y = -10 at the origin.
fn front_view() -> Camera {
    Camera::Perspective {
        eye: [0.0, -10.0, 0.0],
        target: [0.0, 0.0, 0.0],
        fov_y_deg: 40.0,
    }
}

/// Which of red and blue dominates a pixel.
fn hue(img: &image::RgbaImage, x: u32, y: u32) -> &'static str {
    let p = img.get_pixel(x, y);
    match (u16::from(p[0]), u16::from(p[2])) {
        (r, b) if r > 2 * b && r > 20 => "red",
        (r, b) if b > 2 * r && b > 20 => "blue",
        _ => "neither",
    }
}

#[test]
fn near_sphere_hides_far_sphere_in_either_order() {
    let near = sphere([0.0, -3.0, 0.0], 1.0, RED);
    let far = sphere([0.0, 3.0, 0.0], 3.5, BLUE);
    let mut renderer = renderer();
    for grains in [vec![near, far], vec![far, near]] {
        let img = renderer
            .render(&frame(front_view(), grains))
            .expect("render");
        assert_eq!(hue(&img, 80, 60), "red", "{}", renderer.adapter_info());
        // The far sphere is larger on screen: it shows around the near one.
        assert_eq!(hue(&img, 80, 60 - 36), "blue");
    }
}

#[test]
fn interpenetrating_spheres_cut_each_other_per_pixel() {
    // Equal spheres side by side, overlapping: left of the middle the left one's surface is
    // nearer, right of it the right one's, although their centres are equally far.
    let grains = vec![
        sphere([-0.5, 0.0, 0.0], 1.0, RED),
        sphere([0.5, 0.0, 0.0], 1.0, BLUE),
    ];
    let img = renderer()
        .render(&frame(front_view(), grains))
        .expect("render");
    assert_eq!(hue(&img, 80 - 6, 60), "red");
    assert_eq!(hue(&img, 80 + 6, 60), "blue");
}

#[test]
fn cut_away_drops_grains_in_front_of_the_plane() {
    // The plane x = 0 seen from +x: the sphere at x = +1 lies in front of the cut.
    let camera = Camera::CutAway {
        origin: [0.0, 0.0, 0.0],
        normal: [1.0, 0.0, 0.0],
        up: [0.0, 0.0, 1.0],
        half_width: 4.0,
    };
    let grains = vec![
        sphere([1.0, 0.0, 0.0], 1.0, RED),
        sphere([-1.0, 0.0, 0.0], 1.0, BLUE),
    ];
    let img = renderer().render(&frame(camera, grains)).expect("render");
    assert_eq!(hue(&img, 80, 60), "blue");
}
