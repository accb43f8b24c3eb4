//! Meshing of non-convex specimens (issue 13, docs/meshing.md): the notch walls' matched rows
//! mesh without boundary recovery, the notch stays open, no two nodes come closer than half the
//! smallest feature, the tets fill the specimen, and the stable explicit step stays within a
//! factor 2 of the un-notched prism's. Small specimens here; the study's bending core is the
//! `#[ignore]`d test at the end (command in docs/meshing.md).

mod common;

use ldpm::domain::{write_stl_ascii, Domain, MeshDomain, NotchedPrism, Shape};
use ldpm::geometry::quality::min_node_distance;
use ldpm::lab::generate::benchmark_stable_time_step;
use ldpm::math::Vec3;
use ldpm::mesostructure::Mesostructure;
use ldpm::specimen::{min_notch_width, SpecimenSpec};
use ldpm::Error;

use common::small_spec as spec;

/// Every tet edge that crosses the notch's mid-plane x = LX/2 must cross it above the notch
/// (y ≥ `tip`, the lowest point of the meshed tip on that plane): otherwise a tet bridges the
/// notch.
fn assert_notch_open(meso: &Mesostructure, size: &[f64], tip: f64) {
    let (xm, a) = (0.5 * size[0], size[4]);
    let p = &meso.nodes.positions;
    let mut crossings = 0;
    for t in &meso.tets {
        for i in 0..4 {
            for j in i + 1..4 {
                let (u, v) = (p[t[i] as usize], p[t[j] as usize]);
                if (u.x - xm) * (v.x - xm) >= 0.0 {
                    continue;
                }
                let f = (xm - u.x) / (v.x - u.x);
                let y = u.y + f * (v.y - u.y);
                assert!(
                    y >= tip - 1e-9,
                    "tet edge {u:?}-{v:?} crosses the notch at y = {y} (notch depth {a})"
                );
                crossings += 1;
            }
        }
    }
    assert!(
        crossings > 0,
        "no edge crosses the ligament above the notch"
    );
}

fn check_notched(size: [f64; 5], d0: f64, seeds: &[u64]) {
    let dom = NotchedPrism::new(size[0], size[1], size[2], size[3], size[4]).unwrap();
    let tip = size[4] - 1.01 * dom.tip_deviation(1.5 * d0);
    check_notched_spec(&spec("notched-prism", &size, d0), size, d0, tip, seeds);
}

