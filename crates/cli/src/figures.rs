//! The figures of a run folder: `figure-evolution.png` (panels at chosen times),
//! `figure-final.png` (the final pile with its flank lines and angles), `figure-fabric.png`
//! (the rose of the contacts' orientations, [`fabric`]) and `plots/*.png` (the columns of
//! `series.csv` against time).

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use talus_render::Renderer;
use talus_render::plot::{Chart, PlotAxis};
use talus_snapshot::Snapshot;

use crate::engine::{Scenario, with_engine};
use crate::frames::{self, FrameStyle, Framing, Slope};
use crate::store::{self, Stored};

mod fabric;
pub use fabric::{FABRIC, FABRIC_SIZE, FabricValues, anisotropy_lines, fabric, fabric_of_run};

/// The evolution figure's file in a run folder.
pub use talus_snapshot::run_folder::EVOLUTION;
/// The final figure's file in a run folder.
pub use talus_snapshot::run_folder::FINAL;
/// The times (s) of the evolution figure's panels unless told otherwise: those of the paper.
pub const DEFAULT_TIMES: [f64; 5] = [0.0, 0.5, 0.75, 2.0, 4.0];
/// [`DEFAULT_TIMES`] as `--times` takes them (and its help shows them).
pub const DEFAULT_TIMES_ARG: &str = "0,0.5,0.75,2,4";
/// The folder of the plots in a run folder.
pub use talus_snapshot::run_folder::PLOTS;
/// Size of the plots in pixels.
pub const PLOT_SIZE: (u32, u32) = (960, 600);

/// The entries of `stored` (sorted by time) nearest each of `times`, skipping the times past
/// the last one.
pub fn nearest(stored: &[Stored], times: &[f64]) -> Vec<usize> {
    let Some(end) = stored.last().map(|s| s.time) else {
        return Vec::new();
    };
    let distance = |k: usize, t: f64| (stored[k].time - t).abs();
    times
        .iter()
        .filter(|&&t| reached(end, t))
        .filter_map(|&t| {
            (0..stored.len()).min_by(|&a, &b| distance(a, t).total_cmp(&distance(b, t)))
        })
        .collect()
}

/// Whether a run that ends at `end` (s) reached the time `t`.
fn reached(end: f64, t: f64) -> bool {
    t <= end + 1e-9 * end.max(1.0)
}

/// Writes the evolution figure of `stored` at `times` to `path`: one labelled panel per time,
/// `(a) t = 0.00 s`, each rendered from the nearest snapshot (the label gives its own time);
/// a 2D run's panels are wide strips cropped to the grains ([`Framing::strip`]), stacked as
/// in the paper's figure 3. A time past the run's end has no panel: the figure's caption and
/// stderr say so. Returns the number of panels; with none no figure is written.
pub fn evolution(
    renderer: &mut Renderer,
    framing: &Framing,
    style: &FrameStyle,
    stored: &[Stored],
    times: &[f64],
    path: &Path,
) -> Result<usize> {
    let chosen = nearest(stored, times);
    let end = stored.last().map_or(0.0, |s| s.time);
    let skipped: Vec<String> = times
        .iter()
        .filter(|&&t| !reached(end, t))
        .map(|t| format!("{t} s"))
        .collect();
    let caption = (!skipped.is_empty()).then(|| {
        format!(
            "no panel at {}: the run ends at {end:.2} s",
            skipped.join(", ")
        )
    });
    if let Some(caption) = &caption {
        eprintln!("note: {}: {caption}", path.display());
    }
    if chosen.is_empty() {
        return Ok(0);
    }
    let snapshots = chosen
        .iter()
        .map(|&k| store::read(&stored[k].path))
        .collect::<Result<Vec<_>>>()?;
    let (framing, style) = match framing.strip(&snapshots, style.size, frames::PANEL_ROOM) {
        Some((strip, size)) => (strip, FrameStyle { size, ..*style }),
        None => (framing.clone(), *style),
    };
    let panels = (b'a'..=b'z')
        .zip(&snapshots)
        .map(|(letter, snapshot)| {
            let mut frame = frames::frame(snapshot, &framing, &style);
            frame.labels.clear(); // the panel's label carries the time
            let image = renderer.render(&frame)?;
            Ok((
                format!("({}) t = {:.2} s", letter as char, snapshot.time),
                image,
            ))
        })
        .collect::<Result<Vec<_>>>()?;
    let columns = talus_render::figure::evolution_columns(style.size, panels.len());
    let figure = talus_render::figure::evolution(&panels, columns, caption.as_deref());
    store::save_png(&figure, path)?;
    Ok(panels.len())
}

