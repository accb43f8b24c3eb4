//! The batched law update `FacetLaw::update_many` is bit-identical to the scalar `update`.

use ldpm::law::{
    FacetInfo, FacetLaw, FacetStrain, FrictionSigmaN, HcVariant, LawVariants, Ldpm2011,
    Ldpm2011Params, Ldpm2011State, RdvVariant,
};
use proptest::prelude::*;

/// Every field of a state as bits (regime compared by value).
fn bits(s: &Ldpm2011State) -> Vec<u64> {
    let mut v: Vec<u64> =
        s.e.iter()
            .chain(&s.sigma)
            .chain(&s.eff)
            .map(|x| x.to_bits())
            .collect();
    for x in [s.e_v, s.e_n_max, s.e_t_max, s.dissipated, s.damage] {
        v.push(x.to_bits());
    }
    v
}

/// A strain: mostly tension/shear up to several ε0 (softening), some compression, and exact
/// special values (e_N = 0, e_T = 0, zero strain, tiny e_N) to reach every branch.
fn strain() -> impl Strategy<Value = [f64; 3]> {
    (-4e-3..1e-3f64, -1e-3..1e-3f64, -1e-3..1e-3f64, 0u8..10).prop_map(|(n, m, l, kind)| match kind
    {
        0 => [n.abs(), 0.0, 0.0],
        1 => [0.0, m, l],
        2 => [0.0; 3],
        3 => [1e-170, m, l],
        4 => [-n.abs(), m, l],
        _ => [n.abs() * 0.5, m, l],
    })
}

/// A facet: length, a strain path giving its committed state, the next strain and e_V ratio.
fn facet() -> impl Strategy<Value = (f64, Vec<[f64; 3]>, [f64; 3], f64)> {
    (
        1.0..400.0f64,
        prop::collection::vec(strain(), 0..6),
        strain(),
        0.2..1.2f64,
    )
}

/// A facet of a test: length, strain path, next strain, e_V ratio.
type TestFacet = (f64, Vec<[f64; 3]>, [f64; 3], f64);

fn check(law: &Ldpm2011, facets: &[TestFacet]) -> Result<(), TestCaseError> {
    let mut infos = Vec::new();
    let mut committed = Vec::new();
    let mut strains = Vec::new();
    for (ell, path, next, r) in facets {
        let info = FacetInfo {
            length: *ell,
            area: 1.0,
        };
        let mut st = Ldpm2011State::default();
        for e in path {
            st = law.update(
                &info,
                &st,
                &FacetStrain {
                    e: *e,
                    e_v: e[0] * r,
                },
            );
        }
        infos.push(info);
        committed.push(st);
        strains.push(FacetStrain {
            e: *next,
            e_v: next[0] * r,
        });
    }
    let mut out = vec![Ldpm2011State::default(); facets.len()];
    law.update_many(&infos, &committed, &strains, &mut out);
    for i in 0..facets.len() {
        let s = law.update(&infos[i], &committed[i], &strains[i]);
        prop_assert_eq!(
            bits(&s),
            bits(&out[i]),
            "facet {}: {:?} vs {:?}",
            i,
            s,
            out[i]
        );
        prop_assert_eq!(s.regime, out[i].regime);
    }
    // Every state records the strain it was updated to (`FacetLaw::strain`).
    for i in 0..facets.len() {
        prop_assert_eq!(
            Ldpm2011::strain(&out[i]).map(|e| e.map(f64::to_bits)),
            Some(strains[i].e.map(f64::to_bits))
        );
    }
    // The in-place form gives the same bits.
    let mut states = committed.clone();
    law.update_many_in_place(&infos, &strains, &mut states);
    for i in 0..facets.len() {
        prop_assert_eq!(bits(&states[i]), bits(&out[i]), "in place, facet {}", i);
        prop_assert_eq!(states[i].regime, out[i].regime);
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(96))]

    /// Random blocks (crossing the internal block size) under random parameters and variants.
    #[test]
    fn update_many_is_bit_identical(
        facets in prop::collection::vec(facet(), 0..420),
        k_t in prop_oneof![Just(0.0), 0.0..1.0f64],
        r_s in prop_oneof![Just(0.0), 0.0..0.5f64],
        n_t in prop_oneof![Just(0.0), Just(1.0), 0.0..1.0f64],
        guard in any::<bool>(),
        split in any::<bool>(),
        no_shortcut in any::<bool>(),
        elastic_only in prop::bool::weighted(0.1),
        band in prop_oneof![Just(0.0), 0.05..0.5f64],
        legacy_hc in any::<bool>(),
        legacy_rdv in any::<bool>(),
        old_sigma_n in prop::bool::weighted(0.3),
    ) {
        let law = Ldpm2011::with_variants(
            Ldpm2011Params {
                k_t,
                r_s,
                n_t,
                elastic_only,
                ..Ldpm2011Params::cusatis2011_sec3()
            },
            LawVariants {
                long_facet_guard: guard,
                split_at_crossing: split,
                no_zero_strain_shortcut: no_shortcut,
                crossing_band: band,
                hc: if legacy_hc { HcVariant::Legacy2011 } else { HcVariant::Implementation },
                rdv: if legacy_rdv { RdvVariant::Ratio2011 } else { RdvVariant::Implementation },
                friction_sigma_n: if old_sigma_n { FrictionSigmaN::Old } else { FrictionSigmaN::New },
                ..LawVariants::default()
            },
        )
        .unwrap();
        check(&law, &facets)?;
    }
}

