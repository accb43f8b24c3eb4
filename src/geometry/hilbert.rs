//! Spatially coherent point orders for incremental insertion: 3D Hilbert keys and a
//! biased randomized insertion order (BRIO) built on them.
//!
//! The Hilbert key follows J. Skilling, "Programming the Hilbert curve" (AIP Conf. Proc. 707,
//! 2004): coordinates quantized to `BITS` bits, transformed to the "transpose" form, then
//! bit-interleaved. Everything is deterministic (no platform-dependent randomness).

/// Bits per axis of the quantized coordinates (3 × 21 = 63-bit keys).
const BITS: u32 = 21;

/// Hilbert key of quantized coordinates `x` (each `< 2^BITS`).
fn hilbert_key(mut x: [u32; 3]) -> u64 {
    let m = 1u32 << (BITS - 1);
    // Inverse undo.
    let mut q = m;
    while q > 1 {
        let p = q - 1;
        for i in 0..3 {
            if x[i] & q != 0 {
                x[0] ^= p;
            } else {
                let t = (x[0] ^ x[i]) & p;
                x[0] ^= t;
                x[i] ^= t;
            }
        }
        q >>= 1;
    }
    // Gray encode.
    x[1] ^= x[0];
    x[2] ^= x[1];
    let mut t = 0u32;
    q = m;
    while q > 1 {
        if x[2] & q != 0 {
            t ^= q - 1;
        }
        q >>= 1;
    }
    for xi in x.iter_mut() {
        *xi ^= t;
    }
    // Interleave, most significant bit first.
    let mut key = 0u64;
    for b in (0..BITS).rev() {
        for xi in x.iter() {
            key = (key << 1) | u64::from((xi >> b) & 1);
        }
    }
    key
}

/// Hilbert keys of `points` (mm) quantized over their common bounding box.
///
/// Non-finite coordinates are the caller's business (they are rejected before this is called).
pub fn hilbert_keys(points: &[[f64; 3]]) -> Vec<u64> {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for p in points {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    // One common scale keeps the curve isotropic.
    let ext = (0..3).map(|k| hi[k] - lo[k]).fold(0.0f64, f64::max);
    let scale = if ext > 0.0 {
        ((1u64 << BITS) - 1) as f64 / ext
    } else {
        0.0
    };
    points
        .iter()
        .map(|p| {
            let mut q = [0u32; 3];
            for k in 0..3 {
                let v = ((p[k] - lo[k]) * scale).floor();
                q[k] = v.clamp(0.0, ((1u64 << BITS) - 1) as f64) as u32;
            }
            hilbert_key(q)
        })
        .collect()
}

/// Indices of `points` sorted along the Hilbert curve (ties broken by index: deterministic).
pub fn hilbert_order(points: &[[f64; 3]]) -> Vec<u32> {
    let keys = hilbert_keys(points);
    let mut idx: Vec<u32> = (0..points.len() as u32).collect();
    idx.sort_unstable_by_key(|&i| (keys[i as usize], i));
    idx
}

/// SplitMix64 step: a deterministic hash used for the BRIO round assignment.
#[inline]
fn splitmix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// Biased randomized insertion order (Amenta, Choi, Rote 2003): each point falls in the last round
/// with probability 1/2, the one before with 1/4, ... (deterministic hash of its index); rounds are
/// inserted first to last and each round is sorted along the Hilbert curve. Rounds with fewer than
/// `min_round` points are merged into the next one.
pub fn brio_order(points: &[[f64; 3]], min_round: usize) -> Vec<u32> {
    let n = points.len();
    let keys = hilbert_keys(points);
    // Round 0 is the *last* round (half the points); higher rounds are inserted earlier.
    let mut max_round = 0u32;
    let mut round = Vec::with_capacity(n);
    for i in 0..n {
        let h = splitmix(i as u64 ^ 0x6C64_706D_6272_696F);
        let r = h.trailing_ones().min(40);
        max_round = max_round.max(r);
        round.push(r);
    }
    // Merge tiny early rounds: cumulative count from the earliest round.
    let mut counts = vec![0usize; max_round as usize + 1];
    for &r in &round {
        counts[r as usize] += 1;
    }
    let mut remap = vec![0u32; max_round as usize + 1];
    let mut acc = 0usize;
    let mut label = max_round;
    for r in (0..=max_round).rev() {
        remap[r as usize] = label;
        acc += counts[r as usize];
        if acc >= min_round {
            acc = 0;
            label = r.saturating_sub(1);
        }
    }
    let mut idx: Vec<u32> = (0..n as u32).collect();
    idx.sort_unstable_by_key(|&i| {
        (
            std::cmp::Reverse(remap[round[i as usize] as usize]),
            keys[i as usize],
            i,
        )
    });
    idx
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hilbert_curve_is_continuous_on_a_grid() {
        // On a 2^k grid, consecutive Hilbert keys are face neighbours (unit steps).
        let bits = 3u32; // 8³ cells
        let n = 1u32 << bits;
        let mut cells = Vec::new();
        for i in 0..n {
            for j in 0..n {
                for k in 0..n {
                    // Place in the top bits so the 21-bit key is a scaled copy of the 3-bit one.
                    let s = BITS - bits;
                    cells.push(([i, j, k], hilbert_key([i << s, j << s, k << s])));
                }
            }
        }
        cells.sort_by_key(|c| c.1);
        for w in cells.windows(2) {
            let d: u32 = (0..3).map(|a| w[0].0[a].abs_diff(w[1].0[a])).sum();
            assert_eq!(d, 1, "{:?} -> {:?}", w[0].0, w[1].0);
        }
    }

    #[test]
    fn orders_are_permutations() {
        let pts: Vec<[f64; 3]> = (0..1000)
            .map(|i| {
                let h = splitmix(i);
                [
                    (h & 0xffff) as f64,
                    ((h >> 16) & 0xffff) as f64,
                    ((h >> 32) & 0xffff) as f64,
                ]
            })
            .collect();
        for ord in [hilbert_order(&pts), brio_order(&pts, 64)] {
            let mut s = ord.clone();
            s.sort_unstable();
            assert_eq!(s, (0..1000).collect::<Vec<u32>>());
        }
    }
}
