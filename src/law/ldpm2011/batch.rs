//! The batched update of [`Ldpm2011`] ([`FacetLaw::update_many`]).
//!
//! A block of facets is classified once: facets in the plain tension branch and in the plain
//! compression/friction branch are gathered into structure-of-arrays lanes (one set per block:
//! tension facets fill it from the front, compression facets from the back) and run through the
//! stages of the branch (the very functions the scalar [`FacetLaw::update`] calls, so the batch
//! is bit-identical to it) in loops without calls or branches — the elementary functions are
//! [`crate::math::elementary`]'s — which the compiler vectorises. The expensive optional stages
//! (tensile softening; the compressive cap; the frictional boundary) run only over the lanes that
//! need them, compacted. Every other facet (elastic-only law, a §6.5 split step, the crossing
//! band, the zero-strain shortcut, the long-facet guard, ε = 0, NaN input) takes the scalar
//! [`FacetLaw::update`]. The lanes live in a scratch space per thread, kept between calls; the
//! new states are written whole.

use super::TensionStrength;
use super::{CompressionIn, CompressionTrial, Ldpm2011, Ldpm2011State, Regime, TensionIn};
use crate::law::{FacetInfo, FacetLaw, FacetStrain};

/// Facets per block of the batched update.
pub(super) const BATCH: usize = 192;

/// A lane array of one block.
type Lane = [f64; BATCH];
/// A lane mask of one block.
type Mask = [bool; BATCH];

/// Indices `j` with `flags[j]`, written without branches; returns their number.
#[inline(always)]
fn compact(flags: &[bool], list: &mut [u8; BATCH]) -> usize {
    let mut n = 0;
    for (j, &f) in flags.iter().enumerate() {
        list[n] = j as u8;
        n += f as usize;
    }
    n
}

macro_rules! lanes {
    ($(#[$m:meta])* $name:ident { $($f:ident: $t:ident = $v:expr),* $(,)? }) => {
        $(#[$m])*
        struct $name { $($f: $t,)* }
        impl $name {
            fn new() -> Self {
                Self { $($f: [$v; BATCH],)* }
            }
        }
    };
}

lanes!(
    /// Structure-of-arrays lanes of one block. Tension facets fill positions `0..nt` from the
    /// front, compression facets `BATCH − nc..BATCH` from the back, so the inputs both
    /// branches read (`ell` … `e_t_max`) are written once per facet, and the results both
    /// produce share lanes too. The compacted lanes of the optional stages: `b_` (tensile
    /// softening), `k_` (compressive cap), `f_` (frictional boundary).
    Lanes {
        ell: Lane = 0.0, en: Lane = 0.0, em: Lane = 0.0, el: Lane = 0.0,
        e_n_max: Lane = 0.0, e_t_max: Lane = 0.0,
        // Tension inputs.
        damage: Lane = 0.0, eps_old: Lane = 0.0, sig_old: Lane = 0.0,
        // Compression inputs.
        e_v: Lane = 0.0, eno: Lane = 0.0, emo: Lane = 0.0, elo: Lane = 0.0,
        sno: Lane = 0.0, smo: Lane = 0.0, slo: Lane = 0.0,
        // Results of both branches.
        n_max: Lane = 0.0, t_max: Lane = 0.0, sn: Lane = 0.0, sm: Lane = 0.0, sl: Lane = 0.0,
        // Tension stages.
        et: Lane = 0.0, eps: Lane = 0.0, inv_eps: Lane = 0.0, d: Lane = 0.0, s0: Lane = 0.0,
        eps0: Lane = 0.0, emax2: Lane = 0.0, soft: Mask = false, ratio: Lane = 1.0,
        emax: Lane = 0.0, new_damage: Lane = 0.0, sg: Lane = 0.0, trial: Lane = 0.0,
        sbt: Lane = 0.0,
        b_en: Lane = 0.0, b_ell: Lane = 0.0, b_et: Lane = 0.0, b_d: Lane = 0.0,
        b_inv_eps: Lane = 0.0, b_eps0: Lane = 0.0, b_emax2: Lane = 0.0,
        b_ratio: Lane = 0.0, b_emax: Lane = 0.0,
        // Compression stages.
        inv_enc: Lane = 0.0, trial_n: Lane = 0.0, tm: Lane = 0.0, tl: Lane = 0.0,
        tt: Lane = 0.0, beyond: Mask = false, cap: Mask = false,
        k_en: Lane = 0.0, k_ev: Lane = 0.0, k_tr: Lane = 0.0, k_sn: Lane = 0.0,
        k_cap: Mask = false,
        s_nf: Lane = 0.0, need: Mask = false,
        f_snf: Lane = 0.0, f_nmax: Lane = 0.0, f_tmax: Lane = 0.0, f_sbs: Lane = 0.0,
        sbs: Lane = 0.0, slip: Mask = false,
    }
);

/// The scratch space of the batched update.
struct Scratch {
    l: Lanes,
    /// The facet (index in the block) of each lane position.
    idx: [u8; BATCH],
    /// The facets that take the scalar update.
    o_idx: [u8; BATCH],
    list: [u8; BATCH],
}

impl Scratch {
    fn new() -> Self {
        Scratch {
            l: Lanes::new(),
            idx: [0; BATCH],
            o_idx: [0; BATCH],
            list: [0; BATCH],
        }
    }
}

/// Where a block reads the committed states and writes the new ones: `committed` and `out`,
/// or `out` alone updated in place (`committed` `None`). A block reads a facet's committed
/// state only before it writes that facet's new state, so the two give the same bits.
struct States<'a> {
    committed: Option<&'a [Ldpm2011State]>,
    out: &'a mut [Ldpm2011State],
    /// Facet of the call that is facet 0 of the current block.
    off: usize,
}

impl States<'_> {
    /// The committed state of facet `i` of the current block.
    #[inline(always)]
    fn old(&self, i: usize) -> Ldpm2011State {
        match self.committed {
            Some(c) => c[self.off + i],
            None => self.out[self.off + i],
        }
    }
    /// Writes the new state of facet `i` of the current block.
    #[inline(always)]
    fn set(&mut self, i: usize, s: Ldpm2011State) {
        self.out[self.off + i] = s;
    }
}

