//! Specimens given by a closed triangle mesh, read from STL (ASCII or binary) or OBJ.
//!
//! The readers are hand-written and report the file and line of any error. Vertices with
//! bit-identical coordinates are merged (STL stores every triangle's corners separately). The
//! mesh must then be closed (every edge shared by exactly two triangles), manifold (never more
//! than two) and consistently oriented (the two triangles at an edge traverse it in opposite
//! directions); an inward-oriented mesh (negative volume) is flipped. Every vertex must join a
//! single fan of triangles, and no two triangles without a common vertex may cross or touch
//! (exact predicates; coplanar overlaps are not detected). Inside tests and distances
//! use parry3d-f64 (angle-weighted pseudo-normals), behind `parry_adapter`.
//!
//! Surface nodes (§2.5): feature edges are the mesh edges whose dihedral angle (between the two
//! triangle normals) exceeds [`MeshOptions::feature_angle_deg`] (default 30°). Feature edges are
//! chained into polylines between corners (vertices where the number of feature edges is not 2,
//! or where the chain turns by more than the same angle); faces are the smooth regions between
//! feature edges.

use super::parry_adapter::ParryMesh;
use super::surface::{self, uniform, Curve, Edge, Face, Features};
use super::Domain;
use crate::error::{Error, Result};
use crate::math::Vec3;
use rand::rngs::ChaCha8Rng;
use std::collections::{BTreeMap, HashMap};
use std::path::{Path, PathBuf};

/// Options of a mesh specimen.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MeshOptions {
    /// Dihedral angle (degrees) above which a mesh edge is a sharp feature edge (default 30).
    pub feature_angle_deg: f64,
}

impl Default for MeshOptions {
    fn default() -> Self {
        Self {
            feature_angle_deg: 30.0,
        }
    }
}

/// A specimen bounded by a closed, consistently oriented triangle mesh (mm).
#[derive(Debug)]
pub struct MeshDomain {
    vertices: Vec<Vec3>,
    triangles: Vec<[u32; 3]>,
    volume: f64,
    area: f64,
    aabb: (Vec3, Vec3),
    options: MeshOptions,
    parry: ParryMesh,
}

impl MeshDomain {
    /// Reads an STL (ASCII or binary) or OBJ file, chosen by extension, with default options.
    pub fn from_file(path: &Path) -> Result<Self> {
        Self::from_file_with(path, MeshOptions::default())
    }

    /// Reads an STL or OBJ file with the given options.
    pub fn from_file_with(path: &Path, options: MeshOptions) -> Result<Self> {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(|e| e.to_ascii_lowercase());
        let soup = match ext.as_deref() {
            Some("stl") => read_stl(path)?,
            Some("obj") => read_obj(path)?,
            _ => {
                return Err(Error::Invalid(format!(
                    "{}: unknown mesh format (expected a .stl or .obj file)",
                    path.display()
                )))
            }
        };
        Self::build(soup, options, Some(path))
    }

    /// Builds a mesh specimen from vertices (mm) and triangles (vertex indices), validated as
    /// described in the module docs.
    pub fn from_triangles(
        vertices: Vec<Vec3>,
        triangles: Vec<[u32; 3]>,
        options: MeshOptions,
    ) -> Result<Self> {
        let lines = vec![0; triangles.len()];
        Self::build(
            Soup {
                vertices,
                triangles,
                lines,
            },
            options,
            None,
        )
    }

    /// The (welded, outward-oriented) vertices, mm.
    pub fn vertices(&self) -> &[Vec3] {
        &self.vertices
    }

    /// The triangles (indices into [`MeshDomain::vertices`]), outward oriented.
    pub fn triangles(&self) -> &[[u32; 3]] {
        &self.triangles
    }

