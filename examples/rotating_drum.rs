//! A rotating drum: the dynamic angle of repose against the rotation speed.
//!
//! 340 grains (radii 0.4–0.6 mm, friction 0.5 between grains, 0.8 on the drum) half fill a
//! vertical drum of radius 15 mm: a closed polyline of 120 segments, a wall like any other.
//! A system added to the schedule, `drum_rotation`, spins the drum up to a constant angular
//! velocity `omega` (counter-clockwise) over 0.1 s by setting the wall's `AngularVelocity`;
//! `nscd_solve` turns the wall's `Orientation` with it and the wall's surface velocity
//! enters every grain–wall contact. The grains settle once, and each speed restarts from
//! that state (a `Checkpoint` restored into a fresh drum). The bed is carried up the right
//! side until its free surface flows; once the drum has turned one radian the surface is
//! sampled every 0.05 rad of rotation and its slope fitted by least squares (the highest
//! grain top in bins one grain wide across the middle half of the drum).
//!
//! The example shows the dynamic angle rising with the Froude number `Fr = omega^2 R / g`
//! (1 to 8 rad/s: Fr from 1.5e-3 to 0.1), from the rolling regime, where the surface
//! fluctuates with avalanches, to cascading, where it steepens and curves.
//!
//! Run it with `cargo run --release --example rotating_drum` (about a minute): it prints the
//! table and writes `table.csv` and `angle_vs_speed.png` into `runs/examples/rotating_drum/`.

mod common;

use std::time::Instant;

use common::{MU, R_MAX, R_MIN, Table};
use talus2d::checkpoint::{Checkpoint, RunTotals};
use talus2d::hecs::{Entity, World};
use talus2d::math::{IDENTITY, parry::shape::SharedShape};
use talus2d::scenes::{FillError, Region, random_fill};
use talus2d::{
    Access, AngularVelocity, App, Data, Grain, GrainSpec, MaterialId, MaterialTable, Params,
    Position, Resources, ScheduleError, SettleParams, Vector, WallShape,
};

/// The presets' fast solver settings at time step `dt` (s): MigFlow's displacement stopping
/// rule at 3e-8 m (well below `R_MIN`) and overlap pushed out at up to 1 mm/s.
fn params(dt: f64) -> Params {
    let mut params = Params {
        dt,
        ..Params::default()
    };
    params.solver.displacement_tol = Some(3e-8);
    params.solver.max_push_speed = 1e-3;
    params
}

/// Sand (quartz density) and a wall material, with [`MU`] between every pair.
fn materials() -> (MaterialTable, MaterialId, MaterialId) {
    let mut materials = MaterialTable::default();
    let sand = materials.add("sand", 2650.0, MU);
    let wall = materials.add("wall", 2650.0, MU);
    (materials, sand, wall)
}

/// Settling before the experiment: at rest below 1 mm/s (root mean square), within 1 s.
const SETTLE: SettleParams = SettleParams {
    speed: 1e-3,
    max_time: 1.0,
};

/// Inner radius of the drum (m).
const DRUM_RADIUS: f64 = 0.015;
/// Segments of the polyline drum: about one grain diameter each, a slight roughness that
/// keeps the bed from slipping as a block.
const SEGMENTS: usize = 120;
/// Friction between the grains and the drum: a rough lining, so the drum drags the bed.
const MU_WALL: f64 = 0.8;
/// Time to reach the set angular velocity (s).
const SPIN_UP: f64 = 0.1;
/// Rotation before sampling (rad): the bed tilts up to its static angle and starts flowing.
const TRANSIENT: f64 = 1.0;
/// Rotation between two samples of the surface (rad).
const SAMPLE_EVERY: f64 = 0.05;
/// Samples per speed.
const SAMPLES: usize = 40;
/// The rotation speeds (rad/s).
const OMEGAS: [f64; 4] = [1.0, 2.0, 4.0, 8.0];

/// The system that drives the drum: its angular velocity ramps up linearly to `omega` (rad/s)
/// over [`SPIN_UP`], and is zero while the deposit settles. Walls are kinematic, so the
/// solver keeps whatever this sets and integrates the orientation from it.
fn drum_rotation(drum: Entity, omega: f64) -> impl FnMut(&mut World, &mut Resources) + Send {
    move |world, res| {
        let w = if res.settling {
            0.0
        } else {
            omega * (res.clock.time / SPIN_UP).min(1.0)
        };
        if let Ok(mut angular) = world.get::<&mut AngularVelocity>(drum) {
            angular.0 = w;
        }
    }
}

/// What `drum_rotation` reads and writes: it sets the drum's angular velocity from the clock.
const DRUM_ROTATION: Access = Access {
    reads: &[Data::Clock],
    writes: &[Data::Walls],
};

/// A closed polyline approximating the circle of `radius` about the wall's origin.
fn circle(radius: f64, segments: usize) -> WallShape {
    let vertices = (0..segments)
        .map(|k| {
            let a = k as f64 * std::f64::consts::TAU / segments as f64;
            radius * Vector::new(a.cos(), a.sin())
        })
        .collect();
    let indices = (0..segments as u32)
        .map(|k| [k, (k + 1) % segments as u32])
        .collect();
    WallShape::Shape(SharedShape::polyline(vertices, Some(indices)))
}