/// [`FacetLaw::update_many`] of [`Ldpm2011`]: blocks of [`BATCH`] facets in this thread's
/// scratch space. On x86-64 CPUs with AVX2 the same code is compiled a second time for AVX2
/// (four lanes per instruction instead of two) and chosen at run time; both use the same IEEE
/// operations (no fused multiply–add), so their results are the same bits.
pub(super) fn update_many(
    law: &Ldpm2011,
    infos: &[FacetInfo],
    committed: &[Ldpm2011State],
    strains: &[FacetStrain],
    out: &mut [Ldpm2011State],
) {
    let n = infos
        .len()
        .min(committed.len())
        .min(strains.len())
        .min(out.len());
    with_scratch(|sc| {
        let io = States {
            committed: Some(committed),
            out,
            off: 0,
        };
        dispatch(law, sc, n, infos, strains, io);
    });
}

/// [`FacetLaw::update_many_in_place`] of [`Ldpm2011`]: [`update_many`] with the new states
/// written over the committed ones.
pub(super) fn update_many_in_place(
    law: &Ldpm2011,
    infos: &[FacetInfo],
    strains: &[FacetStrain],
    states: &mut [Ldpm2011State],
) {
    let n = infos.len().min(strains.len()).min(states.len());
    with_scratch(|sc| {
        let io = States {
            committed: None,
            out: states,
            off: 0,
        };
        dispatch(law, sc, n, infos, strains, io);
    });
}

/// The blocks of one call, compiled for AVX2 where the CPU has it.
#[inline(always)]
fn dispatch(
    law: &Ldpm2011,
    sc: &mut Scratch,
    n: usize,
    infos: &[FacetInfo],
    strains: &[FacetStrain],
    io: States<'_>,
) {
    #[cfg(target_arch = "x86_64")]
    if std::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU supports AVX2, checked just above.
        unsafe { run_blocks_avx2(law, sc, n, infos, strains, io) };
        return;
    }
    run_blocks(law, sc, n, infos, strains, io);
}

/// Runs `f` with this thread's scratch space (a fresh one if it is taken).
fn with_scratch(mut f: impl FnMut(&mut Scratch)) {
    let mut f = Some(&mut f);
    let done = SCRATCH.try_with(|cell| match cell.try_borrow_mut() {
        Ok(mut sc) => {
            (f.take().expect("called once"))(&mut sc);
            true
        }
        Err(_) => false,
    });
    if done != Ok(true) {
        // Only if a law's `update` called `update_many` on this thread (Ldpm2011's does not),
        // or during the thread's teardown: a fresh scratch space.
        if let Some(f) = f.take() {
            f(&mut Box::new(Scratch::new()));
        }
    }
}