    fn build(soup: Soup, options: MeshOptions, path: Option<&Path>) -> Result<Self> {
        let where_ = |t: usize| -> String {
            let mut s = String::new();
            if let Some(p) = path {
                s.push_str(&format!("{}: ", p.display()));
            }
            s.push_str(&format!("triangle {t}"));
            if soup.lines.get(t).copied().unwrap_or(0) > 0 {
                s.push_str(&format!(" (line {})", soup.lines[t]));
            }
            s
        };
        let fname = path
            .map(|p| format!("{}: ", p.display()))
            .unwrap_or_default();
        if !(options.feature_angle_deg.is_finite()
            && options.feature_angle_deg > 0.0
            && options.feature_angle_deg < 180.0)
        {
            return Err(Error::param(
                "feature angle",
                options.feature_angle_deg,
                "must be in (0, 180) degrees",
            ));
        }
        let Soup {
            vertices,
            mut triangles,
            ..
        } = soup;
        if triangles.len() < 4 {
            return Err(Error::Geometry(format!(
                "{fname}a closed mesh needs at least 4 triangles, got {}",
                triangles.len()
            )));
        }
        if let Some(p) = vertices.iter().find(|p| !p.iter().all(|c| c.is_finite())) {
            return Err(Error::Geometry(format!(
                "{fname}non-finite vertex coordinate {p:?}"
            )));
        }
        let (lo, hi) = crate::math::bounding_box(&vertices);
        let diag2 = (hi - lo).norm_squared();
        for (t, tri) in triangles.iter().enumerate() {
            if tri.iter().any(|&i| i as usize >= vertices.len()) {
                return Err(Error::Geometry(format!(
                    "{}: vertex index out of range",
                    where_(t)
                )));
            }
            let [a, b, c] = tri.map(|i| vertices[i as usize]);
            if tri[0] == tri[1]
                || tri[1] == tri[2]
                || tri[0] == tri[2]
                || (b - a).cross(&(c - a)).norm_squared() <= 1e-24 * diag2 * diag2
            {
                return Err(Error::Geometry(format!(
                    "{}: degenerate triangle (repeated vertex or zero area)",
                    where_(t)
                )));
            }
        }
        // Edge incidence, in sorted order.
        let mut edges: BTreeMap<(u32, u32), Vec<(usize, bool)>> = BTreeMap::new();
        for (t, tri) in triangles.iter().enumerate() {
            for k in 0..3 {
                let (a, b) = (tri[k], tri[(k + 1) % 3]);
                edges
                    .entry((a.min(b), a.max(b)))
                    .or_default()
                    .push((t, a < b));
            }
        }
        for (&(a, b), inc) in &edges {
            let (pa, pb) = (vertices[a as usize], vertices[b as usize]);
            match inc.len() {
                1 => {
                    return Err(Error::Geometry(format!(
                        "open mesh: {}: edge ({}, {}, {})-({}, {}, {}) belongs to a single triangle",
                        where_(inc[0].0),
                        pa.x, pa.y, pa.z, pb.x, pb.y, pb.z
                    )))
                }
                2 => {
                    if inc[0].1 == inc[1].1 {
                        return Err(Error::Geometry(format!(
                            "inconsistently oriented mesh: {} and {} traverse edge ({}, {}, {})-({}, {}, {}) in the same direction",
                            where_(inc[0].0),
                            where_(inc[1].0),
                            pa.x, pa.y, pa.z, pb.x, pb.y, pb.z
                        )));
                    }
                }
                n => {
                    return Err(Error::Geometry(format!(
                        "non-manifold mesh: {fname}edge ({}, {}, {})-({}, {}, {}) is shared by {n} triangles",
                        pa.x, pa.y, pa.z, pb.x, pb.y, pb.z
                    )))
                }
            }
        }
        super::mesh_check::check(&vertices, &triangles, &where_, &fname)?;
        let signed: f64 = triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| vertices[i as usize]);
                a.dot(&b.cross(&c)) / 6.0
            })
            .sum();
        if signed.abs() <= 1e-12 * diag2 * diag2.sqrt() {
            return Err(Error::Geometry(format!(
                "{fname}the mesh encloses no volume"
            )));
        }
        if signed < 0.0 {
            for t in &mut triangles {
                t.swap(1, 2);
            }
        }
        let area = triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| vertices[i as usize]);
                0.5 * (b - a).cross(&(c - a)).norm()
            })
            .sum();
        let parry = ParryMesh::new(&vertices, &triangles)?;
        Ok(Self {
            vertices,
            triangles,
            volume: signed.abs(),
            area,
            aabb: (lo, hi),
            options,
            parry,
        })
    }

    fn tri(&self, t: usize) -> [Vec3; 3] {
        self.triangles[t].map(|i| self.vertices[i as usize])
    }

    /// The image across a thin gap of a point `p` of triangle `t` (see [`surface::Face`]'s
    /// `mirror`): the ray from `p` along the outward normal leaves the specimen; when it hits a
    /// triangle within `h` (mm) that faces it (normals within 25° of opposite), the hit point.
    fn image(&self, p: &Vec3, n: &Vec3, h: f64) -> Option<(Vec3, usize)> {
        let scale = (self.aabb.1 - self.aabb.0).norm();
        let eps = 1e-9 * scale;
        let o = p + n * eps;
        let (toi, t) = self.parry.ray_hit(&o, n, h)?;
        let [a, b, c] = self.tri(t);
        let nh = (b - a).cross(&(c - a)).normalize();
        (nh.dot(n) < -0.9).then(|| (o + n * toi, t))
    }

    /// Unit outward normals of the triangles.
    fn normals(&self) -> Vec<Vec3> {
        (0..self.triangles.len())
            .map(|t| {
                let [a, b, c] = self.tri(t);
                (b - a).cross(&(c - a)).normalize()
            })
            .collect()
    }

    /// The triangles of each edge `(low id, high id)`, in sorted edge order (two per edge: the
    /// mesh is checked closed and manifold on construction).
    fn edge_triangles(&self) -> BTreeMap<(u32, u32), Vec<usize>> {
        let mut edges: BTreeMap<(u32, u32), Vec<usize>> = BTreeMap::new();
        for (t, tri) in self.triangles.iter().enumerate() {
            for k in 0..3 {
                let (a, b) = (tri[k], tri[(k + 1) % 3]);
                edges.entry((a.min(b), a.max(b))).or_default().push(t);
            }
        }
        edges
    }

    fn features(&self, h: f64) -> Features<'_> {
        let nt = self.triangles.len();
        let normals = self.normals();
        let cos_lim = libm::cos(self.options.feature_angle_deg.to_radians());
        let edges = self.edge_triangles();
        // Feature edges and smooth adjacency.
        let mut fedges: Vec<((u32, u32), [usize; 2])> = Vec::new();
        let mut adj: Vec<Vec<usize>> = vec![Vec::new(); nt];
        for (&e, ts) in &edges {
            let (t0, t1) = (ts[0], ts[1]);
            if normals[t0].dot(&normals[t1]) < cos_lim {
                fedges.push((e, [t0, t1]));
            } else {
                adj[t0].push(t1);
                adj[t1].push(t0);
            }
        }
        // Regions (smooth faces) by flood fill from the lowest unassigned triangle.
        let mut region = vec![usize::MAX; nt];
        let mut n_regions = 0;
        for s in 0..nt {
            if region[s] != usize::MAX {
                continue;
            }
            let mut stack = vec![s];
            region[s] = n_regions;
            while let Some(t) = stack.pop() {
                for &u in &adj[t] {
                    if region[u] == usize::MAX {
                        region[u] = n_regions;
                        stack.push(u);
                    }
                }
            }
            n_regions += 1;
        }
        // Vertex → incident feature edges (sorted by construction).
        let nv = self.vertices.len();
        let mut vf: Vec<Vec<usize>> = vec![Vec::new(); nv];
        for (i, ((a, b), _)) in fedges.iter().enumerate() {
            vf[*a as usize].push(i);
            vf[*b as usize].push(i);
        }
        let other = |i: usize, v: usize| -> usize {
            let (a, b) = fedges[i].0;
            if a as usize == v {
                b as usize
            } else {
                a as usize
            }
        };
        let mut f = Features::default();
        let mut corner_of = vec![usize::MAX; nv];
        for v in 0..nv {
            let deg = vf[v].len();
            let sharp_turn = deg == 2 && {
                let p = self.vertices[v];
                let d1 = (p - self.vertices[other(vf[v][0], v)]).normalize();
                let d2 = (self.vertices[other(vf[v][1], v)] - p).normalize();
                d1.dot(&d2) < cos_lim
            };
            if (deg > 0 && deg != 2) || sharp_turn {
                corner_of[v] = f.corners.len();
                f.corners.push(self.vertices[v]);
            }
        }
        // Chains of feature edges.
        let mut chain_of = vec![usize::MAX; fedges.len()];
        let walk = |start: usize,
                    first: usize,
                    f: &mut Features<'_>,
                    chain_of: &mut Vec<usize>,
                    closed: bool| {
            let id = f.edges.len();
            let mut pts = vec![self.vertices[start]];
            let (mut cur, mut e) = (start, first);
            loop {
                chain_of[e] = id;
                let next = other(e, cur);
                pts.push(self.vertices[next]);
                if corner_of[next] != usize::MAX || next == start {
                    cur = next;
                    break;
                }
                match vf[next].iter().find(|&&x| chain_of[x] == usize::MAX) {
                    Some(&x) => {
                        cur = next;
                        e = x;
                    }
                    None => {
                        cur = next;
                        break;
                    }
                }
            }
            let ends = if closed {
                None
            } else {
                Some((corner_of[start], corner_of[cur]))
            };
            f.edges.push(Edge {
                curve: Curve::polyline(pts),
                ends,
                nodes: None,
            });
        };
        for v in 0..nv {
            if corner_of[v] == usize::MAX {
                continue;
            }
            for &e in &vf[v] {
                if chain_of[e] == usize::MAX {
                    walk(v, e, &mut f, &mut chain_of, false);
                }
            }
        }
        for e in 0..fedges.len() {
            if chain_of[e] == usize::MAX {
                let start = fedges[e].0 .0 as usize;
                walk(start, e, &mut f, &mut chain_of, true);
            }
        }
        // Faces: one per region, bounded by the chains its feature edges belong to.
        let mut tris: Vec<Vec<usize>> = vec![Vec::new(); n_regions];
        for t in 0..nt {
            tris[region[t]].push(t);
        }
        // Thin regions: some triangle centroid has an image across a gap narrower than h.
        let thin: Vec<bool> = tris
            .iter()
            .map(|list| {
                list.iter().any(|&t| {
                    let [a, b, c] = self.tri(t);
                    self.image(&((a + b + c) / 3.0), &normals[t], h).is_some()
                })
            })
            .collect();
        let region = std::rc::Rc::new(region);
        let normals = std::rc::Rc::new(normals);
        let mut bounds: Vec<Vec<usize>> = vec![Vec::new(); n_regions];
        for (i, (_, ts)) in fedges.iter().enumerate() {
            for &t in ts {
                bounds[region[t]].push(chain_of[i]);
            }
        }
        for r in 0..n_regions {
            let mut b = std::mem::take(&mut bounds[r]);
            b.sort_unstable();
            b.dedup();
            let list = std::mem::take(&mut tris[r]);
            let mut cum = Vec::with_capacity(list.len());
            let mut total = 0.0;
            for &t in &list {
                let [a, bb, c] = self.tri(t);
                total += 0.5 * (bb - a).cross(&(c - a)).norm();
                cum.push(total);
            }
            f.faces.push(Face {
                area: total,
                edges: b,
                neighbours: Vec::new(),
                sample: Box::new(move |rng| {
                    let x = uniform(rng, 0.0, total);
                    let k = cum.partition_point(|&c| c <= x).min(list.len() - 1);
                    let [a, bb, c] = self.tri(list[k]);
                    let r1 = uniform(rng, 0.0, 1.0).sqrt();
                    let r2 = uniform(rng, 0.0, 1.0);
                    Some(a * (1.0 - r1) + bb * (r1 * (1.0 - r2)) + c * (r1 * r2))
                }),
                fixed: None,
                mirror: thin[r].then(|| {
                    let (region, normals) = (region.clone(), normals.clone());
                    Box::new(move |p: &Vec3| {
                        let t = self.parry.nearest_triangle(p)?;
                        let (q, u) = self.image(p, &normals[t], h)?;
                        Some((q, region[u]))
                    }) as surface::Mirror<'_>
                }),
            });
        }
        f
    }
}

