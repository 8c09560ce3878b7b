//! VTK files of a run folder for ParaView: per snapshot `vtk/grains_NNNNN.vtp` (the grains as
//! points) and `vtk/contacts_NNNNN.vtp` (the contact network as lines), numbered as the
//! snapshots, and the time series `grains.pvd` and `contacts.pvd` that list them with their
//! times. XML PolyData with its arrays as appended binary data, zlib-compressed in blocks
//! (VTK's `vtkZLibDataCompressor`, UInt64 headers), floats as they are (Float64).

use std::fmt::Write as _;
use std::io::Write as _;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use talus_snapshot::Snapshot;

use crate::store::{self, Stored};

/// The VTK files' folder in a run folder.
pub use talus_snapshot::run_folder::VTK as DIR;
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
    store::write_atomic(&grains_path(rundir, index), &grains(snapshot))?;
    store::write_atomic(&contacts_path(rundir, index), &contacts(snapshot))?;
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
pub fn grains(snapshot: &Snapshot) -> Vec<u8> {
    let g = &snapshot.grains;
    let n = g.len();
    let mut vtp = PolyData::new(n, n, 0);
    vtp.xml
        .push_str("      <PointData Scalars=\"radius\" Vectors=\"velocity\">\n");
    vtp.array("Float64", "radius", 1, g.iter().map(|g| g.radius));
    vtp.vectors("velocity", g.iter().map(|g| g.velocity));
    vtp.vectors("angular_velocity", g.iter().map(|g| g.angular_velocity));
    let coordination = snapshot.coordination().into_iter().map(|z| z as i32);
    vtp.array("Int32", "coordination", 1, coordination);
    vtp.array("UInt32", "id", 1, g.iter().map(|g| g.id));
    vtp.array("UInt8", "wet", 1, g.iter().map(|g| u8::from(g.wet)));
    vtp.vectors("origin", g.iter().map(|g| g.origin));
    vtp.xml.push_str("      </PointData>\n");
    vtp.points(g.iter().map(|g| g.position));
    vtp.cells("Verts", n, 1);
    vtp.finish()
}

/// The contact network of `snapshot` as VTK PolyData: a line per contact between the two
/// bodies' centres (from the contact point for a wall, which has no centre), with its
/// `normal_force` (N) and unit `normal` (from the first body to the second) as cell data.
pub fn contacts(snapshot: &Snapshot) -> Vec<u8> {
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
    let mut vtp = PolyData::new(2 * n, 0, n);
    vtp.xml
        .push_str("      <CellData Scalars=\"normal_force\" Normals=\"normal\">\n");
    vtp.array(
        "Float64",
        "normal_force",
        1,
        lines.iter().map(|l| l.2.normal_force),
    );
    vtp.vectors("normal", lines.iter().map(|l| l.2.normal));
    vtp.xml.push_str("      </CellData>\n");
    vtp.points(lines.iter().flat_map(|&(a, b, _)| [a, b]));
    vtp.cells("Lines", n, 2);
    vtp.finish()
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

/// The uncompressed size of the blocks an array is compressed in: VTK's own.
const BLOCK: usize = 1 << 15;

/// A PolyData file being written: its XML, whose `DataArray`s point into the appended data.
struct PolyData {
    xml: String,
    appended: Vec<u8>,
}

impl PolyData {
    /// The opening of a PolyData file with one piece of `points`, `verts` and `lines`.
    fn new(points: usize, verts: usize, lines: usize) -> PolyData {
        let xml = format!(
            "<?xml version=\"1.0\"?>\n\
             <VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\" \
             header_type=\"UInt64\" compressor=\"vtkZLibDataCompressor\">\n  \
             <PolyData>\n    \
             <Piece NumberOfPoints=\"{points}\" NumberOfVerts=\"{verts}\" \
             NumberOfLines=\"{lines}\" NumberOfStrips=\"0\" NumberOfPolys=\"0\">\n"
        );
        PolyData {
            xml,
            appended: Vec::new(),
        }
    }

    /// A `DataArray` of `components` values per tuple: its tag, and its values appended as
    /// VTK's compressed blocks (a header of the block count, the block size, the size of a
    /// partial last block or 0, and each block's compressed size, then the blocks).
    fn array<T: Value>(
        &mut self,
        kind: &str,
        name: &str,
        components: usize,
        values: impl IntoIterator<Item = T>,
    ) {
        writeln!(
            self.xml,
            "        <DataArray type=\"{kind}\" Name=\"{name}\" \
             NumberOfComponents=\"{components}\" format=\"appended\" offset=\"{}\"/>",
            self.appended.len()
        )
        .expect("a String takes any text");
        let mut raw = Vec::new();
        for value in values {
            value.put(&mut raw);
        }
        let blocks: Vec<Vec<u8>> = raw.chunks(BLOCK).map(compress).collect();
        let mut header = vec![blocks.len(), BLOCK, raw.len() % BLOCK];
        header.extend(blocks.iter().map(Vec::len));
        for size in header {
            self.appended.extend((size as u64).to_le_bytes());
        }
        blocks.iter().for_each(|b| self.appended.extend(b));
    }

    /// A `Float64` `DataArray` of three components.
    fn vectors(&mut self, name: &str, values: impl IntoIterator<Item = [f64; 3]>) {
        self.array("Float64", name, 3, values.into_iter().flatten());
    }

    /// The `Points` of the piece.
    fn points(&mut self, positions: impl IntoIterator<Item = [f64; 3]>) {
        self.xml.push_str("      <Points>\n");
        self.vectors("points", positions);
        self.xml.push_str("      </Points>\n");
    }

    /// `count` cells of `size` consecutive points each, in the section `section` (`Verts`,
    /// `Lines`).
    fn cells(&mut self, section: &str, count: usize, size: usize) {
        writeln!(self.xml, "      <{section}>").expect("a String takes any text");
        self.array(
            "Int64",
            "connectivity",
            1,
            (0..count * size).map(|k| k as i64),
        );
        self.array(
            "Int64",
            "offsets",
            1,
            (1..=count).map(|k| (k * size) as i64),
        );
        writeln!(self.xml, "      </{section}>").expect("a String takes any text");
    }

    /// The file: the XML, then the appended data after its `_` mark.
    fn finish(self) -> Vec<u8> {
        let mut bytes = self.xml.into_bytes();
        bytes.extend_from_slice(
            b"    </Piece>\n  </PolyData>\n  <AppendedData encoding=\"raw\">\n   _",
        );
        bytes.extend(self.appended);
        bytes.extend_from_slice(b"\n  </AppendedData>\n</VTKFile>\n");
        bytes
    }
}

/// `block` zlib-compressed.
fn compress(block: &[u8]) -> Vec<u8> {
    let mut zlib = flate2::write::ZlibEncoder::new(Vec::new(), flate2::Compression::new(6));
    zlib.write_all(block).expect("writing to a Vec");
    zlib.finish().expect("writing to a Vec")
}

/// A number as stored in a `DataArray`: its little-endian bytes.
trait Value {
    fn put(&self, bytes: &mut Vec<u8>);
}

macro_rules! value {
    ($($t:ty),*) => {$(
        impl Value for $t {
            fn put(&self, bytes: &mut Vec<u8>) {
                bytes.extend(self.to_le_bytes());
            }
        }
    )*};
}
value!(f64, u8, u32, i32, i64);