thread_local! {
    /// The scratch space of the batched update on this thread, allocated on first use and
    /// reused by every call (so a call on a few hundred facets does not pay for setting up
    /// ≈ 10⁵ bytes of lanes): every lane a block reads has been written by that block first, so
    /// what earlier calls left in it never reaches a result.
    static SCRATCH: std::cell::RefCell<Box<Scratch>> =
        std::cell::RefCell::new(Box::new(Scratch::new()));
}

/// [`run_blocks`] compiled with AVX2 enabled.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn run_blocks_avx2(
    law: &Ldpm2011,
    sc: &mut Scratch,
    n: usize,
    infos: &[FacetInfo],
    strains: &[FacetStrain],
    io: States<'_>,
) {
    run_blocks(law, sc, n, infos, strains, io);
}

/// The blocks `0..n` of one batched call in the scratch space `sc`.
#[inline(always)]
fn run_blocks(
    law: &Ldpm2011,
    sc: &mut Scratch,
    n: usize,
    infos: &[FacetInfo],
    strains: &[FacetStrain],
    mut io: States<'_>,
) {
    let mut start = 0;
    while start < n {
        let end = n.min(start + BATCH);
        io.off = start;
        law.update_block(sc, &infos[start..end], &strains[start..end], &mut io);
        start = end;
    }
}

impl Ldpm2011 {
    /// One block (≤ [`BATCH`] facets) of [`FacetLaw::update_many`].
    #[inline(always)]
    fn update_block(
        &self,
        sc: &mut Scratch,
        infos: &[FacetInfo],
        strains: &[FacetStrain],
        io: &mut States<'_>,
    ) {
        let n = infos.len().min(strains.len()).min(BATCH);
        if self.p.elastic_only {
            for i in 0..n {
                let c = io.old(i);
                io.set(i, self.update(&infos[i], &c, &strains[i]));
            }
            return;
        }
        let a = self.p.alpha;
        let band = self.v.crossing_band;
        let delta = band * self.p.sigma_t * self.inv_e0;
        let long_from = if self.v.long_facet_guard {
            self.v.guard_chi * self.p.l_t
        } else {
            f64::INFINITY
        };
        // Classification (the conditions of `update`'s branches) and gathering in one pass:
        // a facet's inputs go to the next tension position (from the front) or the next
        // compression position (from the back); a facet of neither class writes into the
        // next tension position without taking it.
        let (mut nt, mut nc, mut no) = (0, 0, 0);
        let Scratch { l, idx, o_idx, .. } = sc;
        for i in 0..n {
            let c = &io.old(i);
            let s = &strains[i];
            let e = s.e;
            let ell = infos[i].length;
            let blend = band > 0.0 && matches!(c.regime, Regime::Compression { .. });
            let t2 = e[1] * e[1] + e[2] * e[2];
            let is_t = (e[0] > 0.0)
                & !(blend & (e[0] < delta))
                & (e[0] * e[0] + a * t2 != 0.0)
                & (ell < long_from);
            let split = self.v.split_at_crossing & (c.e[0] > 0.0) & !blend;
            let zero = !self.v.no_zero_strain_shortcut & (e[0] == 0.0) & (t2 == 0.0);
            let is_c = (e[0] <= 0.0) & !split & !zero;
            // nt + nc ≤ i < BATCH, so the two ends never meet.
            let j = if is_c { BATCH - 1 - nc } else { nt };
            idx[j] = i as u8;
            o_idx[no] = i as u8;
            l.ell[j] = ell;
            [l.en[j], l.em[j], l.el[j]] = e;
            l.e_n_max[j] = c.e_n_max;
            l.e_t_max[j] = c.e_t_max;
            if is_t {
                l.damage[j] = c.damage;
                [l.eps_old[j], l.sig_old[j]] = self.eff_old(c);
            } else {
                l.e_v[j] = s.e_v;
                [l.eno[j], l.emo[j], l.elo[j]] = c.e;
                [l.sno[j], l.smo[j], l.slo[j]] = c.sigma;
            }
            nt += is_t as usize;
            nc += is_c as usize;
            no += !(is_t | is_c) as usize;
        }
        for &i in &o_idx[..no] {
            let i = i as usize;
            let c = io.old(i);
            io.set(i, self.update(&infos[i], &c, &strains[i]));
        }
        if nt > 0 {
            self.tension_lanes(sc, nt.min(BATCH), strains, io);
        }
        if nc > 0 {
            self.compression_lanes(sc, BATCH - nc.min(BATCH), strains, io);
        }
    }

