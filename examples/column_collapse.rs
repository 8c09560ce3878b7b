//! The collapse of a granular column released at once: runout and final height against the
//! column's aspect ratio.
//!
//! For each aspect ratio `a = H0 / L0` a column of 500 grains (radii 0.4–0.6 mm, friction
//! 0.5) of half-width `L0` is deposited between two walls on a rough floor and settled; at
//! t = 0 both walls are removed and the column spreads both ways. The scene is a scenario
//! file written for each column, with the format's features: the floor's `rough_floor` (a
//! row of fixed discs, as the glued grains of Staron & Hinch's base: discs without rolling
//! resistance would roll on a flat floor for ever), the deposit `within` the walls named
//! `sides`, and the sides' `remove_at = 0.0`, the release at once after the settling. Once
//! the pile has come to rest (its feet and height unchanged over 0.06 s) the standard
//! `measure` system's observables give its feet (the outer edges of the pile's free surface)
//! and its height on the axis; the initial column is measured the same way just before
//! release. The runout is the mean of both feet's advance, `L_f - L_0`.
//!
//! The example shows the normalised runout `(L_f - L_0) / L_0` growing with `a`, and the top
//! of a squat column (`a` = 0.5) left in place while a tall one ends at a fraction of its
//! height, as in the planar experiments of Lube et al. (2005) and the simulations of Staron &
//! Hinch (2005).
//!
//! Run it with `cargo run --release --example column_collapse` (about half a minute): it
//! prints the table and writes `table.csv` and `runout_vs_aspect.png` into
//! `runs/examples/column_collapse/`.

mod common;

use std::path::Path;
use std::time::Instant;

use common::{MU, R_MAX, R_MIN, Table};
use talus2d::App;
use talus2d::measure::Observables;
use talus2d::scenario::Scenario;

/// Grains per column.
const GRAINS: usize = 500;
/// The aspect ratios `H0 / L0`.
const ASPECTS: [f64; 4] = [0.5, 1.0, 2.0, 4.0];
/// Packing fraction of a settled 2D deposit, to size the column for its aspect ratio.
const PACKING: f64 = 0.82;
/// Interval between two checks of the pile's geometry (s).
const CHECK_EVERY: f64 = 0.02;
/// The pile is at rest when its feet and height moved less than this (m) over three checks.
const AT_REST: f64 = 0.05 * R_MIN;
/// Longest collapse simulated (s).
const MAX_TIME: f64 = 1.5;
/// Half-length of the floor (m), past the longest runout.
const FLOOR_HALF_LENGTH: f64 = 0.08;

/// The half-width `L0` (m) that makes `GRAINS` grains a column of aspect ratio `aspect`:
/// `2 L0 * aspect L0 * PACKING` is the grains' area.
fn half_width(aspect: f64) -> f64 {
    let r2 = (R_MIN * R_MIN + R_MIN * R_MAX + R_MAX * R_MAX) / 3.0; // mean r^2, r uniform
    let area = GRAINS as f64 * std::f64::consts::PI * r2 / PACKING;
    (area / (2.0 * aspect)).sqrt()
}

/// The scenario of the column of half-width `l0` and aspect ratio `aspect`: the floor's box
/// sits one rough grain's diameter below 0, so that the rough grains' tops and the column's
/// base are at height 0; the sides are twice as tall as the column.
fn scenario(l0: f64, aspect: f64) -> String {
    let (floor, sides) = (FLOOR_HALF_LENGTH, 2.0 * aspect * l0);
    format!(
        r#"
dim = 2
seed = 11
duration = {MAX_TIME}
dt = 1e-4
output_interval = {CHECK_EVERY}
gravity = [0.0, -9.81]
default_friction = {MU}

[solver]
displacement_tol = 3e-8   # m, the presets' (well below R_MIN)
max_push_speed = 1e-3     # m/s

[settle]
speed = 1e-3              # m/s, root mean square
max_time = 1.0            # s

[measure]
interval = {CHECK_EVERY}
axis_half_width = {axis}  # the top grain is looked for within two diameters of the axis

[domain]                  # grains that roll off the end of the floor are removed
min = [-{floor}, -0.01]
max = [{floor}, 1.0]

[[material]]
name = "sand"
density = 2650.0

[[material]]
name = "wall"
density = 2650.0

[[wall]]
material = "wall"
shape = {{ kind = "box", center = [0.0, {floor_y}], half_extents = [{floor}, 0.005] }}
rough_floor = {{ radius = [{R_MIN}, {R_MIN}] }}

[[wall]]                  # the column's sides, removed at once after the settling
material = "wall"
name = "sides"
shape = {{ kind = "cylinder", center = [0.0, {centre}], radius = {l0}, height = {sides} }}
remove_at = 0.0

[[grains]]
material = "sand"
fill = {{ kind = "deposit", within = "sides", count = {GRAINS}, radius = [{R_MIN}, {R_MAX}] }}
"#,
        axis = 2.0 * R_MAX,
        floor_y = -2.0 * R_MIN - 0.005,
        centre = 0.5 * sides,
    )
}

