//! Property tests of particle generation over random small shapes and mixes: every particle
//! inside with its clearances, no overlap (gap ≥ δ), surface nodes on the surface.

use ldpm::domain;
use ldpm::placement::{self, PlacementOptions};
use ldpm::psd::{Fuller, MixDesign, SizeDistribution};
use proptest::prelude::*;
use rand::rngs::ChaCha8Rng;
use rand::SeedableRng;

/// A random shape name with admissible sizes (mm), small enough for quick cases.
fn shape() -> impl Strategy<Value = (String, Vec<f64>)> {
    prop_oneof![
        (20.0..45.0f64, 20.0..45.0f64, 20.0..45.0f64)
            .prop_map(|(a, b, c)| ("prism".to_string(), vec![a, b, c])),
        (20.0..45.0f64, 15.0..45.0f64).prop_map(|(d, h)| ("cylinder".to_string(), vec![d, h])),
        // Dogbone W, H, T, G, w with (W − w)/2 + G/2 < H/2.
        (30.0..50.0f64, 10.0..25.0f64, 0.0..6.0f64, 0.4..0.8f64).prop_map(|(w, t, g, f)| {
            let neck = f * w;
            let r = 0.5 * (w - neck);
            let h = 2.0 * (r + 0.5 * g) + 12.0;
            ("dogbone".to_string(), vec![w, h, t, g.max(0.5), neck])
        }),
        // Notched prism LX, LY, LZ, b, a with b/2 + 3 ≤ a < LY.
        (
            30.0..50.0f64,
            20.0..35.0f64,
            10.0..25.0f64,
            1.0..6.0f64,
            0.1..0.6f64
        )
            .prop_map(|(lx, ly, lz, b, f)| {
                // Notch walls at least 3 mm long (no edges shorter than h/2).
                let a = (0.5 * b + 3.0).max(f * ly);
                ("notched-prism".to_string(), vec![lx, ly, lz, b, a])
            }),
    ]
}

/// The invariants of one generation (see the module docs); `Err` names the first violation.
#[allow(clippy::too_many_arguments)]
fn check_generation(
    name: &str,
    size: &[f64],
    d0: f64,
    ratio: f64,
    n_f: f64,
    cement: f64,
    wc: f64,
    seed: u64,
) -> Result<(), TestCaseError> {
    let dom = domain::from_spec(name, size, None).unwrap();
    let f = Fuller::new(d0, ratio * d0, n_f).unwrap();
    let mix = MixDesign::new(cement, wc, 0.03).unwrap();
    // Thin random shapes may not take the whole volume: skip and check what was placed.
    let opts = PlacementOptions {
        max_attempts: 5000,
        skip_on_failure: true,
        ..Default::default()
    };
    let (nodes, rep) = placement::generate(dom.as_ref(), &f, &mix, &opts, seed).unwrap();
    let ns = nodes.n_surface;
    let delta = 0.2 * d0;
    let (surf, parts) = nodes.positions.split_at(ns);
    let dias = &nodes.diameters[ns..];
    // Surface nodes lie on the surface.
    for s in surf {
        let q = dom.closest_surface_point(s);
        prop_assert!(
            (q - s).norm() <= 1e-9,
            "{name} {size:?}: node {s:?} off by {}",
            (q - s).norm()
        );
    }
    // Particles: inside, whole sphere inside, clear of surface nodes, diameters in range.
    for (p, &d) in parts.iter().zip(dias) {
        prop_assert!(d >= f.d_min() && d <= f.d_max());
        prop_assert!(dom.contains(p));
        prop_assert!(dom.clearance(p) >= 0.5 * d - 1e-12);
        prop_assert!((dom.closest_surface_point(p) - p).norm() >= 0.5 * d - 1e-9);
        for s in surf {
            prop_assert!((p - s).norm() >= 0.5 * d + 0.55 * d0 - 1e-12);
        }
    }
    // No overlap: every gap ≥ δ.
    for i in 0..parts.len() {
        for j in i + 1..parts.len() {
            let g = (parts[i] - parts[j]).norm() - 0.5 * (dias[i] + dias[j]);
            prop_assert!(g >= delta - 1e-12, "gap {g} < {delta}");
        }
    }
    prop_assert!(rep.placed_aggregate_volume <= rep.target_aggregate_volume);
    prop_assert!(
        rep.placed_aggregate_volume + rep.skipped_volume
            <= rep.target_aggregate_volume * (1.0 + 1e-12)
    );
    prop_assert_eq!(rep.particles, parts.len());
    Ok(())
}