/// Writes the final pile, `last`, to `path` with its flank lines drawn and its left and
/// right angles of repose written on it, measured as the run of `scenario` measures them.
pub fn final_pile(
    renderer: &mut Renderer,
    framing: &Framing,
    style: &FrameStyle,
    scenario: &Scenario,
    last: &Snapshot,
    path: &Path,
) -> Result<()> {
    let (framing, style) = match framing.final_strip(last, style.size) {
        Some((strip, size)) => (strip, FrameStyle { size, ..*style }),
        None => (framing.clone(), *style),
    };
    let mut frame = frames::frame(last, &framing, &style);
    let (left, right) = flank_slopes(last, scenario)?;
    frames::draw_slopes(&mut frame, &framing, left, right);
    store::save_png(&renderer.render(&frame)?, path)?;
    Ok(())
}

/// The left and right flanks of the pile in `snapshot`, measured exactly as the run of
/// `scenario` measured them (`angle_left_flank_deg`, `angle_right_flank_deg`).
pub fn flank_slopes(
    snapshot: &Snapshot,
    scenario: &Scenario,
) -> Result<(Option<Slope>, Option<Slope>)> {
    if snapshot.dim != scenario.dim() {
        bail!(
            "a {}D snapshot for a {}D scenario",
            snapshot.dim,
            scenario.dim()
        );
    }
    with_engine!(scenario, |engine, s| {
        use engine::math::to_xyz;
        use engine::measure;
        let params = s.params()?;
        let input = engine::measure::MeasureInput::new(snapshot, params.gravity.length());
        let flanks = measure::flanks(
            &input.positions,
            &input.radii,
            input.d_max,
            params.measure.sectors,
        );
        let slope = |flank: Option<measure::Flank>| {
            flank.map(|f| {
                let up = engine::math::UP;
                let end = f.line[1];
                let outward = (end - up * engine::math::height(end)).normalize_or_zero();
                Slope {
                    line: f.line.map(to_xyz),
                    angle_deg: f.fit_deg,
                    se_deg: f.fit_se_deg,
                    foot: to_xyz(outward * f.foot + up * f.base),
                    top: to_xyz(up * (f.base + f.height)),
                    window: [0.2, 0.8].map(|k| f.base + k * f.height),
                }
            })
        };
        Ok((slope(flanks.left), slope(flanks.right)))
    })
}

