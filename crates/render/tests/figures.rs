//! Figures: the evolution panel layout and line plots, written with no system font.

use image::{Rgba, RgbaImage};
use talus_render::figure::{self, evolution, evolution_size};
use talus_render::plot::{Chart, PlotAxis, line_plot, panels};

#[test]
fn wide_panels_are_stacked_in_one_column_and_four_in_two_rows() {
    assert_eq!(figure::evolution_columns((1280, 400), 5), 1);
    assert_eq!(figure::evolution_columns((800, 400), 4), 1);
    assert_eq!(figure::evolution_columns((799, 400), 5), 3);
    assert_eq!(figure::evolution_columns((1280, 720), 3), 3);
    assert_eq!(figure::evolution_columns((1280, 720), 4), 2);
}

#[test]
fn evolution_of_five_panels_has_the_layout_size() {
    let times = [0.0, 0.5, 0.75, 2.0, 4.0];
    let panels: Vec<(String, RgbaImage)> = (b'a'..)
        .zip(times)
        .map(|(letter, t)| {
            (
                format!("({}) t = {t:.2} s", letter as char),
                RgbaImage::from_pixel(100, 80, Rgba([200, 150, 80, 255])),
            )
        })
        .collect();
    let fig = evolution(&panels, 3, None);
    // Three columns, two rows, 16 px label bands, 8 px gaps.
    assert_eq!(fig.dimensions(), (3 * 100 + 4 * 8, 2 * (80 + 16) + 3 * 8));
    assert_eq!(fig.dimensions(), evolution_size((100, 80), 5, 3));
    // The first panel sits below its label band; the sixth cell stays blank.
    let (gap, band) = (figure::GAP, figure::label_height(80));
    assert_eq!(
        *fig.get_pixel(gap + 50, gap + band + 40),
        Rgba([200, 150, 80, 255])
    );
    assert_eq!(
        *fig.get_pixel(
            gap + 2 * (100 + gap) + 50,
            gap + (80 + band + gap) + band + 40
        ),
        Rgba([255, 255, 255, 255])
    );
    // Some label ink is drawn in the first band.
    let inked = (gap..gap + 100)
        .flat_map(|x| (gap..gap + band).map(move |y| (x, y)))
        .any(|(x, y)| fig.get_pixel(x, y)[0] < 128);
    assert!(inked, "no label text drawn");

    // A caption takes a band of its own below the panels.
    let captioned = evolution(&panels, 3, Some("no panel at 8 s"));
    let (w, h) = evolution_size((100, 80), 5, 3);
    assert_eq!(captioned.dimensions(), (w, h + band + gap));
    let inked = (gap..gap + 100)
        .flat_map(|x| (h..h + band).map(move |y| (x, y)))
        .any(|(x, y)| captioned.get_pixel(x, y)[0] < 128);
    assert!(inked, "no caption drawn");
}

/// Writes `plot` as a PNG to `path`, reads it back and checks its `size`.
fn assert_png_reads_back(plot: &RgbaImage, path: &std::path::Path, size: (u32, u32)) {
    let png = talus_render::encode_png(plot).expect("encode");
    std::fs::write(path, png).expect("write the plot");
    let img = image::open(path).expect("read the plot back");
    assert_eq!((img.width(), img.height()), size);
}

#[test]
fn line_plot_writes_a_png_of_the_requested_size() {
    let path = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("line_plot.png");
    let series = vec![
        (
            "left".to_string(),
            (0..50)
                .map(|i| (f64::from(i) * 0.1, 30.0 + f64::from(i).sqrt()))
                .collect(),
        ),
        (
            "right".to_string(),
            (0..50)
                .map(|i| (f64::from(i) * 0.1, 32.0 - 0.05 * f64::from(i)))
                .collect(),
        ),
    ];
    let plot = line_plot(
        "Angle of repose",
        PlotAxis::linear("t (s)"),
        PlotAxis::linear("angle (deg)"),
        &series,
        (640, 400),
    )
    .expect("plot");
    assert_png_reads_back(&plot, &path, (640, 400));
}

#[test]
fn a_log_axis_leaves_out_the_values_it_cannot_show() {
    let path = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("log_plot.png");
    // a kinetic energy that starts at 0 and decays over decades
    let series = vec![(
        "kinetic energy".to_string(),
        (0..50)
            .map(|i| {
                (
                    f64::from(i) * 0.1,
                    1e-3 * 10f64.powi(-i / 5) - 1e-3 * f64::from(i == 0),
                )
            })
            .collect(),
    )];
    let plot = line_plot(
        "Kinetic energy",
        PlotAxis::linear("t (s)"),
        PlotAxis::log("kinetic energy (J)"),
        &series,
        (640, 400),
    )
    .expect("plot");
    assert_png_reads_back(&plot, &path, (640, 400));
}

#[test]
fn error_bars_are_drawn_in_their_series_colour_within_the_chart() {
    let series = vec![(
        "angle".to_string(),
        vec![(1e-8, 30.0), (3e-8, 31.0), (1e-7, 30.5)],
    )];
    let errors = vec![vec![1.0, 2.0, 0.0]];
    let draw = |errors: &[Vec<f64>]| {
        let chart = Chart {
            title: "angles",
            x: PlotAxis::log("tol"),
            y: PlotAxis::linear("angle (deg)"),
            series: &series,
            errors,
        };
        panels(&[chart], 1, (640, 400)).expect("plot")
    };
    // the most pixels of the series' colour (Tableau blue) in one column of the image
    let tallest = |plot: &RgbaImage| {
        let mut counts = vec![0u32; plot.width() as usize];
        for (x, _, p) in plot.enumerate_pixels() {
            counts[x as usize] += u32::from(p.0[..3] == [0x1f, 0x77, 0xb4]);
        }
        counts.into_iter().max().unwrap_or(0)
    };
    // the line and its markers are a few pixels tall in any column; the 2-degree bar, on an
    // axis widened to hold it (29 to 33 degrees), most of the chart's height
    let (bare, barred) = (tallest(&draw(&[])), tallest(&draw(&errors)));
    assert!(bare < 30 && barred > 150, "{bare} {barred}");
}