impl Domain for MeshDomain {
    fn name(&self) -> &str {
        "mesh"
    }
    fn volume(&self) -> f64 {
        self.volume
    }
    fn surface_area(&self) -> f64 {
        self.area
    }
    fn aabb(&self) -> (Vec3, Vec3) {
        self.aabb
    }
    fn contains(&self, p: &Vec3) -> bool {
        self.parry.project(p).1
    }
    fn clearance(&self, p: &Vec3) -> f64 {
        let (q, inside) = self.parry.project(p);
        let d = (q - p).norm();
        if inside {
            d
        } else {
            -d
        }
    }
    fn closest_surface_point(&self, p: &Vec3) -> Vec3 {
        self.parry.project(p).0
    }
    fn thinnest_gap(&self, spacing: f64) -> Option<f64> {
        let mut g = f64::INFINITY;
        for t in 0..self.triangles.len() {
            let [a, b, c] = self.tri(t);
            let n = (b - a).cross(&(c - a)).normalize();
            let p = (a + b + c) / 3.0;
            if let Some((q, _)) = self.image(&p, &n, spacing) {
                g = g.min((q - p).norm());
            }
        }
        g.is_finite().then_some(g)
    }
    /// Estimated from the smooth edges (dihedral angle θ below the feature angle) that are
    /// concave seen from inside: `R = d/θ`, `d` the distance between the two triangles'
    /// centroids across the edge (perpendicular to it). The smallest such `R`.
    fn concave_radius(&self) -> Option<f64> {
        let cos_lim = libm::cos(self.options.feature_angle_deg.to_radians());
        let normals = self.normals();
        let centroid = |t: usize| {
            let [a, b, c] = self.tri(t);
            (a + b + c) / 3.0
        };
        let mut r_min = f64::INFINITY;
        for (&(a, b), ts) in &self.edge_triangles() {
            let [t0, t1] = [ts[0], ts[1]];
            let (n0, c0, c1) = (normals[t0], centroid(t0), centroid(t1));
            let cos = n0.dot(&normals[t1]);
            if cos < cos_lim || cos >= 1.0 {
                continue;
            }
            // Concave seen from inside: the neighbour bends out of the first triangle's plane
            // towards the outside (outward normals).
            let dc = c1 - c0;
            if dc.dot(&n0) <= 0.0 {
                continue;
            }
            let e = (self.vertices[b as usize] - self.vertices[a as usize]).normalize();
            let d = (dc - e * dc.dot(&e)).norm();
            let theta = libm::acos(cos);
            if theta > 1e-9 && d.is_finite() {
                r_min = r_min.min(d / theta);
            }
        }
        r_min.is_finite().then_some(r_min)
    }
    fn surface_nodes(&self, spacing: f64, rng: &mut ChaCha8Rng) -> Result<Vec<Vec3>> {
        surface::check_spacing(spacing, self.area)?;
        Ok(surface::sample(&self.features(spacing), spacing, rng))
    }
}