/// Surface nodes of one shape at spacing `h` (mm): on the surface, no duplicates, apart.
fn check_surface_nodes(name: &str, size: &[f64], h: f64, seed: u64) -> Result<(), TestCaseError> {
    let dom = domain::from_spec(name, size, None).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let nodes = dom.surface_nodes(h, &mut rng).unwrap();
    for s in &nodes {
        prop_assert!((dom.closest_surface_point(s) - s).norm() <= 1e-9);
        prop_assert!(dom.clearance(s).abs() <= 1e-9);
    }
    // No duplicates; nodes closer than h/2 only on a notch narrower than h (matched rows,
    // docs/meshing.md), and there never closer than min(d0, b)/2 with d0 = h/1.5.
    let floor = if name == "notched-prism" && size[3] < h {
        0.5 * (h / 1.5).min(size[3])
    } else {
        0.5 * h
    };
    for i in 0..nodes.len() {
        for j in i + 1..nodes.len() {
            let d = (nodes[i] - nodes[j]).norm();
            prop_assert!(d > 1e-9, "duplicate surface node {:?}", nodes[i]);
            prop_assert!(
                d >= floor * (1.0 - 1e-12),
                "{name} {size:?}: nodes {d} apart with h = {h}"
            );
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 12, ..ProptestConfig::default() })]

    #[test]
    fn generation_invariants(
        (name, size) in shape(),
        d0 in 1.5..3.0f64,
        ratio in 1.5..2.5f64,
        n_f in 0.3..0.9f64,
        cement in 250.0..450.0f64,
        wc in 0.35..0.6f64,
        seed in 0u64..1000,
    ) {
        check_generation(&name, &size, d0, ratio, n_f, cement, wc, seed)?;
    }

    #[test]
    fn surface_nodes_are_on_the_surface_and_apart(
        (name, size) in shape(),
        h in 2.0..6.0f64,
        seed in 0u64..1000,
    ) {
        check_surface_nodes(&name, &size, h, seed)?;
    }
}

// Cases proptest once shrank a failure to (formerly its `.proptest-regressions` file), kept
// as named tests so that they run first, always, and say what they were.

#[test]
fn regression_prism_20mm_with_a_wide_mix() {
    check_generation(
        "prism",
        &[20.0, 20.0, 20.0],
        2.0,
        1.9602054254031507,
        1.031578777778615,
        250.0,
        0.35,
        0,
    )
    .unwrap();
}

#[test]
fn regression_dogbone_with_a_half_millimetre_gauge() {
    check_surface_nodes("dogbone", &[30.0, 30.0, 10.0, 0.5, 12.0], 2.0, 0).unwrap();
}

#[test]
fn regression_dogbone_of_odd_proportions() {
    check_surface_nodes(
        "dogbone",
        &[
            39.47479529372007,
            35.68487717623204,
            10.0,
            0.5,
            15.789918117488028,
        ],
        2.0,
        53,
    )
    .unwrap();
}

// A fifth recorded case, notched-prism [33.16, 20, 10, 4.378, 2.480] at h = 2, has notch walls
// 0.29 mm long (a − b/2): below h/2, outside what `shape()` now generates (walls ≥ 3 mm, no
// edge shorter than h/2), and its surface nodes are 0.92 mm apart by construction; it is not
// a case of the property.

#[test]
fn regression_notched_prism_narrower_than_the_spacing() {
    check_surface_nodes(
        "notched-prism",
        &[30.0, 20.0, 10.0, 4.573936035593633, 5.286968017796816],
        5.420961221018246,
        0,
    )
    .unwrap();
}
