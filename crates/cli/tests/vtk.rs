//! `talus run` writes VTK PolyData for ParaView at every snapshot, and the time series that
//! list them. The files are read here as a VTK reader reads them: the XML, then each
//! `DataArray`'s appended bytes from its offset (a UInt64 header of the block count, the block
//! size, the partial last block's size and each block's compressed size, then zlib blocks).

mod common;

use std::path::Path;

use common::{PILE_2D, run_data, setup};
use talus_cli::{store, vtk};

/// The value of attribute `name` in the tag `tag`.
fn attribute<'a>(tag: &'a str, name: &str) -> &'a str {
    let start = tag
        .find(&format!(" {name}=\""))
        .unwrap_or_else(|| panic!("no {name} in {tag}"))
        + name.len()
        + 3;
    let len = tag[start..].find('"').unwrap();
    &tag[start..start + len]
}

/// The opening tags `<element ...>` of `xml`.
fn tags<'a>(xml: &'a str, element: &str) -> Vec<&'a str> {
    let open = format!("<{element} ");
    xml.match_indices(&open)
        .map(|(at, _)| &xml[at..at + xml[at..].find('>').unwrap()])
        .collect()
}

/// A `.vtp` file: its XML (up to its appended data) and the appended bytes after the `_`.
fn split(file: &[u8]) -> (String, &[u8]) {
    let mark = b"<AppendedData encoding=\"raw\">";
    let at = file
        .windows(mark.len())
        .position(|w| w == mark)
        .expect("appended data");
    let underscore = at + file[at..].iter().position(|&b| b == b'_').unwrap();
    let tail = b"\n  </AppendedData>\n</VTKFile>\n";
    assert!(
        file.ends_with(tail),
        "the file ends its appended data and its root"
    );
    let xml = String::from_utf8(file[..at].to_vec()).unwrap() + "</VTKFile>\n";
    (xml, &file[underscore + 1..file.len() - tail.len()])
}

/// The decompressed bytes of the array at `offset` of `data`.
fn inflate(data: &[u8], offset: usize) -> Vec<u8> {
    let word = |k: usize| {
        let at = offset + 8 * k;
        u64::from_le_bytes(data[at..at + 8].try_into().unwrap()) as usize
    };
    let (blocks, block, last) = (word(0), word(1), word(2));
    let mut at = offset + 8 * (3 + blocks);
    let mut raw = Vec::new();
    for k in 0..blocks {
        let size = word(3 + k);
        let mut block_raw = Vec::new();
        std::io::Read::read_to_end(
            &mut flate2::read::ZlibDecoder::new(&data[at..at + size]),
            &mut block_raw,
        )
        .unwrap();
        let expected = if k + 1 == blocks && last > 0 {
            last
        } else {
            block
        };
        assert_eq!(block_raw.len(), expected, "block {k} at offset {offset}");
        raw.extend(block_raw);
        at += size;
    }
    raw
}

/// The `DataArray`s of a `.vtp` file in order: name, components and values.
fn arrays(file: &[u8]) -> Vec<(String, usize, Vec<f64>)> {
    let (xml, data) = split(file);
    tags(&xml, "DataArray")
        .into_iter()
        .map(|tag| {
            assert_eq!(attribute(tag, "format"), "appended");
            let raw = inflate(data, attribute(tag, "offset").parse().unwrap());
            let values = match attribute(tag, "type") {
                "Float64" => raw
                    .chunks(8)
                    .map(|b| f64::from_le_bytes(b.try_into().unwrap()))
                    .collect(),
                "Int64" => raw
                    .chunks(8)
                    .map(|b| i64::from_le_bytes(b.try_into().unwrap()) as f64)
                    .collect(),
                "Int32" => raw
                    .chunks(4)
                    .map(|b| f64::from(i32::from_le_bytes(b.try_into().unwrap())))
                    .collect(),
                "UInt32" => raw
                    .chunks(4)
                    .map(|b| f64::from(u32::from_le_bytes(b.try_into().unwrap())))
                    .collect(),
                "UInt8" => raw.iter().map(|&b| f64::from(b)).collect(),
                other => panic!("a {other} array"),
            };
            let components = attribute(tag, "NumberOfComponents").parse().unwrap();
            (attribute(tag, "Name").to_string(), components, values)
        })
        .collect()
}

/// The count attribute `name` of the file's one piece.
fn count(xml: &str, name: &str) -> usize {
    let pieces = tags(xml, "Piece");
    assert_eq!(pieces.len(), 1);
    attribute(pieces[0], name).parse().unwrap()
}

/// Checks the well-formedness that a reader relies on: one root, elements closed in order.
fn assert_nested(xml: &str) {
    assert!(
        xml.starts_with("<?xml version=\"1.0\"?>\n<VTKFile "),
        "{xml}"
    );
    let mut open: Vec<&str> = Vec::new();
    for part in xml.split('<').skip(2) {
        let tag = &part[..part.find('>').unwrap()];
        if let Some(name) = tag.strip_prefix('/') {
            assert_eq!(open.pop(), Some(name), "closing {name}");
        } else if !tag.ends_with('/') {
            open.push(tag.split_whitespace().next().unwrap());
        }
    }
    assert!(open.is_empty(), "unclosed {open:?}");
}

