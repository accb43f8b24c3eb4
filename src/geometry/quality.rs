//! Mesh-quality figures of a node set: the closest pair of nodes (the figure that bounds the
//! stable explicit step from below, formulation §7.1, and that boundary recovery must not
//! shrink).

use std::collections::HashMap;

use crate::math::Vec3;

/// The closest pair of distinct nodes: `(distance mm, i, j)` with `i < j`, or `None` for fewer
/// than two points. Exact (every pair closer than the final grid cell is visited), and
/// deterministic: ties are broken by the smaller `(i, j)`.
pub fn min_node_distance(points: &[Vec3]) -> Option<(f64, usize, usize)> {
    if points.len() < 2 {
        return None;
    }
    let (lo, hi) = crate::math::bounding_box(points);
    let ext = hi - lo;
    let vol = ext.x.max(1e-300) * ext.y.max(1e-300) * ext.z.max(1e-300);
    // Start at half the mean spacing; double until some pair lies within one cell.
    let mut cell = 0.5 * (vol / points.len() as f64).cbrt();
    cell = cell.max(1e-6 * ext.norm());
    if !(cell.is_finite() && cell > 0.0) {
        cell = 1.0;
    }
    loop {
        if let Some(best) = closest_within(points, &lo, cell) {
            return Some(best);
        }
        cell *= 2.0;
    }
}

/// The closest pair among pairs closer than `cell`, by a uniform grid of that cell size.
fn closest_within(points: &[Vec3], lo: &Vec3, cell: f64) -> Option<(f64, usize, usize)> {
    let key = |p: &Vec3| {
        (
            ((p.x - lo.x) / cell).floor() as i64,
            ((p.y - lo.y) / cell).floor() as i64,
            ((p.z - lo.z) / cell).floor() as i64,
        )
    };
    let mut grid: HashMap<(i64, i64, i64), Vec<usize>> = HashMap::new();
    for (i, p) in points.iter().enumerate() {
        grid.entry(key(p)).or_default().push(i);
    }
    let mut best: Option<(f64, usize, usize)> = None;
    let c2 = cell * cell;
    for (i, p) in points.iter().enumerate() {
        let (a, b, c) = key(p);
        for da in -1..=1 {
            for db in -1..=1 {
                for dc in -1..=1 {
                    let Some(list) = grid.get(&(a + da, b + db, c + dc)) else {
                        continue;
                    };
                    for &j in list {
                        if j <= i {
                            continue;
                        }
                        let d2 = (points[j] - p).norm_squared();
                        if d2 > c2 {
                            continue;
                        }
                        let better = match best {
                            None => true,
                            Some((b2, bi, bj)) => d2 < b2 || (d2 == b2 && (i, j) < (bi, bj)),
                        };
                        if better {
                            best = Some((d2, i, j));
                        }
                    }
                }
            }
        }
    }
    best.map(|(d2, i, j)| (d2.sqrt(), i, j))
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn brute(points: &[Vec3]) -> f64 {
        let mut d = f64::INFINITY;
        for i in 0..points.len() {
            for j in i + 1..points.len() {
                d = d.min((points[i] - points[j]).norm());
            }
        }
        d
    }

    #[test]
    fn two_points_and_a_lattice() {
        let p = [Vec3::new(0.0, 0.0, 0.0), Vec3::new(3.0, 4.0, 0.0)];
        assert_eq!(min_node_distance(&p), Some((5.0, 0, 1)));
        assert_eq!(min_node_distance(&p[..1]), None);
        // A 5×5×5 lattice of spacing 2 with one point moved 0.5 towards its neighbour.
        let mut pts: Vec<Vec3> = (0..125)
            .map(|k| Vec3::new((k % 5) as f64, ((k / 5) % 5) as f64, (k / 25) as f64) * 2.0)
            .collect();
        pts[62].x += 0.5;
        let (d, i, j) = min_node_distance(&pts).unwrap();
        assert!((d - 1.5).abs() < 1e-12, "{d}");
        assert_eq!((i, j), (62, 63));
    }

    proptest! {
        #[test]
        fn equals_brute_force(raw in prop::collection::vec((0.0..100.0f64, 0.0..10.0f64, 0.0..1.0f64), 2..60)) {
            let pts: Vec<Vec3> = raw.iter().map(|&(x, y, z)| Vec3::new(x, y, z)).collect();
            let (d, _, _) = min_node_distance(&pts).unwrap();
            prop_assert!((d - brute(&pts)).abs() <= 1e-12 * (1.0 + d));
        }
    }
}