/// The default loop of the trait and the override agree on the legacy variants too, and the
/// shortest slice bounds the work.
#[test]
fn legacy_variants_and_short_slices() {
    let law = Ldpm2011::with_variants(
        Ldpm2011Params::cusatis2011_sec3(),
        LawVariants::legacy_2011(),
    )
    .unwrap();
    let info = FacetInfo {
        length: 10.0,
        area: 1.0,
    };
    let n = 70;
    let infos = vec![info; n];
    let committed: Vec<Ldpm2011State> = (0..n)
        .map(|i| {
            let x = i as f64 / n as f64;
            law.update(
                &info,
                &Ldpm2011State::default(),
                &FacetStrain {
                    e: [3e-4 * x - 5e-5, 1e-4 * x, -2e-5],
                    e_v: 0.0,
                },
            )
        })
        .collect();
    let strains: Vec<FacetStrain> = (0..n)
        .map(|i| {
            let x = i as f64 / n as f64;
            FacetStrain {
                e: [3.5e-4 * x - 5e-5, 1.2e-4 * x, -2e-5],
                e_v: 0.0,
            }
        })
        .collect();
    let sentinel = Ldpm2011State {
        damage: 7.0,
        ..Ldpm2011State::default()
    };
    let mut out = vec![sentinel; n];
    law.update_many(&infos, &committed, &strains[..n - 3], &mut out);
    for i in 0..n - 3 {
        let s = law.update(&infos[i], &committed[i], &strains[i]);
        assert_eq!(bits(&s), bits(&out[i]), "facet {i}");
    }
    for o in &out[n - 3..] {
        assert_eq!(o.damage, 7.0);
    }
}

/// The batched update keeps its scratch space between calls on a thread: a call after calls on
/// other facets gives the same bits as the same call on a fresh thread.
#[test]
fn scratch_space_leaves_no_trace() {
    let law = Ldpm2011::new(Ldpm2011Params::cusatis2011_sec3()).unwrap();
    let make = |n: usize, scale: f64| {
        let infos: Vec<FacetInfo> = (0..n)
            .map(|i| FacetInfo {
                length: 5.0 + (i % 17) as f64,
                area: 1.0,
            })
            .collect();
        let strains: Vec<FacetStrain> = (0..n)
            .map(|i| {
                let x = ((i * 7919) % 101) as f64 / 101.0 - 0.4;
                FacetStrain {
                    e: [scale * x, scale * 0.3 * (1.0 - x), -scale * 0.2 * x],
                    e_v: 0.5 * scale * x,
                }
            })
            .collect();
        let committed: Vec<Ldpm2011State> = (0..n)
            .map(|i| {
                let s = strains[i];
                law.update(
                    &infos[i],
                    &Ldpm2011State::default(),
                    &FacetStrain {
                        e: [0.9 * s.e[0], 0.9 * s.e[1], 0.9 * s.e[2]],
                        e_v: 0.9 * s.e_v,
                    },
                )
            })
            .collect();
        (infos, committed, strains)
    };
    // Something else first: large strains (softening, cap, slip) on 500 facets.
    let (i1, c1, s1) = make(500, 5e-3);
    let mut o1 = vec![Ldpm2011State::default(); 500];
    law.update_many(&i1, &c1, &s1, &mut o1);
    // Then small strains on 300 facets, here and on a fresh thread.
    let (i2, c2, s2) = make(300, 2e-4);
    let mut here = vec![Ldpm2011State::default(); 300];
    law.update_many(&i2, &c2, &s2, &mut here);
    let fresh = std::thread::scope(|sc| {
        sc.spawn(|| {
            let mut o = vec![Ldpm2011State::default(); 300];
            law.update_many(&i2, &c2, &s2, &mut o);
            o
        })
        .join()
        .unwrap()
    });
    for i in 0..300 {
        assert_eq!(bits(&here[i]), bits(&fresh[i]), "facet {i}");
        assert_eq!(here[i].regime, fresh[i].regime, "facet {i}");
        let s = law.update(&i2[i], &c2[i], &s2[i]);
        assert_eq!(bits(&s), bits(&here[i]), "facet {i}");
    }
}
