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
    for x in [
        s.e_v,
        s.e_n_max,
        s.e_t_max,
        s.dissipated,
        s.crack_opening,
        s.damage,
    ] {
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
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(128))]

    /// Random blocks (crossing the internal block size) under random parameters and variants.
    #[test]
    fn update_many_is_bit_identical(
        facets in prop::collection::vec(facet(), 0..80),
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
