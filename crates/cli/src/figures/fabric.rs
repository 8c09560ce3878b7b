//! `figure-fabric.png`: the rose of a snapshot's force-carrying grain–grain contacts by the
//! orientation of their normals, with their mean normal force by orientation, and the fabric
//! anisotropies, all computed by the measurement's own code and threshold
//! (`measure::rose`, `measure::fabrics`, `MeasureInput::threshold`), so that the figure states
//! what `summary.json` and `talus measure` state.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use talus_render::rose::RoseChart;
use talus_snapshot::Snapshot;

use crate::engine::{Scenario, with_engine};
use crate::store;

/// The fabric figure's file in a run folder.
pub use talus_snapshot::run_folder::FABRIC;
/// Size of the fabric figure in pixels.
pub const FABRIC_SIZE: (u32, u32) = (1400, 1000);

/// The fabric anisotropies of a snapshot as the fabric figure prints them: `summary.json`'s
/// `anisotropy`, `anisotropy_strong`, `anisotropy_weak` and `anisotropy_bridges`.
#[derive(Clone, Debug, PartialEq)]
pub struct FabricValues {
    /// The snapshot's time (s).
    pub time: f64,
    /// The force-carrying grain–grain contacts, those the rose bins.
    pub contacts: usize,
    /// The anisotropy of all of them (NaN with none).
    pub anisotropy: f64,
    /// Of the strong ones, whose normal force exceeds the mean (NaN with none).
    pub anisotropy_strong: f64,
    /// Of the weak ones (NaN with none).
    pub anisotropy_weak: f64,
    /// Of the grain–grain bridges; `None` without bridges.
    pub anisotropy_bridges: Option<f64>,
    /// The lines of the anisotropies printed on the figure ([`anisotropy_lines`]).
    pub lines: Vec<String>,
}

/// The lines the fabric figure prints the anisotropies in, a tab between the name and the
/// value (set in a column): all, strong, weak, and bridges where there are any; a NaN (no
/// such contact) as "none".
pub fn anisotropy_lines(all: f64, strong: f64, weak: f64, bridges: Option<f64>) -> Vec<String> {
    let value = |a: f64| {
        if a.is_nan() {
            "none".to_string()
        } else {
            format!("{a:.4}")
        }
    };
    // a tab before the value: the figure sets the values in a column
    let mut lines = vec![
        format!("anisotropy\t{}", value(all)),
        format!("anisotropy_strong\t{}", value(strong)),
        format!("anisotropy_weak\t{}", value(weak)),
    ];
    if let Some(b) = bridges {
        lines.push(format!("anisotropy_bridges\t{}", value(b)));
    }
    lines
}

/// Draws the fabric figure of the last snapshot of `rundir` into `rundir/figure-fabric.png`
/// and returns its path with what it printed.
pub fn fabric_of_run(rundir: &Path) -> Result<(PathBuf, FabricValues)> {
    let scenario = Scenario::of_run(rundir)?;
    let snapshots = store::list(rundir)?;
    let (_, last) = snapshots.last().context("a run folder with no snapshot")?;
    let snapshot = store::read(last)?;
    let path = rundir.join(FABRIC);
    let values = fabric(&scenario, &snapshot, &path)
        .with_context(|| format!("cannot draw {}", path.display()))?;
    Ok((path, values))
}

/// What the figure draws, free of the dimension.
struct Drawn {
    values: FabricValues,
    /// Sectors and their radius: the bins' densities.
    sectors: Vec<([f64; 2], f64)>,
    /// The bins' mean normal force over the mean, at their centres.
    line: Vec<(f64, f64)>,
    /// The fabric's principal direction, where drawn.
    directions: Vec<f64>,
    /// Its orientation (deg), as the rose measures orientations.
    principal_deg: Option<f64>,
    /// The force threshold (N), the mean normal force (N), the strong contacts, the bins'
    /// width (deg) and the bridges.
    threshold: f64,
    mean_force: f64,
    strong: usize,
    bin_deg: f64,
    bridges: usize,
}