    /// The new state of the facet at lane position `j` (committed state `c`, new strain `s`,
    /// 1/E_Nc of the step `inv_enc`): strain, traction, history maxima and dissipated energy
    /// from the lanes; damage, regime and the (ε, σ̂) cache as committed (the tension lanes
    /// replace them).
    #[inline(always)]
    fn lane_state(
        &self,
        l: &Lanes,
        j: usize,
        c: &Ldpm2011State,
        s: &FacetStrain,
        inv_enc: f64,
    ) -> Ldpm2011State {
        let sigma = [l.sn[j], l.sm[j], l.sl[j]];
        Ldpm2011State {
            e: s.e,
            e_v: s.e_v,
            sigma,
            e_n_max: l.n_max[j],
            e_t_max: l.t_max[j],
            dissipated: self.dissipation(l.ell[j], c.dissipated, c.e, c.sigma, s.e, sigma, inv_enc),
            ..*c
        }
    }

    /// The tension positions `0..nt` of a block: strength, softening (compacted), finish,
    /// scatter.
    #[inline(always)]
    fn tension_lanes(
        &self,
        sc: &mut Scratch,
        nt: usize,
        strains: &[FacetStrain],
        io: &mut States<'_>,
    ) {
        let Scratch { l, idx, list, .. } = sc;
        // Strength stage, every lane.
        for j in 0..nt {
            let r = self.tension_strength(&TensionIn {
                e: [l.en[j], l.em[j], l.el[j]],
                e_n_max: l.e_n_max[j],
                e_t_max: l.e_t_max[j],
                damage: l.damage[j],
                eps_old: l.eps_old[j],
                sig_old: l.sig_old[j],
                st: self.p.sigma_t,
                faq2: self.four_alpha_q2,
            });
            l.et[j] = r.et;
            l.n_max[j] = r.e_n_max;
            l.t_max[j] = r.e_t_max;
            l.eps[j] = r.eps;
            l.inv_eps[j] = r.inv_eps;
            l.d[j] = r.d;
            l.s0[j] = r.s0;
            l.eps0[j] = r.eps0;
            l.emax2[j] = r.emax2;
            l.soft[j] = r.soft;
            l.ratio[j] = 1.0;
            l.emax[j] = 0.0;
        }
        // Softening stage, the softening lanes only (H_t in `tensile_constants`' short form:
        // every edge here is shorter than the guard length).
        let ns = compact(&l.soft[..nt], list).min(BATCH);
        for (k, &j) in list[..ns].iter().enumerate() {
            let j = j as usize;
            l.b_en[k] = l.en[j];
            l.b_ell[k] = l.ell[j];
            l.b_et[k] = l.et[j];
            l.b_d[k] = l.d[j];
            l.b_inv_eps[k] = l.inv_eps[j];
            l.b_eps0[k] = l.eps0[j];
            l.b_emax2[k] = l.emax2[j];
        }
        for k in 0..ns {
            let ht = 2.0 * self.p.e0 * l.b_ell[k] / (self.p.l_t - l.b_ell[k]);
            let st = TensionStrength {
                et: l.b_et[k],
                d: l.b_d[k],
                inv_eps: l.b_inv_eps[k],
                eps0: l.b_eps0[k],
                emax2: l.b_emax2[k],
                ..TensionStrength::default()
            };
            (l.b_ratio[k], l.b_emax[k]) =
                self.tension_softening(l.b_en[k], ht, self.inv_two_sigma_t, &st);
        }
        for (k, &j) in list[..ns].iter().enumerate() {
            l.ratio[j as usize] = l.b_ratio[k];
            l.emax[j as usize] = l.b_emax[k];
        }
        // Finish stage, every lane.
        for j in 0..nt {
            let e = [l.en[j], l.em[j], l.el[j]];
            let x = TensionIn {
                e,
                damage: l.damage[j],
                eps_old: l.eps_old[j],
                sig_old: l.sig_old[j],
                ..TensionIn::default()
            };
            let s = TensionStrength {
                eps: l.eps[j],
                inv_eps: l.inv_eps[j],
                s0: l.s0[j],
                ..TensionStrength::default()
            };
            let o = self.tension_finish(&x, &s, l.ratio[j], l.emax[j]);
            [l.sn[j], l.sm[j], l.sl[j]] = o.sigma;
            l.new_damage[j] = o.damage;
            l.sg[j] = o.sg;
            l.trial[j] = o.trial;
            l.sbt[j] = o.sbt;
        }
        for (j, &i) in idx[..nt].iter().enumerate() {
            let i = i as usize;
            let mut st = self.lane_state(l, j, &io.old(i), &strains[i], self.inv_e0);
            st.damage = l.new_damage[j];
            st.regime = super::tension_regime(l.sg[j], l.trial[j], l.sbt[j]);
            st.eff = [l.eps[j], l.sg[j]];
            io.set(i, st);
        }
    }