/// The settled column of half-width `l0` and aspect ratio `aspect`, walls still in place.
fn column(l0: f64, aspect: f64) -> Result<App, Box<dyn std::error::Error>> {
    let scenario = Scenario::parse(&scenario(l0, aspect), Path::new("column.toml"))?;
    let mut app = scenario.build()?;
    let settle = scenario.settle.as_ref().ok_or("the scenario settles")?;
    app.settle(settle, |_| {})?;
    Ok(app)
}

/// Half the distance between the feet (m): the mean extent of the pile from the axis.
fn extent(o: &Observables) -> f64 {
    0.5 * (o.foot_right_m - o.foot_left_m)
}

/// Steps until the pile's feet and height stop moving, or `MAX_TIME`; returns the time (s)
/// and whether the pile came to rest.
fn run_to_rest(app: &mut App) -> (f64, bool) {
    let mut history: Vec<[f64; 3]> = Vec::new();
    let mut time = 0.0;
    while time < MAX_TIME {
        time += CHECK_EVERY;
        app.run_until(time);
        let o = &app.resources.observables;
        history.push([o.foot_left_m, o.foot_right_m, o.height_m]);
        if let [.., a, _, _, b] = history.as_slice()
            && (0..3).all(|k| (a[k] - b[k]).abs() < AT_REST)
        {
            return (time, true);
        }
    }
    (time, false)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = common::out_dir("column_collapse")?;
    let mut table = Table::new(&[
        "aspect_ratio",
        "aspect_measured",
        "L0_m",
        "H0_m",
        "Hf_m",
        "Lf_m",
        "runout_m",
        "runout_norm",
        "Hf_over_L0",
        "rest_time_s",
        "wall_s",
    ]);
    for aspect in ASPECTS {
        let clock = Instant::now();
        let l0 = half_width(aspect);
        let mut app = column(l0, aspect)?;
        // the column as the measure system sees it, walls still in place: the first step
        // removes them (`remove_at = 0.0`)
        let before = talus2d::systems::observables(&app.world, &app.resources);
        let (rest_time, at_rest) = run_to_rest(&mut app);
        if !at_rest {
            eprintln!("a = {aspect}: the pile still moves after {rest_time} s, measured as it is");
        }
        let after = app.resources.observables.clone();
        let (l0, lf) = (extent(&before), extent(&after));
        let (h0, hf) = (before.height_m, after.height_m);
        let wall_s = clock.elapsed().as_secs_f64();
        eprintln!(
            "a = {aspect}: runout {:.2} L0 ({wall_s:.1} s)",
            (lf - l0) / l0
        );
        table.push(vec![
            aspect,
            h0 / l0,
            l0,
            h0,
            hf,
            lf,
            lf - l0,
            (lf - l0) / l0,
            hf / l0,
            rest_time,
            wall_s,
        ]);
    }
    table.write(&out.join("table.csv"))?;
    common::plot(
        &out.join("runout_vs_aspect.png"),
        "Column collapse: runout and final height",
        "aspect ratio H0 / L0",
        "normalised length",
        vec![
            (
                "runout (Lf - L0) / L0".into(),
                common::points(&table, "aspect_ratio", "runout_norm"),
            ),
            (
                "final height Hf / L0".into(),
                common::points(&table, "aspect_ratio", "Hf_over_L0"),
            ),
        ],
    )?;
    println!("wrote {}", out.display());
    Ok(())
}