fn read(path: &Path) -> Vec<u8> {
    std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// The XML of a `.vtp` file, checked for what a reader relies on.
fn vtp_xml(file: &[u8]) -> String {
    let (xml, _) = split(file);
    assert_nested(&xml);
    assert!(xml.contains(" header_type=\"UInt64\" compressor=\"vtkZLibDataCompressor\""));
    xml
}

#[test]
fn every_snapshot_has_its_grains_and_contacts_in_vtk_and_the_pvd_lists_them() {
    let (out, file) = setup("vtk-2d", PILE_2D);
    run_data(&file, &out);
    let snapshots = store::list(&out).unwrap();
    assert_eq!(snapshots.len(), 6);
    let mut contacts_seen = 0;
    for (index, path) in &snapshots {
        let snapshot = store::read(path).unwrap();
        let n = snapshot.grains.len();
        let grains_file = read(&vtk::grains_path(&out, *index));
        let grains = vtp_xml(&grains_file);
        assert_eq!(
            (
                count(&grains, "NumberOfPoints"),
                count(&grains, "NumberOfVerts")
            ),
            (n, n)
        );
        let data = arrays(&grains_file);
        let names: Vec<&str> = data.iter().map(|a| a.0.as_str()).collect();
        let expected = [
            "radius",
            "velocity",
            "angular_velocity",
            "coordination",
            "id",
            "wet",
            "origin",
            "points",
            "connectivity",
            "offsets",
        ];
        assert_eq!(names, expected);
        for (name, components, values) in &data {
            assert_eq!(values.len(), n * components, "{name}");
        }
        let points: Vec<f64> = snapshot.grains.iter().flat_map(|g| g.position).collect();
        assert_eq!(data[7].2, points, "positions read back exactly");
        let radii: Vec<f64> = snapshot.grains.iter().map(|g| g.radius).collect();
        assert_eq!(data[0].2, radii);
        let z: f64 = data[3].2.iter().sum();
        let between_grains = snapshot.contacts.iter().filter(|c| !c.wall).count();
        assert_eq!(
            z,
            2.0 * between_grains as f64,
            "each grain contact counts at both ends"
        );

        let contacts_file = read(&vtk::contacts_path(&out, *index));
        let contacts = vtp_xml(&contacts_file);
        let m = snapshot.contacts.len();
        contacts_seen += m;
        assert_eq!(
            (
                count(&contacts, "NumberOfLines"),
                count(&contacts, "NumberOfPoints")
            ),
            (m, 2 * m)
        );
        let data = arrays(&contacts_file);
        let sizes: Vec<(&str, usize)> = data.iter().map(|a| (a.0.as_str(), a.2.len())).collect();
        assert_eq!(
            sizes,
            [
                ("normal_force", m),
                ("normal", 3 * m),
                ("points", 6 * m),
                ("connectivity", 2 * m),
                ("offsets", m)
            ]
        );
        let forces: Vec<f64> = snapshot.contacts.iter().map(|c| c.normal_force).collect();
        assert_eq!(data[0].2, forces);
    }
    assert!(contacts_seen > 0, "the box has contacts to draw");

    for (pvd, path_of) in [
        (
            vtk::GRAINS_PVD,
            vtk::grains_path as fn(&Path, u32) -> std::path::PathBuf,
        ),
        (vtk::CONTACTS_PVD, vtk::contacts_path),
    ] {
        let xml = String::from_utf8(read(&out.join(pvd))).unwrap();
        assert_nested(&xml);
        let sets = tags(&xml, "DataSet");
        assert_eq!(sets.len(), snapshots.len(), "{pvd}");
        for (set, (index, path)) in sets.iter().zip(&snapshots) {
            let time: f64 = attribute(set, "timestep").parse().unwrap();
            assert_eq!(time, store::read(path).unwrap().time, "{pvd}");
            assert_eq!(
                out.join(attribute(set, "file")),
                path_of(&out, *index),
                "{pvd}"
            );
        }
    }
}

#[test]
fn arrays_larger_than_a_block_are_split_into_blocks_that_read_back_exactly() {
    // 3 000 grains: their 72 000 bytes of positions make three blocks, the last partial
    let grains = (0..3000u32)
        .map(|id| talus_snapshot::GrainState {
            id,
            position: [f64::from(id) * 1e-4, (f64::from(id) * 0.7).sin(), 0.0],
            velocity: [0.0; 3],
            angular_velocity: [0.0; 3],
            radius: 1e-4 + f64::from(id % 7) * 1e-6,
            mass: 1e-8,
            origin: [0.0; 3],
            wet: false,
            fixed: false,
        })
        .collect::<Vec<_>>();
    let snapshot = talus_snapshot::Snapshot {
        dim: 2,
        time: 0.0,
        step: 0,
        grains,
        walls: Vec::new(),
        contacts: Vec::new(),
        bridges: Vec::new(),
    };
    let file = vtk::grains(&snapshot);
    vtp_xml(&file);
    let data = arrays(&file);
    let points = &data.iter().find(|a| a.0 == "points").unwrap().2;
    let expected: Vec<f64> = snapshot.grains.iter().flat_map(|g| g.position).collect();
    assert_eq!(points, &expected);
    let radii = &data.iter().find(|a| a.0 == "radius").unwrap().2;
    assert_eq!(radii.len(), 3000);
    // no contacts: arrays of no values, headers of no blocks
    let contacts = arrays(&vtk::contacts(&snapshot));
    assert!(contacts.iter().all(|a| a.2.is_empty()));
}