/// Plots the columns of the time series `series` (a CSV file with a header, time first)
/// against time, one PNG per quantity in `dir`, and `overview.png`, a first look at the run
/// ([`OVERVIEW`]); columns whose names differ only by a `left` or `right` word share a plot
/// (`angle_left_fit_deg` and `angle_right_fit_deg` make `angle_fit_deg.png`). A name's last
/// word, when a unit (`s`, `m`, `j`, `n`, `deg`, `kg`, `pa`), labels the axis; lengths are
/// drawn in mm, and the overlap in smallest radii `r_min` where given. A quantity that is
/// NaN or 0 throughout (the sectors of a 2D pile, the bridges of a dry one) is not plotted.
/// Returns the plots written.
pub fn plots(series: &Path, dir: &Path, r_min: Option<f64>) -> Result<Vec<PathBuf>> {
    let cannot = || format!("cannot read {}", series.display());
    // flexible: the last row of a killed run may be torn
    let mut reader = csv::ReaderBuilder::new()
        .flexible(true)
        .from_path(series)
        .with_context(cannot)?;
    let header: Vec<String> = reader
        .headers()
        .with_context(cannot)?
        .iter()
        .map(|h| h.trim().to_string())
        .collect();
    let rows: Vec<Vec<f64>> = reader
        .records()
        .map(|row| {
            let row = row.with_context(cannot)?;
            Ok(row
                .iter()
                .map(|v| v.trim().parse().unwrap_or(f64::NAN))
                .collect())
        })
        .collect::<Result<_>>()?;
    let time = header.iter().position(|h| h == "time_s").unwrap_or(0);
    let mut groups: Vec<(String, Vec<(String, usize)>)> = Vec::new();
    for (column, name) in header.iter().enumerate().filter(|&(c, _)| c != time) {
        let (key, series_name) = group_of(name);
        match groups.iter_mut().find(|(k, _)| *k == key) {
            Some((_, members)) => members.push((series_name, column)),
            None => groups.push((key, vec![(series_name, column)])),
        }
    }
    let plots: Vec<Plot> = groups
        .into_iter()
        .map(|(key, members)| Plot::of(key, &members, &rows, time, r_min))
        .filter(Plot::says_something)
        .collect();
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let mut written = Vec::new();
    for plot in &plots {
        let path = dir.join(format!("{}.png", plot.key));
        store::save_png(
            &talus_render::plot::panels(&[plot.chart()], 1, PLOT_SIZE)?,
            &path,
        )?;
        written.push(path);
    }
    let overview: Vec<Chart> = OVERVIEW
        .iter()
        .filter_map(|key| plots.iter().find(|p| p.key == *key))
        .map(Plot::chart)
        .collect();
    if !overview.is_empty() {
        let path = dir.join("overview.png");
        store::save_png(
            &talus_render::plot::panels(&overview, 3, OVERVIEW_SIZE)?,
            &path,
        )?;
        written.push(path);
    }
    Ok(written)
}

/// Removes the plots (`*.png`) in `dir`, where there are any.
pub fn clear_plots(dir: &Path) -> Result<()> {
    let entries = match std::fs::read_dir(dir) {
        Ok(entries) => entries,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(()),
        Err(e) => return Err(e).with_context(|| format!("cannot list {}", dir.display())),
    };
    for entry in entries {
        let path = entry
            .with_context(|| format!("cannot list {}", dir.display()))?
            .path();
        if path.extension().is_some_and(|e| e == "png") {
            store::remove(&path)?;
        }
    }
    Ok(())
}

/// The plots of `overview.png`, where the run has them: the angles, the height, the kinetic
/// energy, the coordination, the solver's sweeps a step and the largest overlap.
pub const OVERVIEW: [&str; 6] = [
    "angle_flank_deg",
    "height_m",
    "kinetic_energy_j",
    "coordination",
    "iterations",
    "max_overlap_m",
];

/// Size of `overview.png` in pixels.
const OVERVIEW_SIZE: (u32, u32) = (2400, 1200);

/// The series plotted on a log axis: energies and residuals span decades, of which a linear
/// axis shows only the first drop.
const LOG_SCALED: [&str; 2] = ["kinetic_energy_j", "residual"];

/// A plot of one quantity against time.
struct Plot {
    /// The name of its file, its columns' names without a `left` or `right` word.
    key: String,
    title: String,
    y_label: String,
    series: Vec<(String, Vec<(f64, f64)>)>,
}

impl Plot {
    /// The plot `key` of the columns `members` (a series name and a column of `rows` each),
    /// against the time column `time`, in the units it is drawn in.
    fn of(
        key: String,
        members: &[(String, usize)],
        rows: &[Vec<f64>],
        time: usize,
        r_min: Option<f64>,
    ) -> Plot {
        let (mut title, mut y_label) = describe(&key);
        let scale = match (key.as_str(), r_min) {
            ("max_overlap_m", Some(r_min)) => {
                y_label = "largest overlap (smallest radii)".into();
                1.0 / r_min
            }
            _ if key.ends_with("_m") => {
                y_label = y_label.replace("(m)", "(mm)");
                1e3
            }
            _ => 1.0,
        };
        if key == "iterations" {
            title = "Solver sweeps a step".into();
            y_label = "sweeps".into();
        }
        let at = |row: &Vec<f64>, c: usize| row.get(c).copied().unwrap_or(f64::NAN);
        let mut series: Vec<(String, Vec<(f64, f64)>)> = members
            .iter()
            .map(|(name, column)| {
                let points = rows.iter().map(|r| (at(r, time), scale * at(r, *column)));
                (name.clone(), points.collect())
            })
            .collect();
        if let [(name, _)] = &mut series[..] {
            name.clone_from(&title); // a lone series is named by the plot's title
        }
        Plot {
            key,
            title,
            y_label,
            series,
        }
    }

