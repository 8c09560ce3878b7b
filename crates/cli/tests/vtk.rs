//! `talus run` writes VTK PolyData for ParaView at every snapshot, and the time series that
//! list them.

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

/// The `DataArray`s of `xml` in order: name, components and values.
fn arrays(xml: &str) -> Vec<(String, usize, Vec<f64>)> {
    xml.split("<DataArray ")
        .skip(1)
        .map(|part| {
            let (tag, rest) = part.split_once('>').unwrap();
            let body = &rest[..rest.find("</DataArray>").expect("a closed DataArray")];
            let values = body
                .split_whitespace()
                .map(|v| v.parse().unwrap_or_else(|e| panic!("{v:?}: {e}")))
                .collect();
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

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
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
        let grains = read(&vtk::grains_path(&out, *index));
        assert_nested(&grains);
        assert_eq!(
            (
                count(&grains, "NumberOfPoints"),
                count(&grains, "NumberOfVerts")
            ),
            (n, n)
        );
        let data = arrays(&grains);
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

        let contacts = read(&vtk::contacts_path(&out, *index));
        assert_nested(&contacts);
        let m = snapshot.contacts.len();
        contacts_seen += m;
        assert_eq!(
            (
                count(&contacts, "NumberOfLines"),
                count(&contacts, "NumberOfPoints")
            ),
            (m, 2 * m)
        );
        let data = arrays(&contacts);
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
        let xml = read(&out.join(pvd));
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