/// A triangle soup with the source line of each triangle (0 if none).
struct Soup {
    vertices: Vec<Vec3>,
    triangles: Vec<[u32; 3]>,
    lines: Vec<usize>,
}

/// Merges bit-identical vertices.
#[derive(Default)]
struct Welder {
    map: HashMap<[u64; 3], u32>,
    vertices: Vec<Vec3>,
}

impl Welder {
    fn id(&mut self, p: Vec3) -> u32 {
        // +0.0 normalises −0.0.
        let key = [
            (p.x + 0.0).to_bits(),
            (p.y + 0.0).to_bits(),
            (p.z + 0.0).to_bits(),
        ];
        let n = self.vertices.len() as u32;
        *self.map.entry(key).or_insert_with(|| {
            self.vertices.push(p);
            n
        })
    }
}

fn read_bytes(path: &Path) -> Result<Vec<u8>> {
    std::fs::read(path).map_err(|e| Error::io(path, e))
}

/// Reads an STL file (binary when its size matches the binary layout, else ASCII).
fn read_stl(path: &Path) -> Result<Soup> {
    let bytes = read_bytes(path)?;
    if bytes.len() >= 84 {
        let n = u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]) as usize;
        if bytes.len() as u64 == 84 + 50 * n as u64 {
            return read_stl_binary(path, &bytes, n);
        }
    }
    let text = String::from_utf8_lossy(&bytes);
    if text.trim_start().starts_with("solid") {
        return read_stl_ascii(path, &text);
    }
    if bytes.len() >= 84 {
        let n = u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]) as u64;
        return Err(Error::parse(
            path,
            0,
            format!(
                "binary STL header announces {n} triangles ({} bytes) but the file has {} bytes",
                84 + 50 * n,
                bytes.len()
            ),
        ));
    }
    Err(Error::parse(
        path,
        1,
        "not an STL file (no 'solid' header, too short for binary)",
    ))
}