    /// Whether some value is a number other than 0.
    fn says_something(&self) -> bool {
        let values = self.series.iter().flat_map(|(_, p)| p.iter().map(|p| p.1));
        values.into_iter().any(|v| v.is_finite() && v != 0.0)
    }

    fn chart(&self) -> Chart<'_> {
        let y = if LOG_SCALED.contains(&self.key.as_str()) {
            PlotAxis::log(&self.y_label)
        } else {
            PlotAxis::linear(&self.y_label)
        };
        Chart {
            title: &self.title,
            x: PlotAxis::linear("t (s)"),
            y,
            series: &self.series,
            errors: &[],
        }
    }
}

/// The plot a column goes to and its name there: its name without a `left`/`right` word, and
/// that word (or the whole name when it has none).
fn group_of(name: &str) -> (String, String) {
    let words: Vec<&str> = name.split('_').collect();
    match words.iter().position(|&w| w == "left" || w == "right") {
        Some(side) if words.len() > 1 => {
            let rest: Vec<&str> = (0..words.len())
                .filter(|&k| k != side)
                .map(|k| words[k])
                .collect();
            (rest.join("_"), words[side].to_string())
        }
        _ => (name.to_string(), name.to_string()),
    }
}

/// A plot's title and y-axis label from its key: `kinetic_energy_j` gives "Kinetic energy" and
/// "kinetic energy (J)".
fn describe(key: &str) -> (String, String) {
    const UNITS: [(&str, &str); 7] = [
        ("s", "s"),
        ("m", "m"),
        ("j", "J"),
        ("n", "N"),
        ("deg", "deg"),
        ("kg", "kg"),
        ("pa", "Pa"),
    ];
    let split = key.rsplit_once('_').and_then(|(stem, last)| {
        let unit = UNITS.iter().find(|(suffix, _)| *suffix == last)?.1;
        Some((stem, unit))
    });
    let (stem, unit) = match split {
        Some((stem, unit)) => (stem, Some(unit)),
        None => (key, None),
    };
    let words = stem.replace('_', " ");
    // "angle fit" is the fitted angle: its title names the method first
    let mut title = match words.strip_prefix("angle ") {
        Some(method) => format!("{method} angle"),
        None => words.clone(),
    };
    if let Some(first) = title.get(..1) {
        title = first.to_uppercase() + &title[1..];
    }
    let y_label = unit.map_or(words.clone(), |u| format!("{words} ({u})"));
    (title, y_label)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn left_and_right_columns_share_a_plot() {
        assert_eq!(
            group_of("angle_left_fit_deg"),
            ("angle_fit_deg".into(), "left".into())
        );
        assert_eq!(group_of("foot_right_m"), ("foot_m".into(), "right".into()));
        assert_eq!(
            group_of("kinetic_energy_j"),
            ("kinetic_energy_j".into(), "kinetic_energy_j".into())
        );
    }

    #[test]
    fn units_label_the_axis() {
        assert_eq!(
            describe("kinetic_energy_j"),
            ("Kinetic energy".into(), "kinetic energy (J)".into())
        );
        assert_eq!(describe("contacts"), ("Contacts".into(), "contacts".into()));
        assert_eq!(
            describe("angle_fit_deg"),
            ("Fit angle".into(), "angle fit (deg)".into())
        );
    }

    #[test]
    fn panels_take_the_nearest_snapshot_and_skip_times_past_the_end() {
        let stored: Vec<Stored> = (0..5)
            .map(|k| Stored {
                index: k,
                path: PathBuf::new(),
                time: 0.1 * f64::from(k),
            })
            .collect();
        assert_eq!(nearest(&stored, &[0.0, 0.14, 0.26, 0.4, 0.5]), [0, 1, 3, 4]);
        assert!(nearest(&[], &[0.0]).is_empty());
    }
}
