//! Chrono Workbench interoperability: the shared single-tet files are reproduced by the
//! tessellation and by `retessellate`; write → read round trips; malformed files name the file
//! and the line.

use std::path::{Path, PathBuf};

use ldpm::geometry::tessellation::tessellate;
use ldpm::geometry::FacetNormal;
use ldpm::io::workbench::{self, FacetRow};
use ldpm::math::Vec3;
use ldpm::mesostructure::Mesostructure;
use ldpm::nodes::NodeSet;
use ldpm::Error;

const TOL: f64 = 1e-8;

fn data(case: &str) -> (PathBuf, &'static str) {
    let prefix = match case {
        "regular" => "LDPM_debugRegTet",
        _ => "LDPM_debugIrregTet",
    };
    (
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("tests/data/single_tet")
            .join(case)
            .join("geometry"),
        prefix,
    )
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("ldpm-wbio-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn near(a: &Vec3, b: &Vec3, what: &str) {
    assert!((a - b).amax() <= TOL, "{what}: {a:?} vs {b:?}");
}

fn near1(a: f64, b: f64, what: &str) {
    assert!((a - b).abs() <= TOL, "{what}: {a} vs {b}");
}

/// Compares rows and vertices against the Workbench ones (tangents excluded).
fn compare(rows: &[FacetRow], verts: &[Vec3], wb_rows: &[FacetRow], wb_verts: &[Vec3]) {
    assert_eq!(rows.len(), wb_rows.len());
    assert_eq!(verts.len(), wb_verts.len());
    for (k, (r, w)) in rows.iter().zip(wb_rows).enumerate() {
        assert_eq!(r.tet, w.tet, "tet of row {k}");
        assert_eq!(r.vertices, w.vertices, "vertex ids of row {k}");
        assert_eq!(r.material, w.material);
        near1(r.volume, w.volume, &format!("Vol {k}"));
        near1(r.projected_area, w.projected_area, &format!("pArea {k}"));
        near(&r.centroid, &w.centroid, &format!("centroid {k}"));
        near(&r.n, &w.n, &format!("normal {k}"));
        for c in 0..3 {
            let id = w.vertices[c] as usize;
            near(
                &verts[id],
                &wb_verts[id],
                &format!("vertex {c} of facet {k}"),
            );
        }
    }
}

fn read_case(case: &str) -> (NodeSet, Vec<[u32; 4]>, Vec<FacetRow>, Vec<Vec3>) {
    let (dir, p) = data(case);
    let nodes = workbench::read_particles(workbench::file_path(&dir, p, "particles"))
        .unwrap()
        .into_node_set(0.6)
        .unwrap();
    let tets = workbench::read_tets(workbench::file_path(&dir, p, "tets")).unwrap();
    let rows = workbench::read_facets(workbench::file_path(&dir, p, "facets")).unwrap();
    let verts =
        workbench::read_facet_vertices(workbench::file_path(&dir, p, "facetsVertices")).unwrap();
    (nodes, tets, rows, verts)
}

#[test]
fn shared_files_are_reproduced_by_the_tessellation() {
    for case in ["regular", "irregular"] {
        let (nodes, tets, wb_rows, wb_verts) = read_case(case);
        assert_eq!((nodes.len(), nodes.n_surface, tets.len()), (4, 0, 1));
        assert_eq!((wb_rows.len(), wb_verts.len()), (12, 36));
        let (dir, p) = data(case);
        let xyz = workbench::read_nodes(workbench::file_path(&dir, p, "nodes")).unwrap();
        for (a, b) in xyz.iter().zip(&nodes.positions) {
            near(a, b, "nodes file vs particles file");
        }
        let facets = tessellate(&nodes, &tets, FacetNormal::Projected).unwrap();
        let (rows, verts) = workbench::facet_rows(&facets, &nodes.positions).unwrap();
        compare(&rows, &verts, &wb_rows, &wb_verts);
        // Facets rebuilt from the Workbench files agree with ours (signed sub-volumes too).
        let rebuilt = workbench::facets_from_rows(
            &wb_rows,
            &wb_verts,
            &nodes.positions,
            &tets,
            FacetNormal::Projected,
        )
        .unwrap();
        for (a, b) in rebuilt.iter().zip(&facets) {
            assert_eq!(a.nodes, b.nodes);
            near(&a.centroid, &b.centroid, "rebuilt centroid");
            near1(a.sub_volumes[0], b.sub_volumes[0], "rebuilt v_I");
            near1(a.sub_volumes[1], b.sub_volumes[1], "rebuilt v_J");
            for c in 0..3 {
                near(&a.vertices[c], &b.vertices[c], "rebuilt vertices");
            }
        }
        // The file's tangents are kept: they are orthonormal to the edge direction.
        assert_eq!(rebuilt[0].m, wb_rows[0].m);
    }
}

#[test]
fn retessellate_reproduces_shared_files() {
    for case in ["regular", "irregular"] {
        let (dir, p) = data(case);
        let out = tmp(&format!("retess-{case}"));
        let rep = workbench::retessellate(
            workbench::file_path(&dir, p, "particles"),
            workbench::file_path(&dir, p, "tets"),
            0.6,
            &out,
            "again",
        )
        .unwrap();
        assert_eq!((rep.nodes, rep.tets, rep.facets), (4, 1, 12));
        assert!((rep.signed_volume_sum - rep.tet_volume_sum).abs() < 1e-14);
        assert!((rep.unsigned_volume_sum - rep.tet_volume_sum).abs() < 1e-14);
        assert_eq!(rep.facets_path, out.join("again-data-facets.dat"));
        let rows = workbench::read_facets(&rep.facets_path).unwrap();
        let verts = workbench::read_facet_vertices(&rep.vertices_path).unwrap();
        let (_, _, wb_rows, wb_verts) = read_case(case);
        compare(&rows, &verts, &wb_rows, &wb_verts);
        // Tangents: orthonormal frame with s = p × q, as in the Workbench.
        for r in &rows {
            assert!((r.m.norm() - 1.0).abs() < 1e-12 && r.m.dot(&r.n).abs() < 1e-12);
            assert!((r.l - r.n.cross(&r.m)).norm() < 1e-12);
        }
        let _ = std::fs::remove_dir_all(&out);
    }
}

#[test]
fn write_read_round_trip_is_exact() {
    let nodes = NodeSet {
        positions: vec![
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(1.0 / 3.0, 0.0, 0.1),
            Vec3::new(0.0, 10.0, -2.4e-7),
            Vec3::new(0.2, 0.3, 7.0),
            Vec3::new(5.0, 5.0, 5.0),
        ],
        diameters: vec![0.0, 0.0, 2.2, 1.7, 3.1],
        n_surface: 2,
        d0: 1.5,
    };
    let m = Mesostructure::from_parts(
        nodes.clone(),
        vec![[0, 1, 2, 3], [1, 2, 3, 4]],
        FacetNormal::Projected,
        2.4e-9,
    )
    .unwrap();
    let out = tmp("roundtrip");
    let paths = m.write_workbench(&out, "rt").unwrap();
    assert_eq!(paths.len(), 5);
    let back = workbench::read_particles(&paths[1])
        .unwrap()
        .into_node_set(1.5)
        .unwrap();
    assert_eq!(back, nodes);
    assert_eq!(workbench::read_nodes(&paths[0]).unwrap(), nodes.positions);
    assert_eq!(workbench::read_tets(&paths[2]).unwrap(), m.tets);
    let (rows, verts) = workbench::facet_rows(&m.facets, &nodes.positions).unwrap();
    assert_eq!(workbench::read_facets(&paths[3]).unwrap(), rows);
    assert_eq!(workbench::read_facet_vertices(&paths[4]).unwrap(), verts);
    // Reading the set back re-tessellates to the same mesostructure.
    let again =
        Mesostructure::read_workbench(&out, "rt", 1.5, FacetNormal::Projected, 2.4e-9).unwrap();
    assert_eq!(again.facets, m.facets);
    // Rebuilding from the written facet files gives the same geometry bit for bit.
    let rebuilt = workbench::facets_from_rows(
        &rows,
        &verts,
        &nodes.positions,
        &m.tets,
        FacetNormal::Projected,
    )
    .unwrap();
    assert_eq!(rebuilt, m.facets);
    // The streaming writer used by `write_all` gives the same bytes as rows + writers.
    let (f2, v2) = (out.join("two-facets.dat"), out.join("two-vertices.dat"));
    workbench::write_facets(&f2, &rows).unwrap();
    workbench::write_facet_vertices(&v2, &verts).unwrap();
    assert_eq!(
        std::fs::read(&paths[3]).unwrap(),
        std::fs::read(&f2).unwrap()
    );
    assert_eq!(
        std::fs::read(&paths[4]).unwrap(),
        std::fs::read(&v2).unwrap()
    );
    let _ = std::fs::remove_dir_all(&out);
}

fn parse_error(r: Result<impl std::fmt::Debug, Error>) -> (PathBuf, usize, String) {
    match r {
        Err(e @ Error::Parse { .. }) => {
            let msg = e.to_string();
            let Error::Parse { path, line, .. } = e else {
                unreachable!()
            };
            (path, line, msg)
        }
        other => panic!("expected a parse error, got {other:?}"),
    }
}

#[test]
fn malformed_files_name_file_and_line() {
    let out = tmp("malformed");
    let write = |name: &str, text: &str| {
        let p = out.join(name);
        std::fs::write(&p, text).unwrap();
        p
    };
    let p = write("a-data-tets.dat", "// header\n0 1 2 3\n0 1 2\n");
    let (path, line, msg) = parse_error(workbench::read_tets(&p));
    assert_eq!((path, line), (p.clone(), 3));
    assert!(msg.starts_with(&format!("{}:3:", p.display())), "{msg}");
    let p = write("b-data-tets.dat", "0 1 -2 3\n");
    assert_eq!(parse_error(workbench::read_tets(&p)).1, 1);
    let p = write("c-data-nodes.dat", "// x\n\n1 2 3\n1 2 abc\n");
    assert_eq!(parse_error(workbench::read_nodes(&p)).1, 4);
    let p = write(
        "d-data-particles.dat",
        "# Number of Nodes: 2\n0 0 0 0 1\n2 1 1 1 1\n",
    );
    assert_eq!(parse_error(workbench::read_particles(&p)).1, 3);
    let p = write(
        "e-data-particles.dat",
        "# Number of Nodes: 3\n0 0 0 0 1\n1 1 1 1 1\n",
    );
    assert_eq!(parse_error(workbench::read_particles(&p)).1, 1);
    let p = write("f-data-particles.dat", "0 0 0 0 -1\n");
    assert_eq!(parse_error(workbench::read_particles(&p)).1, 1);
    let (dir, pre) = data("irregular");
    let good = std::fs::read_to_string(workbench::file_path(&dir, pre, "facets")).unwrap();
    let n_header = good.lines().take_while(|l| l.starts_with("//")).count();
    let bad: String = good
        .lines()
        .enumerate()
        .map(|(i, l)| {
            if i == n_header + 4 {
                format!("{} 7\n", l) // 20 columns
            } else {
                format!("{l}\n")
            }
        })
        .collect();
    let p = write("g-data-facets.dat", &bad);
    let (_, line, msg) = parse_error(workbench::read_facets(&p));
    assert_eq!(line, n_header + 5);
    assert!(msg.contains("expected 19 columns"), "{msg}");
    // Missing file: an I/O error naming the path.
    let e = workbench::read_tets(out.join("missing.dat")).unwrap_err();
    assert!(matches!(e, Error::Io { .. }) && e.to_string().contains("missing.dat"));
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn actual_normal_mesostructure_is_written_with_workbench_semantics() {
    let (dir, p) = data("irregular");
    let m = Mesostructure::read_workbench(&dir, p, 0.6, FacetNormal::Actual, 2.4e-9).unwrap();
    assert_eq!(m.normal, FacetNormal::Actual);
    let out = tmp("actual");
    let paths = m.write_workbench(&out, "act").unwrap();
    let rows = workbench::read_facets(&paths[3]).unwrap();
    let verts = workbench::read_facet_vertices(&paths[4]).unwrap();
    let (_, _, wb_rows, wb_verts) = read_case("irregular");
    compare(&rows, &verts, &wb_rows, &wb_verts);
    for r in &rows {
        assert!((r.m.norm() - 1.0).abs() < 1e-12 && r.m.dot(&r.n).abs() < 1e-12);
    }
    // Cell volumes are those of §9.2 whatever the normal definition.
    let want = [0.267343, 0.296791, 0.322864, 0.404669];
    for (v, w) in m.cells.volume.iter().zip(want) {
        assert!((v - w).abs() <= 5e-7, "{v} vs {w}");
    }
    let _ = std::fs::remove_dir_all(&out);
}