fn read_stl_binary(path: &Path, bytes: &[u8], n: usize) -> Result<Soup> {
    let mut w = Welder::default();
    let mut triangles = Vec::with_capacity(n);
    let f32_at =
        |o: usize| f32::from_le_bytes([bytes[o], bytes[o + 1], bytes[o + 2], bytes[o + 3]]);
    for t in 0..n {
        let base = 84 + 50 * t + 12;
        let mut tri = [0u32; 3];
        for (k, slot) in tri.iter_mut().enumerate() {
            let o = base + 12 * k;
            let p = Vec3::new(f32_at(o) as f64, f32_at(o + 4) as f64, f32_at(o + 8) as f64);
            if !p.iter().all(|c| c.is_finite()) {
                return Err(Error::parse(
                    path,
                    0,
                    format!("binary STL triangle {t}: non-finite vertex coordinate"),
                ));
            }
            *slot = w.id(p);
        }
        triangles.push(tri);
    }
    let lines = vec![0; triangles.len()];
    Ok(Soup {
        vertices: w.vertices,
        triangles,
        lines,
    })
}

fn parse_f64(path: &Path, line: usize, tok: Option<&str>, what: &str) -> Result<f64> {
    let tok = tok.ok_or_else(|| Error::parse(path, line, format!("missing {what}")))?;
    let v: f64 = tok
        .parse()
        .map_err(|_| Error::parse(path, line, format!("bad number {tok:?} for {what}")))?;
    if !v.is_finite() {
        return Err(Error::parse(
            path,
            line,
            format!("non-finite {what} {tok:?}"),
        ));
    }
    Ok(v)
}