    /// The compression/friction positions `cs..BATCH` of a block: trial, cap (compacted),
    /// frictional boundary (compacted), return, scatter.
    #[inline(always)]
    fn compression_lanes(
        &self,
        sc: &mut Scratch,
        cs: usize,
        strains: &[FacetStrain],
        io: &mut States<'_>,
    ) {
        let Scratch { l, idx, list, .. } = sc;
        // Trial stage, every lane.
        for j in cs..BATCH {
            let r = self.compression_trial(&CompressionIn {
                e: [l.en[j], l.em[j], l.el[j]],
                e_old: [l.eno[j], l.emo[j], l.elo[j]],
                s_old: [l.sno[j], l.smo[j], l.slo[j]],
                e_n_max: l.e_n_max[j],
                e_t_max: l.e_t_max[j],
            });
            l.n_max[j] = r.e_n_max;
            l.t_max[j] = r.e_t_max;
            l.inv_enc[j] = r.inv_enc;
            l.trial_n[j] = r.trial_n;
            l.beyond[j] = r.beyond;
            l.tm[j] = r.tm;
            l.tl[j] = r.tl;
            l.tt[j] = r.tt;
            l.sn[j] = r.trial_n.min(0.0);
            l.cap[j] = false;
            l.sbs[j] = self.sigma_s;
        }
        // Cap stage, the lanes below −σ_c0 only (`list` holds offsets from `cs`).
        let nb = compact(&l.beyond[cs..BATCH], list).min(BATCH);
        for (k, &j) in list[..nb].iter().enumerate() {
            let j = cs + j as usize;
            l.k_en[k] = l.en[j];
            l.k_ev[k] = l.e_v[j];
            l.k_tr[k] = l.trial_n[j];
        }
        for k in 0..nb {
            (l.k_sn[k], l.k_cap[k]) = self.compression_cap(l.k_en[k], l.k_ev[k], l.k_tr[k]);
        }
        for (k, &j) in list[..nb].iter().enumerate() {
            let j = cs + j as usize;
            l.sn[j] = l.k_sn[k];
            l.cap[j] = l.k_cap[k];
        }
        // Frictional boundary stage, the lanes that need it only.
        for j in cs..BATCH {
            l.s_nf[j] = self.friction_sigma_n(l.sn[j], l.sno[j]);
            l.need[j] = self.needs_friction_boundary(l.tt[j], l.s_nf[j]);
        }
        let nf = compact(&l.need[cs..BATCH], list).min(BATCH);
        for (k, &j) in list[..nf].iter().enumerate() {
            let j = cs + j as usize;
            l.f_snf[k] = l.s_nf[j];
            l.f_nmax[k] = l.n_max[j];
            l.f_tmax[k] = l.t_max[j];
        }
        for k in 0..nf {
            l.f_sbs[k] = self
                .friction_boundary(l.f_snf[k], l.f_nmax[k], l.f_tmax[k])
                .0;
        }
        for (k, &j) in list[..nf].iter().enumerate() {
            l.sbs[cs + j as usize] = l.f_sbs[k];
        }
        // Return stage, every lane.
        for j in cs..BATCH {
            let trial = CompressionTrial {
                tm: l.tm[j],
                tl: l.tl[j],
                tt: l.tt[j],
                ..CompressionTrial::default()
            };
            let (m, t, s) = self.friction_return(&trial, l.sbs[j]);
            l.sm[j] = m;
            l.sl[j] = t;
            l.slip[j] = s;
        }
        for (j, &i) in idx.iter().enumerate().skip(cs) {
            let i = i as usize;
            let mut st = self.lane_state(l, j, &io.old(i), &strains[i], l.inv_enc[j]);
            st.regime = Regime::Compression {
                cap: l.cap[j],
                slip: l.slip[j],
            };
            io.set(i, st);
        }
    }
}
