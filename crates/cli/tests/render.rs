//! `talus run` writes snapshots, frames, figures and plots; `talus render` draws them again from
//! the snapshots; without a renderer the run still writes its data. Tiny scenarios, small frames.

mod common;

use std::path::{Path, PathBuf};

use common::{HEAP_2D, PILE_2D, PILE_3D, setup};
use talus_cli::figures;
use talus_cli::frames::{ColorMode, FrameStyle, View};
use talus_cli::{Outputs, RenderOptions, Start, render_run, run_scenario, run_scenario_with};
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

fn run(scenario: &Path, out: &Path, options: &RenderOptions) -> Outputs {
    let text = std::fs::read_to_string(scenario).unwrap();
    run_scenario(scenario, &text, out, options, Start::New).expect("the run")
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

/// Asserts that `dir/frames` holds `count` frames of `size`, numbered as the snapshots.
fn assert_frames(dir: &Path, count: usize, size: (u32, u32)) {
    let frames = numbered(&dir.join("frames"), "frame_", ".png");
    let snapshots = numbered(&dir.join("snapshots"), "snapshot_", ".bin");
    assert_eq!(frames.len(), count, "frames");
    assert_eq!(snapshots.len(), count, "snapshots");
    for (k, frame) in frames.iter().enumerate() {
        assert!(frame.ends_with(format!("frame_{k:05}.png")), "{frame:?}");
        assert_eq!(dimensions(frame), size, "{}", frame.display());
    }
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
    let times = [0.0, 0.01, 0.02, 0.03, 0.04];
    let outputs = run(
        &scenario,
        &out,
        &options(ColorMode::Layer, size, View::Cut, &times),
    );
    assert_eq!(outputs.frames, 6);
    assert_frames(&out, 6, size);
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
        [evolution.clone(), out.join("figure-final.png")]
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
    assert_eq!(again.frames, 6);
    assert_frames(&out, 6, size);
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
    assert_frames(&out, 3, size);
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
    assert_eq!(run(&scenario, &out, &small).figures.len(), 2);
    let text = std::fs::read_to_string(&scenario).unwrap();
    let none = Err(RenderError::NoAdapter("none in this test".into()));
    let outputs = run_scenario_with(
        &scenario,
        &text,
        &out,
        &RenderOptions::default(),
        none,
        Start::Replace,
    )
    .unwrap();
    assert_eq!((outputs.frames, outputs.panels), (0, 0));
    assert!(outputs.figures.is_empty() && outputs.movie.is_none());
    assert!(!outputs.plots.is_empty());
    assert_eq!(
        numbered(&out.join("snapshots"), "snapshot_", ".bin").len(),
        6
    );
    assert!(numbered(&out.join("frames"), "frame_", ".png").is_empty());
    for name in [figures::EVOLUTION, figures::FINAL, "movie.mp4"] {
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
        let error = run_scenario(
            &scenario,
            &text,
            &out,
            &RenderOptions::default(),
            Start::New,
        )
        .unwrap_err();
        assert!(format!("{error:#}").contains(key), "{error:#}");
        assert!(!out.exists());
    }
}

#[test]
fn the_final_figure_shows_the_angles_the_run_measured() {
    let (out, scenario) = setup("cli-heap", HEAP_2D);
    let small = options(ColorMode::Layer, (64, 48), View::Perspective, &[0.0]);
    run(&scenario, &out, &small);
    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("summary.json")).unwrap()).unwrap();
    let snapshots = talus_cli::store::list(&out).unwrap();
    let last = talus_cli::store::read(&snapshots.last().unwrap().1).unwrap();
    let scenario = talus_cli::measure::Scenario::of_run(&out).unwrap();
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
