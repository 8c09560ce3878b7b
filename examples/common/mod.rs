//! What the examples share: the grains, the output folder, a table printed and written as
//! CSV, and line plots.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Smallest grain radius (m): millimetre beads, so that a few hundred grains make a flow.
pub const R_MIN: f64 = 0.4e-3;
/// Largest grain radius (m); the spread keeps the packing from crystallising.
pub const R_MAX: f64 = 0.6e-3;
/// Friction between grains (Coulomb coefficient).
pub const MU: f64 = 0.5;

/// `runs/examples/<name>/` under the repository root, created if missing.
pub fn out_dir(name: &str) -> std::io::Result<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("runs/examples")
        .join(name);
    std::fs::create_dir_all(&dir)?;
    Ok(dir)
}

/// A table of numbers with named columns, printed aligned and written as CSV.
pub struct Table {
    header: Vec<&'static str>,
    rows: Vec<Vec<f64>>,
}

impl Table {
    /// An empty table with these columns.
    pub fn new(header: &[&'static str]) -> Self {
        Table {
            header: header.to_vec(),
            rows: Vec::new(),
        }
    }

    /// Appends a row, one value per column.
    pub fn push(&mut self, row: Vec<f64>) {
        assert_eq!(row.len(), self.header.len(), "one value per column");
        self.rows.push(row);
    }

    /// The values of column `name`, row by row.
    pub fn column(&self, name: &str) -> Vec<f64> {
        let k = self
            .header
            .iter()
            .position(|h| *h == name)
            .expect("the examples ask for their own columns");
        self.rows.iter().map(|row| row[k]).collect()
    }

    /// Prints the table aligned and writes it as CSV to `path`.
    pub fn write(&self, path: &Path) -> std::io::Result<()> {
        let width = |k: usize| self.header[k].len().max(10);
        let mut text = String::new();
        let mut csv = self.header.join(",") + "\n";
        for (k, h) in self.header.iter().enumerate() {
            let _ = write!(text, "{h:>w$}  ", w = width(k));
        }
        for row in &self.rows {
            text.push('\n');
            for (k, v) in row.iter().enumerate() {
                let _ = write!(text, "{:>w$}  ", format_value(*v), w = width(k));
            }
            let cells: Vec<String> = row.iter().map(|v| v.to_string()).collect();
            csv += &(cells.join(",") + "\n");
        }
        println!("{text}");
        std::fs::write(path, csv)
    }
}

/// Four significant digits, in scientific notation where fixed would hide them.
fn format_value(v: f64) -> String {
    if v != 0.0 && (v.abs() < 1e-2 || v.abs() >= 1e5) {
        format!("{v:.3e}")
    } else {
        format!("{v:.4}")
    }
}

/// Plots `series` of `(x, y)` points against each other into the PNG `path`.
pub fn plot(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: Vec<(String, Vec<(f64, f64)>)>,
) -> Result<(), Box<dyn std::error::Error>> {
    use talus_render::plot::{PlotAxis, line_plot};
    let (x, y) = (PlotAxis::linear(x_label), PlotAxis::linear(y_label));
    let image = line_plot(title, x, y, &series, (900, 600))?;
    Ok(talus_cli::store::save_png(&image, path)?)
}

/// `(x, y)` points of two columns of `table`.
pub fn points(table: &Table, x: &str, y: &str) -> Vec<(f64, f64)> {
    table.column(x).into_iter().zip(table.column(y)).collect()
}