/// Draws the fabric figure of `snapshot`, a state of a run of `scenario`, into `path`, and
/// returns what it printed.
pub fn fabric(scenario: &Scenario, snapshot: &Snapshot, path: &Path) -> Result<FabricValues> {
    if snapshot.dim != scenario.dim() {
        bail!(
            "a {}D snapshot for a {}D scenario",
            snapshot.dim,
            scenario.dim()
        );
    }
    let drawn = with_engine!(scenario, |engine, s| {
        use engine::measure;
        let params = s.params()?;
        let input = measure::MeasureInput::new(snapshot, params.gravity.length());
        // the measurement's own threshold, selection and fabric tensor: `observe` calls these
        let fabrics = measure::fabrics(&input.contacts, &input.bridges, input.threshold);
        let rose = measure::rose(&input.contacts, input.threshold, measure::ROSE_BINS);
        let anisotropy = measure::anisotropy_or_nan;
        let bridges = fabrics.bridges.as_ref().map(|f| f.anisotropy);
        let (mut sectors, mut line) = (Vec::new(), Vec::new());
        if let Some(rose) = &rose {
            for bin in &rose.bins {
                sectors.extend(bin.sectors().into_iter().map(|s| (s, bin.density)));
                let force = bin.mean_force / rose.mean_force;
                line.extend(
                    measure::drawn_at(bin.centre())
                        .into_iter()
                        .map(|a| (a, force)),
                );
            }
        }
        let principal = fabrics
            .all
            .as_ref()
            .map(|f| measure::orientation(f.principal));
        let a = anisotropy(&fabrics.all);
        let (strong, weak) = (anisotropy(&fabrics.strong), anisotropy(&fabrics.weak));
        Drawn {
            values: FabricValues {
                time: snapshot.time,
                contacts: rose.as_ref().map_or(0, |r| r.count),
                anisotropy: a,
                anisotropy_strong: strong,
                anisotropy_weak: weak,
                anisotropy_bridges: bridges,
                lines: anisotropy_lines(a, strong, weak, bridges),
            },
            sectors,
            line,
            directions: principal.map_or(Vec::new(), measure::drawn_at),
            principal_deg: principal.map(f64::to_degrees),
            threshold: input.threshold,
            mean_force: rose.as_ref().map_or(f64::NAN, |r| r.mean_force),
            strong: fabrics.strong.map_or(0, |f| f.count),
            bin_deg: (measure::ORIENTATIONS.end - measure::ORIENTATIONS.start).to_degrees()
                / measure::ROSE_BINS as f64,
            bridges: input.bridges.len(),
        }
    });
    let image = draw(&drawn, snapshot.dim)?;
    store::save_png(&image, path)?;
    Ok(drawn.values)
}

/// The figure of `drawn`, for a run of `dim` dimensions.
fn draw(drawn: &Drawn, dim: usize) -> Result<talus_render::RgbaImage> {
    let v = &drawn.values;
    let three = dim == 3;
    let title = if v.contacts == 0 {
        format!(
            "Fabric at t = {:.2} s: no force-carrying grain–grain contact",
            v.time
        )
    } else {
        format!(
            "Fabric at t = {:.2} s: the {} force-carrying grain–grain contacts",
            v.time, v.contacts
        )
    };
    // 2D: the upper half labelled (an orientation and its opposite are one); 3D: the angle
    // from the vertical, labelled in the upper quadrants
    let rim: Vec<(f64, String)> = (0..12)
        .map(|k| {
            let angle = 30.0 * k as f64;
            let shown = if three { (90.0 - angle).abs() } else { angle };
            let label = if angle <= 180.0 {
                format!("{shown:.0}°")
            } else {
                String::new()
            };
            (angle.to_radians(), label)
        })
        .collect();
    let mean = if drawn.mean_force.is_finite() {
        format!(", {:.3e} N", drawn.mean_force)
    } else {
        String::new()
    };
    let line_name = format!("mean normal force per bin,\nover the mean{mean}");
    let legend = [
        "contacts per bin, over the share\nof an isotropic set",
        line_name.as_str(),
        "principal direction of the fabric",
        "radius 1: isotropic; the mean force",
    ];
    let fabric_formula = if three {
        "5/2 (F1 − F3)"
    } else {
        "2 (F1 − F2)"
    };
    let mut notes = vec![format!(
        "Fabric anisotropy a = {fabric_formula}, F = <n ⊗ n>:"
    )];
    notes.extend(v.lines.iter().cloned());
    notes.push(String::new());
    notes.push(format!(
        "{} contacts, {} strong (force above the mean)",
        v.contacts, drawn.strong
    ));
    if v.anisotropy_bridges.is_some() {
        notes.push(format!("{} grain–grain bridges", drawn.bridges));
    }
    if let Some(p) = drawn.principal_deg {
        notes.push(if three {
            format!("principal direction {p:.1}° from the vertical")
        } else {
            format!("principal direction {p:.1}° from +x")
        });
    }
    let bin = drawn.bin_deg;
    let caption = if three {
        vec![
            format!(
                "Contacts whose normal force exceeds the measurements' threshold, {:.2e} N, \
                 binned by the angle of their normal from the vertical, acos |n_z|,",
                drawn.threshold
            ),
            format!(
                "in {bin:.0}° bins drawn in the four quadrants; a bin's radius is its fraction \
                 of the contacts over its share of the sphere's solid angle,"
            ),
            "cos θ1 − cos θ2, so that an isotropic set draws the circle of radius 1. \
             The anisotropies are summary.json's, from the same code and threshold."
                .to_string(),
        ]
    } else {
        vec![
            format!(
                "Contacts whose normal force exceeds the measurements' threshold, {:.2e} N, \
                 binned by the angle of their normal from +x (counterclockwise),",
                drawn.threshold
            ),
            format!(
                "in {bin:.0}° bins, each drawn with its opposite; a bin's radius is its fraction \
                 of the contacts over its share of 180°,"
            ),
            "so that an isotropic set draws the circle of radius 1. \
             The anisotropies are summary.json's, from the same code and threshold."
                .to_string(),
        ]
    };
    let chart = RoseChart {
        title: &title,
        sectors: &drawn.sectors,
        line: &drawn.line,
        directions: &drawn.directions,
        legend,
        rim: &rim,
        notes: &notes,
        caption: &caption,
    };
    Ok(talus_render::rose::rose(&chart, FABRIC_SIZE)?)
}
