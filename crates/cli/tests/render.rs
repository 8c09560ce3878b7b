//! `talus run` writes snapshots, frames, figures and plots; `talus render` draws them again from
//! the snapshots; without a renderer the run still writes its data. Tiny scenarios, small frames.

mod common;

use std::path::{Path, PathBuf};

use common::{HEAP_2D, PILE_2D, PILE_3D, setup};
use talus_cli::figures;
use talus_cli::frames::{ColorMode, FrameStyle, View};
use talus_cli::store::Cadence;
use talus_cli::{
    Outputs, RenderOptions, RunOptions, Start, render_run, run_scenario, run_scenario_with,
};
use talus_render::RenderError;
use talus_render::figure::evolution_size;

fn options(color: ColorMode, size: (u32, u32), view: View, times: &[f64]) -> RenderOptions {
    RenderOptions {
        style: FrameStyle {
            color,
            size,
            view,
            force_scale: None,
        },
        times: times.to_vec(),
    }
}

/// Runs `scenario` into `out`, keeping the snapshots of every `cadence`th output interval.
fn run_every(scenario: &Path, out: &Path, render: &RenderOptions, cadence: u64) -> Outputs {
    let text = std::fs::read_to_string(scenario).unwrap();
    let options = RunOptions {
        render: render.clone(),
        snapshots: Cadence::Every(cadence),
    };
    run_scenario(scenario, &text, out, &options, Start::New).expect("the run")
}

/// Runs `scenario` into `out`, keeping every snapshot.
fn run(scenario: &Path, out: &Path, render: &RenderOptions) -> Outputs {
    run_every(scenario, out, render, 1)
}

/// The numbered files `prefix_NNNNN.ext` in `dir`, sorted.
fn numbered(dir: &Path, prefix: &str, ext: &str) -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .filter(|p| {
            let name = p.file_name().unwrap().to_str().unwrap();
            name.starts_with(prefix) && name.ends_with(ext)
        })
        .collect();
    files.sort();
    files
}

