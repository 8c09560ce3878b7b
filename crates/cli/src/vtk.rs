//! VTK files of a run folder for ParaView: per snapshot `vtk/grains_NNNNN.vtp` (the grains as
//! points) and `vtk/contacts_NNNNN.vtp` (the contact network as lines), numbered as the
//! snapshots, and the time series `grains.pvd` and `contacts.pvd` that list them with their
//! times. XML PolyData in ASCII, floats in the shortest form that reads back exactly.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use talus_snapshot::Snapshot;

use crate::store::{self, Stored};

/// The VTK files' folder in a run folder.
pub const DIR: &str = "vtk";
/// The grains' time series in a run folder.
pub const GRAINS_PVD: &str = "grains.pvd";
/// The contacts' time series in a run folder.
pub const CONTACTS_PVD: &str = "contacts.pvd";

const GRAINS: &str = "grains_";
const CONTACTS: &str = "contacts_";
const VTP: &str = ".vtp";

/// The path, relative to the run folder, of VTK file `index` of `kind` (`grains_` or
/// `contacts_`).
fn relative(kind: &str, index: u32) -> String {
    format!("{DIR}/{kind}{index:05}{VTP}")
}

/// The path of the grains' file of snapshot `index` in `rundir`.
pub fn grains_path(rundir: &Path, index: u32) -> PathBuf {
    rundir.join(relative(GRAINS, index))
}

/// The path of the contacts' file of snapshot `index` in `rundir`.
pub fn contacts_path(rundir: &Path, index: u32) -> PathBuf {
    rundir.join(relative(CONTACTS, index))
}

/// Creates `rundir/vtk`, removing the VTK files of an earlier run, so that none outlives its
/// data.
pub fn prepare(rundir: &Path) -> Result<()> {
    let dir = rundir.join(DIR);
    for kind in [GRAINS, CONTACTS] {
        store::clear_numbered(&dir, kind, VTP)?;
    }
    for name in [GRAINS_PVD, CONTACTS_PVD] {
        store::remove(&rundir.join(name))?;
    }
    std::fs::create_dir_all(&dir).with_context(|| format!("cannot create {}", dir.display()))
}

/// Writes the VTK files of `snapshot`, the last of `stored`, and the two time series listing
/// every snapshot of `stored`, each through a temporary file and a rename: a killed run leaves
/// loadable files.
pub fn write(rundir: &Path, stored: &[Stored], snapshot: &Snapshot) -> Result<()> {
    let index = stored.last().map_or(0, |s| s.index);
    store::write_atomic(&grains_path(rundir, index), grains(snapshot).as_bytes())?;
    store::write_atomic(&contacts_path(rundir, index), contacts(snapshot).as_bytes())?;
    store::write_atomic(
        &rundir.join(GRAINS_PVD),
        collection(GRAINS, stored).as_bytes(),
    )?;
    store::write_atomic(
        &rundir.join(CONTACTS_PVD),
        collection(CONTACTS, stored).as_bytes(),
    )
}

/// The grains of `snapshot` as VTK PolyData: a point (and a vertex cell) per grain, with its
/// `radius` (m), `velocity` (m/s), `angular_velocity` (rad/s), `coordination` (its
/// force-carrying grain contacts), `id`, `wet` (0 or 1) and `origin` (m) as point data.
pub fn grains(snapshot: &Snapshot) -> String {
    let g = &snapshot.grains;
    let n = g.len();
    let mut xml = String::new();
    header(&mut xml, n, n, 0);
    xml.push_str("      <PointData Scalars=\"radius\" Vectors=\"velocity\">\n");
    array(&mut xml, "Float64", "radius", 1, g.iter().map(|g| g.radius));
    vectors(&mut xml, "velocity", g.iter().map(|g| g.velocity));
    vectors(
        &mut xml,
        "angular_velocity",
        g.iter().map(|g| g.angular_velocity),
    );
    array(
        &mut xml,
        "Int32",
        "coordination",
        1,
        snapshot.coordination(),
    );
    array(&mut xml, "UInt32", "id", 1, g.iter().map(|g| g.id));
    array(
        &mut xml,
        "UInt8",
        "wet",
        1,
        g.iter().map(|g| u8::from(g.wet)),
    );
    vectors(&mut xml, "origin", g.iter().map(|g| g.origin));
    xml.push_str("      </PointData>\n");
    points(&mut xml, g.iter().map(|g| g.position));
    cells(&mut xml, "Verts", n, 1);
    footer(&mut xml);
    xml
}