/// The empty drum about the origin, spun at `omega` (rad/s) by the `drum_rotation` system;
/// returns it with the grains' material.
fn drum(omega: f64) -> Result<(App, MaterialId), ScheduleError> {
    let (mut materials, sand, wall) = materials();
    materials.set_friction(sand, wall, MU_WALL);
    let mut app = App::new(params(1e-4), materials);
    let drum = app.spawn_wall(circle(DRUM_RADIUS, SEGMENTS), wall, Vector::ZERO, IDENTITY);
    app.schedule.insert_after(
        "wall_lift",
        "drum_rotation",
        DRUM_ROTATION,
        drum_rotation(drum, omega),
    )?;
    Ok((app, sand))
}

/// Grains from a loose random fill of the drum's bounding square, those inside the drum
/// kept: about half full once settled.
fn fill(app: &mut App, sand: MaterialId) -> Result<(), FillError> {
    let region = Region {
        min: Vector::splat(-DRUM_RADIUS),
        max: Vector::splat(DRUM_RADIUS),
    };
    for (position, radius) in random_fill(region, 450, R_MIN, R_MAX, 7)? {
        // the polygon's sides lie up to R (1 - cos(pi / SEGMENTS)) inside the circle
        if position.length() < DRUM_RADIUS * (1.0 - 1e-3) - radius {
            app.spawn_grain(GrainSpec {
                position,
                radius,
                material: sand,
                velocity: Vector::ZERO,
            });
        }
    }
    Ok(())
}

/// The angle (degrees, positive rising to the right) of the least-squares line through the
/// free surface: the highest grain top in bins of one largest diameter across the middle
/// half of the drum.
fn surface_angle(app: &App) -> Option<f64> {
    let (half, bin) = (0.5 * DRUM_RADIUS, 2.0 * R_MAX);
    let bins = (2.0 * half / bin).floor() as usize;
    let mut top = vec![f64::NEG_INFINITY; bins];
    for (grain, x) in app.world.query::<(&Grain, &Position)>().iter() {
        let k = ((x.0.x + half) / bin).floor();
        if k >= 0.0 && (k as usize) < bins {
            let k = k as usize;
            top[k] = top[k].max(x.0.y + grain.radius);
        }
    }
    let profile: Vec<(f64, f64)> = top
        .iter()
        .enumerate()
        .filter(|(_, h)| h.is_finite())
        .map(|(k, &h)| (-half + (k as f64 + 0.5) * bin, h))
        .collect();
    if profile.len() < 3 {
        return None;
    }
    let n = profile.len() as f64;
    let (mx, my) = profile
        .iter()
        .fold((0.0, 0.0), |(a, b), &(x, y)| (a + x / n, b + y / n));
    let (sxy, sxx) = profile.iter().fold((0.0, 0.0), |(a, b), &(x, y)| {
        (a + (x - mx) * (y - my), b + (x - mx) * (x - mx))
    });
    Some((sxy / sxx).atan().to_degrees())
}

/// Mean and standard deviation.
fn mean_std(values: &[f64]) -> (f64, f64) {
    let n = values.len() as f64;
    let mean = values.iter().sum::<f64>() / n;
    let var = values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n;
    (mean, var.sqrt())
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = common::out_dir("rotating_drum")?;
    let mut table = Table::new(&[
        "omega_rad_s",
        "froude",
        "grains",
        "angle_mean_deg",
        "angle_std_deg",
        "samples",
        "wall_s",
    ]);
    // settle once; every speed starts from this state, restored into a drum of its own
    let clock = Instant::now();
    let (mut settled, sand) = drum(0.0)?;
    fill(&mut settled, sand)?;
    settled.settle(&SETTLE, |_| {})?;
    let state = Checkpoint::capture(&settled, RunTotals::default());
    eprintln!("settled ({:.1} s)", clock.elapsed().as_secs_f64());
    for omega in OMEGAS {
        let clock = Instant::now();
        let (mut app, _) = drum(omega)?;
        state.restore(&mut app);
        let grains = app.grain_count();
        // the time at which the drum has turned `angle` (rad), the spin-up included
        let time_at = |angle: f64| angle / omega + 0.5 * SPIN_UP;
        let mut angles = Vec::with_capacity(SAMPLES);
        for k in 0..SAMPLES {
            app.run_until(time_at(TRANSIENT + k as f64 * SAMPLE_EVERY));
            angles.extend(surface_angle(&app));
        }
        let (mean, std) = mean_std(&angles);
        let froude = omega * omega * DRUM_RADIUS / app.resources.params.gravity.length();
        let wall_s = clock.elapsed().as_secs_f64();
        eprintln!("omega {omega} rad/s: {mean:.1} deg ({wall_s:.1} s)");
        table.push(vec![
            omega,
            froude,
            grains as f64,
            mean,
            std,
            angles.len() as f64,
            wall_s,
        ]);
    }
    table.write(&out.join("table.csv"))?;
    // the band the surface angle fluctuates in: avalanches at low speed, a steady flow above
    let spread = |sign: f64| -> Vec<(f64, f64)> {
        let std = table.column("angle_std_deg");
        common::points(&table, "omega_rad_s", "angle_mean_deg")
            .into_iter()
            .zip(std)
            .map(|((w, a), s)| (w, a + sign * s))
            .collect()
    };
    common::plot(
        &out.join("angle_vs_speed.png"),
        "Rotating drum: dynamic angle of repose",
        "angular velocity (rad/s)",
        "angle of the free surface (deg)",
        vec![
            (
                "surface fit, mean of the samples".into(),
                common::points(&table, "omega_rad_s", "angle_mean_deg"),
            ),
            ("mean + std".into(), spread(1.0)),
            ("mean - std".into(), spread(-1.0)),
        ],
    )?;
    println!("wrote {}", out.display());
    Ok(())
}