fn read_stl_ascii(path: &Path, text: &str) -> Result<Soup> {
    let mut w = Welder::default();
    let mut triangles = Vec::new();
    let mut lines = Vec::new();
    let mut in_facet: Option<usize> = None;
    let mut loop_pts: Vec<u32> = Vec::new();
    for (i, raw) in text.lines().enumerate() {
        let ln = i + 1;
        let mut tok = raw.split_whitespace();
        let Some(key) = tok.next() else { continue };
        match key {
            "solid" | "endsolid" => {
                if in_facet.is_some() {
                    return Err(Error::parse(path, ln, format!("'{key}' inside a facet")));
                }
            }
            "facet" => {
                if in_facet.is_some() {
                    return Err(Error::parse(path, ln, "'facet' inside a facet"));
                }
                in_facet = Some(ln);
                loop_pts.clear();
            }
            "outer" | "endloop" => {
                if in_facet.is_none() {
                    return Err(Error::parse(path, ln, format!("'{key}' outside a facet")));
                }
            }
            "vertex" => {
                if in_facet.is_none() {
                    return Err(Error::parse(path, ln, "'vertex' outside a facet"));
                }
                let x = parse_f64(path, ln, tok.next(), "vertex x")?;
                let y = parse_f64(path, ln, tok.next(), "vertex y")?;
                let z = parse_f64(path, ln, tok.next(), "vertex z")?;
                loop_pts.push(w.id(Vec3::new(x, y, z)));
            }
            "endfacet" => {
                let Some(start) = in_facet.take() else {
                    return Err(Error::parse(path, ln, "'endfacet' without 'facet'"));
                };
                if loop_pts.len() != 3 {
                    return Err(Error::parse(
                        path,
                        start,
                        format!(
                            "facet with {} vertices (only triangles are allowed)",
                            loop_pts.len()
                        ),
                    ));
                }
                triangles.push([loop_pts[0], loop_pts[1], loop_pts[2]]);
                lines.push(start);
            }
            other => {
                return Err(Error::parse(
                    path,
                    ln,
                    format!("unexpected keyword {other:?}"),
                ));
            }
        }
    }
    if let Some(start) = in_facet {
        return Err(Error::parse(
            path,
            start,
            "facet not closed before the end of the file",
        ));
    }
    if triangles.is_empty() {
        return Err(Error::parse(path, 0, "no triangles in the file"));
    }
    Ok(Soup {
        vertices: w.vertices,
        triangles,
        lines,
    })
}