fn dimensions(path: &Path) -> (u32, u32) {
    image::image_dimensions(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// Asserts that `dir/frames` holds the frames of the output intervals `intervals`, of `size`.
fn assert_frames(dir: &Path, intervals: impl IntoIterator<Item = u32>, size: (u32, u32)) {
    let frames = numbered(&dir.join("frames"), "frame_", ".png");
    let expected: Vec<PathBuf> = intervals
        .into_iter()
        .map(|k| dir.join(format!("frames/frame_{k:05}.png")))
        .collect();
    assert_eq!(frames, expected);
    for frame in &frames {
        assert_eq!(dimensions(frame), size, "{}", frame.display());
    }
}

/// The times (s) of the snapshots of `dir`, in order.
fn snapshot_times(dir: &Path) -> Vec<f64> {
    let stored = numbered(&dir.join("snapshots"), "snapshot_", ".bin");
    stored
        .iter()
        .map(|path| talus_cli::store::read(path).unwrap().time)
        .collect()
}

/// The fraction of `path`'s pixels that are not the white background.
fn inked(path: &Path) -> f64 {
    let img = image::open(path).unwrap().into_rgb8();
    let ink = img.pixels().filter(|p| p.0 != [255, 255, 255]).count();
    ink as f64 / f64::from(img.width() * img.height())
}

#[test]
fn run_writes_frames_figures_and_plots_and_render_draws_them_again() {
    let (out, scenario) = setup("cli-2d", PILE_2D);
    let size = (160, 96);
    // output intervals of 0.01 s to 0.05 s; 0.025 s is none's end
    let times = [0.0, 0.01, 0.02, 0.025, 0.04];
    let outputs = run_every(
        &scenario,
        &out,
        &options(ColorMode::Layer, size, View::Cut, &times),
        2,
    );
    // a frame at every interval; the snapshots of every second interval, of the figure's
    // times (0.025 s taken at its own step) and of the end
    assert_eq!(outputs.frames, 6);
    assert_frames(&out, 0..6, size);
    let stored = snapshot_times(&out);
    let kept = [0.0, 0.01, 0.02, 0.025, 0.04, 0.05];
    assert_eq!(stored.len(), kept.len(), "{stored:?}");
    for (t, expected) in stored.iter().zip(kept) {
        assert!((t - expected).abs() < 1e-12, "{stored:?}");
    }
    let frame = out.join("frames/frame_00000.png");
    assert!(inked(&frame) > 0.01, "grains and walls are drawn");
    for file in ["series.csv", "summary.json"] {
        assert!(out.join(file).is_file(), "{file}");
    }

    let evolution = out.join("figure-evolution.png");
    assert_eq!(outputs.panels, 5);
    // a pile higher than wide keeps the frames' framing
    assert_eq!(dimensions(&evolution), evolution_size(size, 5, 3));
    assert_eq!(dimensions(&out.join("figure-final.png")), size);
    assert_eq!(
        outputs.figures,
        [
            evolution.clone(),
            out.join("figure-final.png"),
            out.join(figures::FABRIC)
        ]
    );
    // A plot for each series.csv column but time that is not NaN or 0 throughout; left and
    // right columns share theirs.
    let series = std::fs::read_to_string(out.join("series.csv")).unwrap();
    let columns: Vec<&str> = series.lines().next().unwrap().split(',').collect();
    let rows: Vec<Vec<f64>> = series
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    let plot_of = |column: &str| {
        let words: Vec<&str> = column
            .split('_')
            .filter(|w| !["left", "right"].contains(w))
            .collect();
        out.join("plots").join(format!("{}.png", words.join("_")))
    };
    for (c, column) in columns.iter().enumerate().skip(1) {
        if rows.iter().any(|r| r[c].is_finite() && r[c] != 0.0) {
            let plot = plot_of(column);
            assert!(outputs.plots.contains(&plot), "no {}", plot.display());
        }
    }
    // a dry 2D pile has no bridges and no sectors
    for column in ["bridges", "angle_sectors_mean_deg"] {
        assert!(
            !outputs.plots.contains(&plot_of(column)),
            "{column} plotted"
        );
        assert!(!plot_of(column).exists(), "{column} plotted");
    }
    let overview = out.join("plots/overview.png");
    assert!(outputs.plots.contains(&overview));
    assert!(outputs.plots.len() <= columns.len());
    let energy = out.join("plots/kinetic_energy_j.png");
    assert!(outputs.plots.contains(&energy));
    assert_eq!(dimensions(&energy), figures::PLOT_SIZE);
    // The movie comes with ffmpeg, and only then.
    let ffmpeg = std::process::Command::new("ffmpeg")
        .arg("-version")
        .output()
        .is_ok();
    assert_eq!(outputs.movie, ffmpeg.then(|| out.join("movie.mp4")));
    assert_eq!(out.join("movie.mp4").is_file(), ffmpeg);

    // Re-rendered from the snapshots at another size and in another mode; the time past the
    // end is skipped.
    let size = (200, 120);
    let again = render_run(
        &out,
        &options(
            ColorMode::Force,
            size,
            View::Perspective,
            &[0.0, 0.02, 10.0],
        ),
    )
    .expect("render");
    // the frames of the intervals whose snapshot was kept, numbered by the interval
    assert_eq!(again.frames, 5);
    assert_frames(&out, [0, 1, 2, 4, 5], size);
    assert_eq!(again.panels, 2);
    // the skipped time is said in a caption band below the panels
    let (w, h) = evolution_size(size, 2, 3);
    let band = talus_render::figure::label_height(size.1) + talus_render::figure::GAP;
    assert_eq!(dimensions(&evolution), (w, h + band));
    assert_eq!(dimensions(&out.join("figure-final.png")), size);
}

#[test]
fn every_colour_mode_and_view_draws_a_3d_run() {
    let (out, scenario) = setup("cli-3d", PILE_3D);
    let size = (120, 90);
    let outputs = run(
        &scenario,
        &out,
        &options(ColorMode::Layer, size, View::Perspective, &[0.0, 0.01]),
    );
    assert_eq!((outputs.frames, outputs.panels), (3, 2));
    assert_frames(&out, 0..3, size);
    assert!(inked(&out.join("frames/frame_00002.png")) > 0.01);
    for color in [
        ColorMode::Speed,
        ColorMode::Force,
        ColorMode::Bridges,
        ColorMode::Coordination,
    ] {
        for view in [View::Perspective, View::Cut, View::Side, View::Top] {
            let again = render_run(&out, &options(color, size, view, &[0.02]))
                .unwrap_or_else(|e| panic!("{color:?} {view:?}: {e:#}"));
            assert_eq!((again.frames, again.panels), (3, 1), "{color:?} {view:?}");
            let final_frame = out.join("frames/frame_00002.png");
            assert!(inked(&final_frame) > 0.01, "{color:?} {view:?}");
        }
    }
}

#[test]
fn without_a_renderer_the_run_writes_its_data_and_no_images() {
    let (out, scenario) = setup("cli-no-renderer", PILE_2D);
    // An earlier run's images, which must not outlive it.
    let small = options(ColorMode::Layer, (64, 48), View::Perspective, &[0.0]);
    assert_eq!(run(&scenario, &out, &small).figures.len(), 3);
    let text = std::fs::read_to_string(&scenario).unwrap();
    let none = Err(RenderError::NoAdapter("none in this test".into()));
    let outputs = run_scenario_with(
        &scenario,
        &text,
        &out,
        &RunOptions::default(),
        none,
        Start::Replace,
    )
    .unwrap();
    assert_eq!((outputs.frames, outputs.panels), (0, 0));
    assert!(outputs.figures.is_empty() && outputs.movie.is_none());
    assert!(!outputs.plots.is_empty());
    // the default keeps every fifth interval's and the end's; the figure's times are past it
    assert_eq!(snapshot_times(&out), [0.0, 0.05]);
    assert!(numbered(&out.join("frames"), "frame_", ".png").is_empty());
    for name in [
        figures::EVOLUTION,
        figures::FINAL,
        figures::FABRIC,
        "movie.mp4",
    ] {
        assert!(!out.join(name).exists(), "{name}");
    }
    for file in ["series.csv", "summary.json"] {
        assert!(out.join(file).is_file(), "{file}");
    }
}

#[test]
fn render_names_a_missing_or_empty_run_folder() {
    let (out, _) = setup("cli-empty", PILE_2D);
    let missing = render_run(&out, &RenderOptions::default()).unwrap_err();
    assert!(
        format!("{missing:#}").contains("no such run folder"),
        "{missing:#}"
    );
    std::fs::create_dir_all(&out).unwrap();
    let empty = render_run(&out, &RenderOptions::default()).unwrap_err();
    assert!(format!("{empty:#}").contains("no snapshots"), "{empty:#}");
}

#[test]
fn a_bad_scenario_is_refused_before_the_run_folder_is_touched() {
    // one the parser refuses, one only building the simulation finds
    let lattice = "max = [0.0012, 0.003]";
    for (bad, key) in [
        (PILE_2D.replace("dim = 2", "dim = 4"), "dim"),
        (
            PILE_2D.replace(lattice, "max = [0.0012, 0.0003]"),
            "grains[0].fill.max",
        ),
    ] {
        let (out, scenario) = setup("cli-bad", &bad);
        let text = std::fs::read_to_string(&scenario).unwrap();
        let error =
            run_scenario(&scenario, &text, &out, &RunOptions::default(), Start::New).unwrap_err();
        assert!(format!("{error:#}").contains(key), "{error:#}");
        assert!(!out.exists());
    }
}

#[test]
fn the_final_figure_shows_the_angles_the_run_measured() {
    let (out, scenario) = setup("cli-heap", HEAP_2D);
    let size = (320, 240);
    let small = options(ColorMode::Layer, size, View::Perspective, &[0.0]);
    run(&scenario, &out, &small);
    // a heap wider than high: the figure is a strip cropped to it, as wide as a frame
    let (width, height) = dimensions(&out.join(figures::FINAL));
    assert_eq!(width, size.0);
    assert!(height < size.1, "{height}");
    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("summary.json")).unwrap()).unwrap();
    let snapshots = talus_cli::store::list(&out).unwrap();
    let last = talus_cli::store::read(&snapshots.last().unwrap().1).unwrap();
    let scenario = talus_cli::engine::Scenario::of_run(&out).unwrap();
    let (left, right) = figures::flank_slopes(&last, &scenario).unwrap();
    let mut compared = 0;
    for (slope, key) in [
        (left, "angle_left_flank_deg"),
        (right, "angle_right_flank_deg"),
    ] {
        let measured = summary["final"][key].as_f64();
        let drawn = slope.map(|s| s.angle_deg);
        match (drawn, measured) {
            (Some(d), Some(m)) => assert!((d - m).abs() < 1e-9, "{key}: {d} drawn, {m} measured"),
            _ => assert_eq!(drawn, measured, "{key}"),
        }
        compared += usize::from(measured.is_some());
    }
    assert!(compared > 0, "the heap has no flank to compare");
}
