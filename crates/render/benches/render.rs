//! Frames of 20 000 grains, as the conical-pile runs write them: full-HD 2D discs and 3D
//! spheres, each rendered, read back and encoded as PNG in memory (and the parts alone), and
//! the 3D figures' 1280x720 frame, the spheres on a floor.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use talus_render::{
    Camera, Frame, Grain, Label, Renderer, ScaleBar, Segment, Triangle, encode_png, palette,
};

const GRAINS: usize = 20_000;
/// Largest grain radius, m (d_max = 0.6 mm); radii are uniform in [R_MAX / 2, R_MAX].
const R_MAX: f32 = 0.3e-3;

/// A small deterministic generator (no dependency): uniform in [0, 1).
struct Lcg(u64);

impl Lcg {
    fn next(&mut self) -> f32 {
        self.0 = self
            .0
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (self.0 >> 40) as f32 / (1u64 << 24) as f32
    }
}

fn overlay() -> (Vec<Label>, Option<ScaleBar>) {
    let label = Label {
        text: "t = 0.75 s".into(),
        x: 24.0,
        y: 24.0,
        size: 32.0,
        color: [0.0, 0.0, 0.0, 1.0],
    };
    let bar = ScaleBar {
        length: 0.01,
        label: "1 cm".into(),
    };
    (vec![label], Some(bar))
}

/// 20 000 discs on a jittered lattice filling a 15 cm box, in strata, with a force network.
fn frame_2d() -> Frame {
    let mut rng = Lcg(1);
    let spacing = 2.0 * R_MAX;
    let per_row = (0.15 / spacing) as usize;
    let grains: Vec<Grain> = (0..GRAINS)
        .map(|i| {
            let (row, col) = (i / per_row, i % per_row);
            let x = -0.075 + (col as f32 + 0.5 * (row % 2) as f32 + 0.5) * spacing;
            let y = (row as f32 + 0.5) * spacing * 0.87;
            let radius = R_MAX * (0.5 + 0.5 * rng.next());
            Grain {
                center: [x, y, 0.0],
                radius,
                color: palette::strata(row / 10),
            }
        })
        .collect();
    let segments = grains
        .windows(2)
        .step_by(2)
        .map(|pair| Segment {
            a: pair[0].center,
            b: pair[1].center,
            width: 0.5 * pair[0].radius,
            color: [0.1, 0.1, 0.1, 1.0],
        })
        .collect();
    let (labels, scale_bar) = overlay();
    Frame {
        width: 1920,
        height: 1080,
        background: [1.0; 4],
        camera: Camera::Ortho2d {
            center: [0.0, 0.02],
            half_width: 0.08,
        },
        ground: Vec::new(),
        grains,
        segments,
        triangles: Vec::new(),
        labels,
        scale_bar,
        key: None,
    }
}

/// 20 000 spheres heaped in a 15 mm cylinder, seen in perspective.
fn frame_3d() -> Frame {
    let mut rng = Lcg(2);
    // About the mean diameter, so that the lattice is as dense as the polydisperse packing.
    let spacing = 1.5 * R_MAX;
    let radius = 7.5e-3;
    let n = (2.0 * radius / spacing) as i32;
    let mut grains = Vec::with_capacity(GRAINS);
    for layer in 0..100 {
        let z = (layer as f32 + 0.5) * spacing * 0.82;
        for i in 0..n {
            for j in 0..n {
                let x = -radius + (i as f32 + 0.5 * (layer % 2) as f32 + 0.5) * spacing;
                let y = -radius + (j as f32 + 0.5) * spacing;
                let r = (x * x + y * y).sqrt();
                // A cone of slope 0.6 above a flat bed 8 mm deep.
                if r <= radius - R_MAX && z <= 8e-3 + 0.6 * (radius - r) {
                    grains.push(Grain {
                        center: [x, y, z],
                        radius: R_MAX * (0.5 + 0.5 * rng.next()),
                        color: palette::viridis(z / 12e-3),
                    });
                }
            }
        }
    }
    grains.truncate(GRAINS);
    let (labels, scale_bar) = overlay();
    Frame {
        width: 1920,
        height: 1080,
        background: [0.95, 0.95, 0.95, 1.0],
        camera: Camera::Perspective {
            eye: [0.02, -0.025, 0.018],
            target: [0.0, 0.0, 0.003],
            fov_y_deg: 35.0,
        },
        ground: Vec::new(),
        grains,
        segments: Vec::new(),
        triangles: Vec::new(),
        labels,
        scale_bar,
        key: None,
    }
}

fn bench(c: &mut Criterion) {
    let mut renderer = Renderer::new().unwrap_or_else(|e| panic!("{e}"));
    eprintln!("adapter: {}", renderer.adapter_info());
    let mut group = c.benchmark_group("1920x1080");
    group.sample_size(10);
    for (name, frame) in [("2d_discs", frame_2d()), ("3d_spheres", frame_3d())] {
        assert_eq!(frame.grains.len(), GRAINS);
        group.bench_function(format!("{name}_render"), |b| {
            b.iter(|| renderer.render(black_box(&frame)).expect("render"))
        });
        let img = renderer.render(&frame).expect("render");
        group.bench_function(format!("{name}_png"), |b| {
            b.iter(|| encode_png(black_box(&img)).expect("encode"))
        });
        group.bench_function(format!("{name}_render_and_png"), |b| {
            b.iter(|| {
                encode_png(&renderer.render(black_box(&frame)).expect("render")).expect("encode")
            })
        });
    }
    group.finish();
    // the 3D figures' frame: 1280x720, the spheres on a floor (the ambient occlusion shades
    // both)
    let mut group = c.benchmark_group("1280x720");
    group.sample_size(10);
    let floor = [[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]]
        .map(|[x, y]| [x * 0.03, y * 0.03, 0.0]);
    let frame = Frame {
        width: 1280,
        height: 720,
        ground: Triangle::quad(floor, palette::floor()).to_vec(),
        ..frame_3d()
    };
    group.bench_function("3d_spheres_on_floor_render", |b| {
        b.iter(|| renderer.render(black_box(&frame)).expect("render"))
    });
    group.finish();
}

criterion_group! {
    name = benches;
    // Criterion's plots need a system font through plotters; our plotters build has none.
    config = Criterion::default().without_plots();
    targets = bench
}
criterion_main!(benches);