fn read_obj(path: &Path) -> Result<Soup> {
    let bytes = read_bytes(path)?;
    let text = String::from_utf8_lossy(&bytes);
    let mut w = Welder::default();
    let mut obj_ids: Vec<u32> = Vec::new();
    let mut triangles = Vec::new();
    let mut lines = Vec::new();
    for (i, raw) in text.lines().enumerate() {
        let ln = i + 1;
        let mut tok = raw.split_whitespace();
        match tok.next() {
            Some("v") => {
                let x = parse_f64(path, ln, tok.next(), "vertex x")?;
                let y = parse_f64(path, ln, tok.next(), "vertex y")?;
                let z = parse_f64(path, ln, tok.next(), "vertex z")?;
                obj_ids.push(w.id(Vec3::new(x, y, z)));
            }
            Some("f") => {
                let mut poly = Vec::new();
                for t in tok {
                    let first = t.split('/').next().unwrap_or("");
                    let idx: i64 = first.parse().map_err(|_| {
                        Error::parse(path, ln, format!("bad face vertex index {t:?}"))
                    })?;
                    let n = obj_ids.len() as i64;
                    let k = if idx > 0 { idx - 1 } else { n + idx };
                    if idx == 0 || k < 0 || k >= n {
                        return Err(Error::parse(
                            path,
                            ln,
                            format!(
                                "face vertex index {idx} out of range (1..={n} defined so far)"
                            ),
                        ));
                    }
                    poly.push(obj_ids[k as usize]);
                }
                if poly.len() < 3 {
                    return Err(Error::parse(
                        path,
                        ln,
                        format!("face with {} vertices (need at least 3)", poly.len()),
                    ));
                }
                for k in 1..poly.len() - 1 {
                    triangles.push([poly[0], poly[k], poly[k + 1]]);
                    lines.push(ln);
                }
            }
            // Comments, normals, texture coordinates, groups, materials: not needed.
            _ => {}
        }
    }
    if triangles.is_empty() {
        return Err(Error::parse(path, 0, "no faces in the file"));
    }
    Ok(Soup {
        vertices: w.vertices,
        triangles,
        lines,
    })
}

/// Writes a triangle mesh as ASCII STL (used by tests and examples).
pub fn write_stl_ascii(path: &Path, vertices: &[Vec3], triangles: &[[u32; 3]]) -> Result<()> {
    use std::fmt::Write as _;
    let mut s = String::from("solid ldpm\n");
    for t in triangles {
        let [a, b, c] = t.map(|i| vertices[i as usize]);
        let n = (b - a).cross(&(c - a)).normalize();
        let _ = writeln!(s, "facet normal {} {} {}\n outer loop", n.x, n.y, n.z);
        for p in [a, b, c] {
            let _ = writeln!(s, "  vertex {} {} {}", p.x, p.y, p.z);
        }
        let _ = writeln!(s, " endloop\nendfacet");
    }
    s.push_str("endsolid ldpm\n");
    std::fs::write(path, s).map_err(|e| Error::io(PathBuf::from(path), e))
}