/// The contact network of `snapshot` as VTK PolyData: a line per contact between the two
/// bodies' centres (from the contact point for a wall, which has no centre), with its
/// `normal_force` (N) and unit `normal` (from the first body to the second) as cell data.
pub fn contacts(snapshot: &Snapshot) -> String {
    let centre = |id: u32| {
        let k = snapshot.grains.binary_search_by_key(&id, |g| g.id).ok()?;
        Some(snapshot.grains[k].position)
    };
    // A contact whose grain is not in the snapshot cannot be drawn, and is left out.
    let lines: Vec<_> = snapshot
        .contacts
        .iter()
        .filter_map(|c| {
            let a = if c.wall { Some(c.point) } else { centre(c.i) };
            Some((a?, centre(c.j)?, c))
        })
        .collect();
    let n = lines.len();
    let mut xml = String::new();
    header(&mut xml, 2 * n, 0, n);
    xml.push_str("      <CellData Scalars=\"normal_force\" Normals=\"normal\">\n");
    array(
        &mut xml,
        "Float64",
        "normal_force",
        1,
        lines.iter().map(|l| l.2.normal_force),
    );
    vectors(&mut xml, "normal", lines.iter().map(|l| l.2.normal));
    xml.push_str("      </CellData>\n");
    points(&mut xml, lines.iter().flat_map(|&(a, b, _)| [a, b]));
    cells(&mut xml, "Lines", n, 2);
    footer(&mut xml);
    xml
}

/// A ParaView collection (`.pvd`) of the files of `kind` of `stored`, each at its time.
fn collection(kind: &str, stored: &[Stored]) -> String {
    let mut xml = String::from(
        "<?xml version=\"1.0\"?>\n\
         <VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n  \
         <Collection>\n",
    );
    for s in stored {
        let file = relative(kind, s.index);
        writeln!(
            xml,
            "    <DataSet timestep=\"{}\" group=\"\" part=\"0\" file=\"{file}\"/>",
            s.time
        )
        .expect("a String takes any text");
    }
    xml.push_str("  </Collection>\n</VTKFile>\n");
    xml
}

/// The opening of a PolyData file with one piece of `points`, `verts` and `lines`.
fn header(xml: &mut String, points: usize, verts: usize, lines: usize) {
    write!(
        xml,
        "<?xml version=\"1.0\"?>\n\
         <VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\">\n  \
         <PolyData>\n    \
         <Piece NumberOfPoints=\"{points}\" NumberOfVerts=\"{verts}\" \
         NumberOfLines=\"{lines}\" NumberOfStrips=\"0\" NumberOfPolys=\"0\">\n"
    )
    .expect("a String takes any text");
}

fn footer(xml: &mut String) {
    xml.push_str("    </Piece>\n  </PolyData>\n</VTKFile>\n");
}

/// A number as written in a `DataArray`.
trait Value {
    fn put(&self, xml: &mut String);
}

impl Value for f64 {
    /// In exponent form, the shortest that reads back exactly (never hundreds of zeros).
    fn put(&self, xml: &mut String) {
        write!(xml, " {self:e}").expect("a String takes any text");
    }
}

macro_rules! integer_value {
    ($($t:ty),*) => {$(
        impl Value for $t {
            fn put(&self, xml: &mut String) {
                write!(xml, " {self}").expect("a String takes any text");
            }
        }
    )*};
}
integer_value!(u8, u32, usize);

/// A `DataArray` of `components` values per tuple, space-separated.
fn array<T: Value>(
    xml: &mut String,
    kind: &str,
    name: &str,
    components: usize,
    values: impl IntoIterator<Item = T>,
) {
    write!(
        xml,
        "        <DataArray type=\"{kind}\" Name=\"{name}\" NumberOfComponents=\"{components}\" \
         format=\"ascii\">\n         "
    )
    .expect("a String takes any text");
    for value in values {
        value.put(xml);
    }
    xml.push_str("\n        </DataArray>\n");
}

/// A `Float64` `DataArray` of three components.
fn vectors(xml: &mut String, name: &str, values: impl IntoIterator<Item = [f64; 3]>) {
    array(xml, "Float64", name, 3, values.into_iter().flatten());
}

/// The `Points` of a piece.
fn points(xml: &mut String, positions: impl IntoIterator<Item = [f64; 3]>) {
    xml.push_str("      <Points>\n");
    vectors(xml, "points", positions);
    xml.push_str("      </Points>\n");
}

/// `count` cells of `size` consecutive points each, in the section `section` (`Verts`,
/// `Lines`).
fn cells(xml: &mut String, section: &str, count: usize, size: usize) {
    writeln!(xml, "      <{section}>").expect("a String takes any text");
    array(xml, "Int64", "connectivity", 1, 0..count * size);
    array(xml, "Int64", "offsets", 1, (1..=count).map(|k| k * size));
    writeln!(xml, "      </{section}>").expect("a String takes any text");
}