/// The notched beam of `size` given as an STL with `tip` chords across the notch tip.
fn notched_stl(size: [f64; 5], d0: f64, tip: usize, name: &str) -> SpecimenSpec {
    let beam = NotchedPrism::new(size[0], size[1], size[2], size[3], size[4]).unwrap();
    let (v, t) = beam.triangle_mesh(tip);
    let dir = std::env::temp_dir().join(format!("ldpm-meshing-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    write_stl_ascii(&path, &v, &t).unwrap();
    common::mesh_spec(path, d0)
}

fn check_notched_spec(s: &SpecimenSpec, size: [f64; 5], d0: f64, tip: f64, seeds: &[u64]) {
    let hull = spec("prism", &size[..3], d0);
    let dom = NotchedPrism::new(size[0], size[1], size[2], size[3], size[4]).unwrap();
    for &seed in seeds {
        let (meso, sum) = Mesostructure::generate(s, seed).unwrap();
        assert_eq!(
            sum.recovery_added_nodes, 0,
            "seed {seed}: recovery added nodes"
        );
        let limit = 0.5 * d0.min(size[3]);
        assert!(
            sum.min_node_distance >= limit,
            "seed {seed}: nodes {} mm apart (limit {limit})",
            sum.min_node_distance
        );
        let (d, _, _) = min_node_distance(&meso.nodes.positions).unwrap();
        assert_eq!(d, sum.min_node_distance);
        // The tip chords of an STL change the volume by far less than 0.1 %.
        let v = if let Shape::Mesh { path } = &s.shape {
            MeshDomain::from_file(path).unwrap().volume()
        } else {
            dom.volume()
        };
        let rel = sum.mesostructure.tet_volume_sum / v - 1.0;
        assert!(rel.abs() < 1e-3, "seed {seed}: Σ V_tet / V − 1 = {rel}");
        assert_notch_open(&meso, &size, tip);
        let dt = benchmark_stable_time_step(&meso).unwrap();
        let (hm, _) = Mesostructure::generate(&hull, seed).unwrap();
        let dt_hull = benchmark_stable_time_step(&hm).unwrap();
        assert!(
            dt >= 0.5 * dt_hull,
            "seed {seed}: stable step {dt:e} s < 0.5 × {dt_hull:e} s of the un-notched prism"
        );
    }
}

#[test]
fn notched_beam_meshes_without_recovery() {
    // A 120 × 40 × 30 mm beam, notch 4 × 15 mm, d0 = 4 mm (h = 6 mm > b: matched rows).
    check_notched([120.0, 40.0, 30.0, 4.0, 15.0], 4.0, &[1, 2]);
}

#[test]
fn faces_beside_the_mouth_as_long_as_the_walls_mesh() {
    // (LX − b)/2 = a − b/2: the bottom faces beside the mouth are exactly as long as the notch
    // walls. When those faces were taken for thin walls too (they come within b of the far wall
    // at the mouth corner), both got the same rows, mirror images about the corner's bisector,
    // whose co-circular quads left flat tets inside the material ("6 flat tets could not be
    // removed": this 200 × 200 × 100 core with the study's notch, d0 = 6, seed 1).
    check_notched([200.0, 200.0, 100.0, 5.0, 100.0], 6.0, &[1]);
}

#[test]
fn narrow_notch_down_to_the_supported_width() {
    // b = d0/6 (the narrowest supported: a half-turn tip) and b = 0.6·d0 (quarter turns).
    check_notched([90.0, 40.0, 24.0, min_notch_width(4.0), 12.0], 4.0, &[3]);
    check_notched([90.0, 40.0, 24.0, 2.4, 12.0], 4.0, &[4]);
}

#[test]
fn notched_beam_as_stl_meshes_like_the_built_in() {
    // The same beam as an STL: a flat tip (one chord) and a V tip (two chords). The walls are
    // sampled by mirrored darts (domain::mesh), the tip edges are sharp features.
    // The flat tip lies at y = a − b/2; the V tip's apex at y = a on the mid-plane.
    let size = [120.0, 40.0, 30.0, 4.0, 15.0];
    let flat = notched_stl(size, 4.0, 1, "flat.stl");
    check_notched_spec(&flat, size, 4.0, size[4] - 0.5 * size[3], &[1]);
    check_notched_spec(
        &notched_stl(size, 4.0, 2, "v.stl"),
        size,
        4.0,
        size[4],
        &[2],
    );
}

#[test]
fn a_dogbone_given_as_a_smooth_stl_meshes_like_the_built_in() {
    // The cut-outs (R = 15 mm ≥ h = 4.5 mm) as 16 chords per half turn, one smooth face: their
    // chords' sagitta is allowed as on the built-in dogbone (before: boundary recovery wanted
    // nodes closer than d0/2 and the generation failed).
    use ldpm::domain::Dogbone;
    let size = [60.0, 60.0, 15.0, 4.0, 30.0];
    let d0 = 3.0;
    let bone = Dogbone::new(size[0], size[1], size[2], size[3], size[4]).unwrap();
    let (v, t) = bone.triangle_mesh(16);
    let dir = std::env::temp_dir().join(format!("ldpm-meshing-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("dogbone16.stl");
    write_stl_ascii(&path, &v, &t).unwrap();
    let s = common::mesh_spec(path.clone(), d0);
    let volume = MeshDomain::from_file(&path).unwrap().volume();
    // The hull of the dogbone: the W × T × H block (x, y, z).
    let hull = spec("prism", &[size[0], size[2], size[1]], d0);
    for seed in [1, 2] {
        let (meso, sum) = Mesostructure::generate(&s, seed).unwrap();
        let (built_in, bsum) = Mesostructure::generate(&spec("dogbone", &size, d0), seed).unwrap();
        assert!(
            sum.recovery_added_nodes <= bsum.recovery_added_nodes.max(2),
            "seed {seed}: {} nodes added (built-in: {})",
            sum.recovery_added_nodes,
            bsum.recovery_added_nodes
        );
        assert!(
            sum.min_node_distance >= 0.5 * d0,
            "seed {seed}: nodes {} mm apart",
            sum.min_node_distance
        );
        // Chords across the concave cut-outs add their sagitta's volume, as on the built-in
        // shape (docs/meshing.md, "Not met").
        let rel = sum.mesostructure.tet_volume_sum / volume - 1.0;
        let rel_built_in = bsum.mesostructure.tet_volume_sum / bone.volume() - 1.0;
        assert!(
            rel.abs() <= rel_built_in.abs() + 1e-3,
            "seed {seed}: {rel} vs {rel_built_in}"
        );
        let dt = benchmark_stable_time_step(&meso).unwrap();
        let dt_b = benchmark_stable_time_step(&built_in).unwrap();
        let (hm, _) = Mesostructure::generate(&hull, seed).unwrap();
        let dt_hull = benchmark_stable_time_step(&hm).unwrap();
        assert!(
            dt >= 0.5 * dt_hull && dt >= 0.8 * dt_b,
            "seed {seed}: stable step {dt:e} s (built-in {dt_b:e}, hull {dt_hull:e})"
        );
    }
}

#[test]
fn a_finely_faceted_stl_notch_tip_is_refused_with_advice() {
    // Eight chords meet at 22.5°: the tip is one smooth face curved below the node spacing.
    let size = [120.0, 40.0, 30.0, 4.0, 15.0];
    let e = Mesostructure::generate(&notched_stl(size, 4.0, 8, "round.stl"), 1).unwrap_err();
    let msg = e.to_string();
    assert!(matches!(e, Error::Geometry(_)), "{msg}");
    assert!(
        msg.contains("notched-prism") && msg.contains("facets"),
        "{msg}"
    );
}

#[test]
fn notch_walls_carry_mirror_image_nodes() {
    let dom = NotchedPrism::new(120.0, 40.0, 30.0, 4.0, 15.0).unwrap();
    let mut rng = <rand::rngs::ChaCha8Rng as rand::SeedableRng>::seed_from_u64(5);
    let nodes = dom.surface_nodes(6.0, &mut rng).unwrap();
    let (xl, xr) = (58.0, 62.0);
    let left: Vec<Vec3> = nodes.iter().filter(|p| p.x == xl).copied().collect();
    let right: Vec<Vec3> = nodes.iter().filter(|p| p.x == xr).copied().collect();
    assert!(left.len() > 10, "{} nodes on the left wall", left.len());
    assert_eq!(left.len(), right.len());
    for p in &left {
        let mirrored = right
            .iter()
            .any(|q| (q.y - p.y).abs() < 1e-9 && (q.z - p.z).abs() < 1e-12);
        assert!(mirrored, "left-wall node {p:?} has no mirror image");
    }
}

#[test]
fn a_notch_too_narrow_for_the_mix_is_refused() {
    let s = spec("notched-prism", &[90.0, 40.0, 24.0, 0.5, 12.0], 4.0);
    match Mesostructure::generate(&s, 1) {
        Err(Error::InvalidParameter { name, reason, .. }) => {
            assert_eq!(name, "b");
            let want = format!("{}", min_notch_width(4.0));
            assert!(reason.contains(&want), "{reason}");
        }
        other => panic!("expected a refusal, got {other:?}"),
    }
}

/// The study's bending core, seeds 1–3 (docs/meshing.md):
/// `cargo test --test meshing -- --ignored`.
#[test]
#[ignore]
fn study_bending_core_quality() {
    check_notched([100.0, 200.0, 100.0, 5.0, 100.0], 6.0, &[1, 2, 3]);
}

#[test]
fn conform_volume_makes_the_tets_fill_curved_specimens() {
    // Nodes on the surface: chords cut the cylinder's side (Σ V_tet < V by ~h²/8R) and bridge
    // the dogbone's cut-outs (Σ V_tet > V). With conform_volume the curved faces' surface nodes
    // move along the normal until Σ V_tet = V; plane faces stay plane, particles stay put.
    use ldpm::domain::from_spec;
    for (shape, size, d0) in [
        ("cylinder", vec![40.0, 60.0], 4.0),
        ("dogbone", vec![60.0, 60.0, 15.0, 4.0, 30.0], 3.0),
        ("notched-prism", vec![60.0, 30.0, 20.0, 3.0, 12.0], 4.0),
    ] {
        let plain = spec(shape, &size, d0);
        let mut conf = plain.clone();
        conf.placement.conform_volume = true;
        let v = from_spec(shape, &size, None).unwrap().volume();
        let (m0, s0) = Mesostructure::generate(&plain, 3).unwrap();
        let (m1, s1) = Mesostructure::generate(&conf, 3).unwrap();
        let before = s0.mesostructure.tet_volume_sum / v - 1.0;
        let after = s1.mesostructure.tet_volume_sum / v - 1.0;
        eprintln!("{shape}: Σ V_tet / V − 1 = {before:e} → {after:e}");
        assert!(after.abs() < 1e-9, "{shape}: {after}");
        if shape != "notched-prism" {
            assert!(
                before.abs() > 1e-3,
                "{shape}: the plain mesh already fills: {before}"
            );
        }
        assert_eq!(m0.tets, m1.tets, "{shape}: same tets");
        let ns = m0.nodes.n_surface;
        assert_eq!(
            m0.nodes.positions[ns..],
            m1.nodes.positions[ns..],
            "{shape}: particles moved"
        );
        for t in &m1.tets {
            let p = |k: usize| m1.nodes.positions[t[k] as usize];
            let vol = (p(1) - p(0)).cross(&(p(2) - p(0))).dot(&(p(3) - p(0)));
            assert!(vol > 0.0, "{shape}: tet {t:?} turned over");
        }
        let moved = m0.nodes.positions[..ns]
            .iter()
            .zip(&m1.nodes.positions[..ns])
            .map(|(a, b)| (a - b).norm())
            .fold(0.0, f64::max);
        assert!(moved > 0.0 && moved < 0.1 * d0, "{shape}: moved {moved} mm");
        // Plane faces stay plane: every node on a face z = 0 or z = H keeps its z exactly (the
        // cylinder's end faces, the dogbone's grip ends, the notched prism's caps).
        let h = if shape == "notched-prism" {
            size[2]
        } else {
            size[1]
        };
        let mut on_caps = 0;
        for (a, b) in m0.nodes.positions.iter().zip(&m1.nodes.positions) {
            if a.z == 0.0 || a.z == h {
                assert_eq!(a.z, b.z, "{shape}: node {a:?} left its end face");
                on_caps += 1;
            }
        }
        assert!(on_caps > 20, "{shape}: {on_caps} nodes on the end faces");
    }
}
