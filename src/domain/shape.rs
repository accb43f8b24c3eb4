//! [`Shape`]: a specimen's shape and sizes as one typed value.
//!
//! The command line and the case files give a shape as a name, positional sizes in mm and, for
//! `mesh`, a file (`--shape notched-prism --size 100,200,100,5,100`; `[specimen] shape =
//! "prism"`, `size = [..]`, `mesh = ".."`). [`Shape::parse`] turns that form into a [`Shape`]
//! once, with every check of the sizes; [`Shape::name`] and [`Shape::sizes`] give it back. The
//! rest of the crate asks the shape what it needs ([`Shape::domain`], [`Shape::is_convex`],
//! [`Shape::nominal_cross_section`], ...) instead of matching on names and reading sizes by
//! index. How to add a shape: docs/architecture.md, "Adding a specimen shape".

use std::f64::consts::PI;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::{Cylinder, Dogbone, Domain, MeshDomain, NotchedPrism, Prism, MAX_SIZE, MIN_SIZE};
use crate::error::{check_positive, Error, Result};
use crate::math::Vec3;

/// A specimen's shape with its sizes, all lengths in mm (the table in [`crate::domain`]).
///
/// Build one with [`Shape::parse`] (the command-line and case-file form, checked) or directly
/// (then [`Shape::domain`] checks the sizes). It serializes as that form, `{"shape":
/// "prism", "size": [100.0, 100.0, 200.0], "mesh": null}`, and is checked by [`Shape::parse`]
/// when read.
///
/// ```
/// use ldpm::domain::Shape;
/// use ldpm::specimen::SpecimenSpec;
///
/// let shape = Shape::parse("cylinder", &[100.0, 200.0], None)?;
/// assert_eq!(shape, Shape::Cylinder { d: 100.0, h: 200.0 });
/// assert_eq!((shape.name(), shape.sizes()), ("cylinder", vec![100.0, 200.0]));
/// let spec = SpecimenSpec {
///     shape,
///     ..SpecimenSpec::benchmark_prism(1.0, 1.0, 1.0)?
/// };
/// let area = spec.shape.nominal_cross_section()?; // π·D²/4 = 7854 mm²
/// assert!((area - 7853.98).abs() < 0.01);
/// assert!(Shape::parse("cylinder", &[100.0], None).is_err());
/// # Ok::<(), ldpm::Error>(())
/// ```
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "ShapeForm", into = "ShapeForm")]
pub enum Shape {
    /// `prism LX,LY,LZ`: the rectangular prism `[0,LX]×[0,LY]×[0,LZ]` ([`Prism`]).
    Prism {
        /// Edge length LX along x, mm.
        lx: f64,
        /// Edge length LY along y, mm.
        ly: f64,
        /// Edge length LZ along z, mm.
        lz: f64,
    },
    /// `cylinder D,H`: the circular cylinder with axis z through x = y = 0, `0 ≤ z ≤ H`
    /// ([`Cylinder`]).
    Cylinder {
        /// Diameter D, mm.
        d: f64,
        /// Height H (along z), mm.
        h: f64,
    },
    /// `dogbone W,H,T,G,w`: the Chrono Workbench's dog-bone tension specimen, the block
    /// `[0,W]×[0,T]×[0,H]` with circular cut-outs of radius `(W − w)/2` in its side faces that
    /// leave a neck `w` wide over the gauge length `G` at mid-height ([`Dogbone`]).
    Dogbone {
        /// Width W (along x), mm.
        width: f64,
        /// Height H (along z), mm.
        height: f64,
        /// Thickness T (along y), mm.
        thickness: f64,
        /// Gauge length G (the straight part of the neck), mm.
        gauge: f64,
        /// Neck width w (along x), mm.
        neck: f64,
    },
    /// `notched-prism LX,LY,LZ,b,a`: the prism `[0,LX]×[0,LY]×[0,LZ]` with a round-tipped notch
    /// of width `b` and depth `a` cut into the face y = 0 at x = LX/2 through the whole
    /// thickness z ([`NotchedPrism`]; the three-point-bending beam).
    NotchedPrism {
        /// Length LX (span direction, x), mm.
        lx: f64,
        /// Depth LY (along y; the notch is cut into y = 0), mm.
        ly: f64,
        /// Thickness LZ (along z), mm.
        lz: f64,
        /// Notch width b, mm.
        b: f64,
        /// Notch depth a (from y = 0 to the tip), mm.
        a: f64,
    },
    /// `mesh`: a closed, consistently oriented triangle mesh read from an STL or OBJ file
    /// ([`MeshDomain`]; coordinates in mm). No sizes.
    Mesh {
        /// The STL or OBJ file.
        path: PathBuf,
    },
}

/// The serialized (command-line and case-file) form of a [`Shape`].
#[derive(Serialize, Deserialize)]
struct ShapeForm {
    shape: String,
    #[serde(default)]
    size: Vec<f64>,
    #[serde(default)]
    mesh: Option<PathBuf>,
}

impl From<Shape> for ShapeForm {
    fn from(s: Shape) -> Self {
        ShapeForm {
            shape: s.name().to_string(),
            size: s.sizes(),
            mesh: match s {
                Shape::Mesh { path } => Some(path),
                _ => None,
            },
        }
    }
}

impl TryFrom<ShapeForm> for Shape {
    type Error = Error;
    fn try_from(f: ShapeForm) -> Result<Shape> {
        Shape::parse(&f.shape, &f.size, f.mesh.as_deref())
    }
}

/// Which input of [`Shape::parse`] an error is about (so that a case file can point at the
/// key and line of it).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum ShapeInput {
    /// The shape's name.
    Name,
    /// The sizes.
    Sizes,
    /// The mesh file (given with another shape, or missing for `mesh`).
    Mesh,
}

/// The narrowest notch (mm) a notched prism of a mix with minimum particle size `d0` (mm) may
/// have: `d0/6`. Down to it the notch walls' matched rows mesh without boundary recovery and
/// the stable explicit step stays above half that of the un-notched prism (measured for
/// d0 = 6 mm, docs/meshing.md); narrower notches shrink the step further (0.42× at b = d0/12)
/// and are refused ([`Shape::check_resolution`]).
pub fn min_notch_width(d0: f64) -> f64 {
    d0 / 6.0
}

/// What the boundary recovery of a non-convex shape needs to know beyond its [`Domain`]
/// (docs/meshing.md), from [`Shape::recovery_hints`].
#[derive(Clone, Debug, Default)]
pub struct RecoveryHints {
    /// The narrowest feature, mm (a notch's width `b`): recovery samples the surface at most a
    /// third of it apart and keeps nodes at least half of it apart.
    pub thinnest_feature: Option<f64>,
    /// The radius, mm, of the smooth concave parts meshed by chords (the dogbone's cut-outs,
    /// `(W − w)/2`): tets may leave the surface by the sagitta of a chord of `1.5·h` on it.
    pub concave_radius: Option<f64>,
    /// The notched prism whose round tip is meshed by chords: tets there may leave the arc by
    /// [`NotchedPrism::chord_allowance`], there and only there.
    pub notch: Option<NotchedPrism>,
}

/// How far a mesostructure meshed at surface spacing `h` may fall short of (or exceed) the
/// exact shape because its curved surfaces are faceted, from [`Shape::faceting_allowance`]
/// (the Workbench-import check of `ldpm run`).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FacetingAllowance {
    /// How much smaller the nodes' extent may be along x, y, z, mm (nodes spaced `h` on an arc
    /// of radius `r` miss its extreme by up to `h²/(8r)` per side; this allows gaps of 2h).
    pub extent_below: [f64; 3],
    /// How much smaller Σ|V_tet| may be, mm³ (chords cut off `g²/(12r)` of area per unit
    /// length for gaps `g`).
    pub volume_below: f64,
    /// How much larger Σ|V_tet| may be, mm³.
    pub volume_above: f64,
}

/// The positional size names of each shape, in the order of its sizes.
fn size_names(name: &str) -> Option<&'static str> {
    Some(match name {
        "prism" => "LX,LY,LZ",
        "cylinder" => "D,H",
        "dogbone" => "W,H,T,G,w",
        "notched-prism" => "LX,LY,LZ,b,a",
        "mesh" => "",
        _ => return None,
    })
}

impl Shape {
    /// A shape from its command-line and case-file form: the name, its sizes (mm) and, for
    /// `mesh` only, the STL or OBJ file: `prism` LX,LY,LZ; `cylinder` D,H; `dogbone`
    /// W,H,T,G,w; `notched-prism` LX,LY,LZ,b,a; `mesh` (no sizes). Every size must lie in
    /// [[`MIN_SIZE`], [`MAX_SIZE`]] mm and the sizes must make the shape (a neck narrower than
    /// the width, a notch inside the prism, ...). The mesh file is not read here
    /// ([`Shape::domain`] reads it).
    ///
    /// Errors: a mesh file with another shape than `mesh`, an unknown name, the wrong number of
    /// sizes, a size that is not finite and > 0 or outside the range (naming it, `LX = 1e-200`),
    /// sizes that do not make the shape, or `mesh` without a file.
    pub fn parse(name: &str, sizes: &[f64], mesh: Option<&Path>) -> Result<Shape> {
        Shape::parse_located(name, sizes, mesh).map_err(|(_, e)| e)
    }

    /// [`Shape::parse`], saying which input an error is about.
    pub(crate) fn parse_located(
        name: &str,
        sizes: &[f64],
        mesh: Option<&Path>,
    ) -> std::result::Result<Shape, (ShapeInput, Error)> {
        let size_error = |e| (ShapeInput::Sizes, e);
        if name != "mesh" && mesh.is_some() {
            return Err((
                ShapeInput::Mesh,
                Error::Invalid(format!(
                    "a mesh file is only used with shape mesh, not {name}"
                )),
            ));
        }
        let Some(names) = size_names(name) else {
            return Err((
                ShapeInput::Name,
                Error::Invalid(format!(
                    "unknown shape {name:?}: expected prism, cylinder, dogbone, notched-prism \
                     or mesh"
                )),
            ));
        };
        let n = names.split(',').filter(|s| !s.is_empty()).count();
        if sizes.len() != n {
            return Err(size_error(Error::Invalid(if n == 0 {
                format!("shape {name} takes no sizes, got {}", sizes.len())
            } else {
                format!(
                    "shape {name} needs {n} sizes ({names}), got {}",
                    sizes.len()
                )
            })));
        }
        let s = sizes;
        let shape = match name {
            "prism" => Shape::Prism {
                lx: s[0],
                ly: s[1],
                lz: s[2],
            },
            "cylinder" => Shape::Cylinder { d: s[0], h: s[1] },
            "dogbone" => Shape::Dogbone {
                width: s[0],
                height: s[1],
                thickness: s[2],
                gauge: s[3],
                neck: s[4],
            },
            "notched-prism" => Shape::NotchedPrism {
                lx: s[0],
                ly: s[1],
                lz: s[2],
                b: s[3],
                a: s[4],
            },
            _ => {
                let path = mesh.ok_or_else(|| {
                    (
                        ShapeInput::Mesh,
                        Error::Invalid("shape mesh needs a mesh file (STL or OBJ)".to_string()),
                    )
                })?;
                return Ok(Shape::Mesh {
                    path: path.to_path_buf(),
                });
            }
        };
        shape.check_sizes().map_err(size_error)?;
        // The shape's own constraints (its constructor's checks); an analytic domain is cheap.
        shape.build().map_err(size_error)?;
        Ok(shape)
    }

    /// The shape's name: `prism`, `cylinder`, `dogbone`, `notched-prism` or `mesh`.
    pub fn name(&self) -> &'static str {
        match self {
            Shape::Prism { .. } => "prism",
            Shape::Cylinder { .. } => "cylinder",
            Shape::Dogbone { .. } => "dogbone",
            Shape::NotchedPrism { .. } => "notched-prism",
            Shape::Mesh { .. } => "mesh",
        }
    }

    /// The sizes (mm) in their positional order, as [`Shape::parse`] takes them (empty for a
    /// mesh): for summaries and messages.
    pub fn sizes(&self) -> Vec<f64> {
        match *self {
            Shape::Prism { lx, ly, lz } => vec![lx, ly, lz],
            Shape::Cylinder { d, h } => vec![d, h],
            Shape::Dogbone {
                width,
                height,
                thickness,
                gauge,
                neck,
            } => vec![width, height, thickness, gauge, neck],
            Shape::NotchedPrism { lx, ly, lz, b, a } => vec![lx, ly, lz, b, a],
            Shape::Mesh { .. } => Vec::new(),
        }
    }

    /// Each size must be finite, > 0 and in [[`MIN_SIZE`], [`MAX_SIZE`]] mm; the error names it.
    fn check_sizes(&self) -> Result<()> {
        let names = size_names(self.name()).unwrap_or("");
        for (v, name) in self.sizes().iter().zip(names.split(',')) {
            check_positive(name, *v)?;
            if !(MIN_SIZE..=MAX_SIZE).contains(v) {
                return Err(Error::param(
                    name,
                    format!("{v:e}"),
                    &format!(
                        "sizes are in mm and a specimen's must lie in [{MIN_SIZE}, {MAX_SIZE:e}] \
                         mm (a 0.1 m edge is 100 mm)"
                    ),
                ));
            }
        }
        Ok(())
    }

    /// The domain, without the size-range check.
    fn build(&self) -> Result<Box<dyn Domain>> {
        Ok(match self {
            &Shape::Prism { lx, ly, lz } => Box::new(Prism::new(lx, ly, lz)?),
            &Shape::Cylinder { d, h } => Box::new(Cylinder::new(d, h)?),
            &Shape::Dogbone {
                width,
                height,
                thickness,
                gauge,
                neck,
            } => Box::new(Dogbone::new(width, height, thickness, gauge, neck)?),
            &Shape::NotchedPrism { lx, ly, lz, b, a } => {
                Box::new(NotchedPrism::new(lx, ly, lz, b, a)?)
            }
            Shape::Mesh { path } => Box::new(MeshDomain::from_file(path)?),
        })
    }

    /// The specimen as a [`Domain`] (a mesh's file is read here). Checks the sizes as
    /// [`Shape::parse`] does.
    pub fn domain(&self) -> Result<Box<dyn Domain>> {
        self.check_sizes()?;
        self.build()
    }

    /// True for the convex shapes (prism, cylinder), which are tetrahedralized by the plain
    /// Delaunay of their nodes; the others need boundary recovery (docs/meshing.md).
    pub fn is_convex(&self) -> bool {
        matches!(self, Shape::Prism { .. } | Shape::Cylinder { .. })
    }

    /// The nominal cross-section normal to z, mm², over which an axial test takes its stress:
    /// `LX·LY` for a prism and a notched prism, `π·D²/4` for a cylinder, the neck `w·T` for a
    /// dogbone, and for a mesh the area of its flat faces at the platens z = z_min and
    /// z = z_max (read from its file), which must both exist and agree to 1 %.
    pub fn nominal_cross_section(&self) -> Result<f64> {
        Ok(match *self {
            Shape::Prism { lx, ly, .. } | Shape::NotchedPrism { lx, ly, .. } => lx * ly,
            Shape::Cylinder { d, .. } => PI * d * d / 4.0,
            Shape::Dogbone {
                thickness, neck, ..
            } => neck * thickness,
            Shape::Mesh { ref path } => {
                let m = MeshDomain::from_file(path)?;
                mesh_platen_area(m.vertices(), m.triangles(), path)?
            }
        })
    }

    /// Refuses a shape whose features a mix of minimum particle size `d0` (mm) cannot
    /// resolve: a notch narrower than [`min_notch_width`]`(d0)`. `Ok` for the other shapes.
    pub fn check_resolution(&self, d0: f64) -> Result<()> {
        if let Shape::NotchedPrism { b, .. } = *self {
            let b_min = min_notch_width(d0);
            if b < b_min {
                return Err(Error::param(
                    "b",
                    b,
                    &format!(
                        "notch narrower than this mix resolves: the smallest notch width \
                         supported for d0 = {d0} mm is {b_min} mm (d0/6)"
                    ),
                ));
            }
        }
        Ok(())
    }

    /// What boundary recovery needs to know of this shape ([`RecoveryHints`]); the default
    /// (nothing) for the convex shapes and meshes (a mesh's domain answers
    /// [`Domain::thinnest_gap`] and [`Domain::concave_radius`] itself).
    pub fn recovery_hints(&self) -> Result<RecoveryHints> {
        Ok(match *self {
            Shape::NotchedPrism { lx, ly, lz, b, a } => RecoveryHints {
                thinnest_feature: Some(b),
                notch: Some(NotchedPrism::new(lx, ly, lz, b, a)?),
                ..RecoveryHints::default()
            },
            Shape::Dogbone { width, neck, .. } => RecoveryHints {
                concave_radius: Some(0.5 * (width - neck)),
                ..RecoveryHints::default()
            },
            _ => RecoveryHints::default(),
        })
    }

    /// Advice to append to a failed boundary recovery at surface spacing `h` (mm) with
    /// minimum node distance `min_node_distance` (mm), for the shapes where the user can do
    /// something about it (a mesh: give its fine features differently); `None` otherwise.
    pub fn recovery_failure_hint(&self, h: f64, min_node_distance: f64) -> Option<String> {
        match self {
            Shape::Mesh { .. } => Some(format!(
                "In a mesh specimen, a feature that turns on a scale below the surface \
                 spacing h = {h} mm cannot be meshed without nodes closer than \
                 {min_node_distance:.3} mm: a round notch tip of many facets (give it as at \
                 most three facets meeting at more than the feature angle, a flat or V-shaped \
                 tip), or a concave cut-out of a few coarse facets whose edges turn by more \
                 than the feature angle (give its arc as finer chords, 8 or more per half turn, \
                 so that its edges count as smooth); or use the built-in shape (notched-prism, \
                 dogbone; docs/meshing.md)"
            )),
            _ => None,
        }
    }

    /// How much a mesostructure of this shape meshed at surface spacing `h` (mm) may differ
    /// from the exact shape for the faceting of its curved surfaces ([`FacetingAllowance`]):
    /// for a cylinder of radius `r` its extent across the axis by `h²/r` and its volume by
    /// `A·h²/(3r)` below (`A` the lateral area), for a dogbone its volume by
    /// `A·h²/(3r)` either way (`A` its surface area, `r = (W − w)/2`), for a notched prism its
    /// volume by the half disc of the round tip either way; nothing for the flat shapes.
    pub fn faceting_allowance(&self, h: f64) -> Result<FacetingAllowance> {
        Ok(match *self {
            Shape::Cylinder { d, h: height } => {
                let r = 0.5 * d;
                let lateral = PI * d * height;
                FacetingAllowance {
                    extent_below: [h * h / r, h * h / r, 0.0],
                    volume_below: lateral * h * h / (3.0 * r),
                    volume_above: 0.0,
                }
            }
            Shape::NotchedPrism { lz, b, .. } => {
                // The chorded round tip misses at most its half disc.
                let tip = PI * b * b * lz / 8.0;
                FacetingAllowance {
                    extent_below: [0.0; 3],
                    volume_below: tip,
                    volume_above: tip,
                }
            }
            Shape::Dogbone { width, neck, .. } => {
                let r = 0.5 * (width - neck);
                let a = self.domain()?.surface_area() * h * h / (3.0 * r);
                FacetingAllowance {
                    extent_below: [0.0; 3],
                    volume_below: a,
                    volume_above: a,
                }
            }
            _ => FacetingAllowance::default(),
        })
    }
}

/// The nominal cross-section (mm²) of a triangle mesh: the area of its flat faces at the
/// platens, z = z_min and z = z_max, which must both exist and agree to 1 %.
fn mesh_platen_area(v: &[Vec3], triangles: &[[u32; 3]], file: &Path) -> Result<f64> {
    let (lo, hi) = crate::math::bounding_box(v);
    let tol = 1e-6 * (hi.z - lo.z).max(f64::MIN_POSITIVE);
    let area_at = |z: f64| -> f64 {
        triangles
            .iter()
            .filter(|t| t.iter().all(|&i| (v[i as usize].z - z).abs() <= tol))
            .map(|t| {
                let [a, b, c] = t.map(|i| v[i as usize]);
                0.5 * (b - a).cross(&(c - a)).norm()
            })
            .sum()
    };
    let (bottom, top) = (area_at(lo.z), area_at(hi.z));
    if !(bottom > 0.0 && top > 0.0) || (bottom - top).abs() > 0.01 * bottom.max(top) {
        return Err(Error::Geometry(format!(
            "{}: an axial test of a mesh specimen takes its nominal cross-section from the \
             flat faces at the platens z = {} and z = {} mm, but they are {bottom:.3} and \
             {top:.3} mm² (both must exist and agree to 1 %)",
            file.display(),
            lo.z,
            hi.z
        )));
    }
    Ok(bottom.min(top))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn err(name: &str, sizes: &[f64], mesh: Option<&Path>) -> String {
        Shape::parse(name, sizes, mesh).unwrap_err().to_string()
    }

    fn tmp(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("ldpm-shape-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        dir.join(name)
    }

    /// The box `[0,a]×[0,b]×[0,c]` as an STL, outward normals.
    fn box_stl(name: &str, a: f64, b: f64, c: f64) -> PathBuf {
        let v: Vec<Vec3> = (0..8)
            .map(|i| {
                Vec3::new(
                    a * (i & 1) as f64,
                    b * ((i >> 1) & 1) as f64,
                    c * ((i >> 2) & 1) as f64,
                )
            })
            .collect();
        let quads = [
            [0, 2, 3, 1],
            [4, 5, 7, 6],
            [0, 1, 5, 4],
            [2, 6, 7, 3],
            [0, 4, 6, 2],
            [1, 3, 7, 5],
        ];
        let t: Vec<[u32; 3]> = quads
            .iter()
            .flat_map(|q| [[q[0], q[1], q[2]], [q[0], q[2], q[3]]])
            .collect();
        let path = tmp(name);
        super::super::write_stl_ascii(&path, &v, &t).unwrap();
        path
    }

    #[test]
    fn parse_reads_every_shape_and_sizes_give_it_back() {
        let stl = PathBuf::from("part.stl");
        for (name, sizes, mesh, shape) in [
            (
                "prism",
                vec![40.0, 30.0, 50.0],
                None,
                Shape::Prism {
                    lx: 40.0,
                    ly: 30.0,
                    lz: 50.0,
                },
            ),
            (
                "cylinder",
                vec![50.0, 100.0],
                None,
                Shape::Cylinder { d: 50.0, h: 100.0 },
            ),
            (
                "dogbone",
                vec![150.0, 150.0, 50.0, 10.0, 60.0],
                None,
                Shape::Dogbone {
                    width: 150.0,
                    height: 150.0,
                    thickness: 50.0,
                    gauge: 10.0,
                    neck: 60.0,
                },
            ),
            (
                "notched-prism",
                vec![100.0, 50.0, 20.0, 5.0, 10.0],
                None,
                Shape::NotchedPrism {
                    lx: 100.0,
                    ly: 50.0,
                    lz: 20.0,
                    b: 5.0,
                    a: 10.0,
                },
            ),
            (
                "mesh",
                vec![],
                Some(stl.as_path()),
                Shape::Mesh { path: stl.clone() },
            ),
        ] {
            let parsed = Shape::parse(name, &sizes, mesh).unwrap();
            assert_eq!(parsed, shape, "{name}");
            assert_eq!(parsed.name(), name);
            assert_eq!(parsed.sizes(), sizes, "{name}");
            // The round trip through the positional form.
            let mesh = match &parsed {
                Shape::Mesh { path } => Some(path.as_path()),
                _ => None,
            };
            assert_eq!(
                Shape::parse(parsed.name(), &parsed.sizes(), mesh).unwrap(),
                parsed
            );
            if mesh.is_none() {
                // The domain is the named one, of the same volume as `from_spec`'s.
                let d = parsed.domain().unwrap();
                assert_eq!(d.name(), name);
                let f = super::super::from_spec(name, &sizes, None).unwrap();
                assert_eq!(d.volume(), f.volume(), "{name}");
            }
        }
    }

    #[test]
    fn parse_errors_name_the_shape_the_count_and_the_value() {
        let e = err("prism", &[1.0, 2.0], None);
        assert_eq!(e, "shape prism needs 3 sizes (LX,LY,LZ), got 2");
        let e = err("dogbone", &[1.0; 4], None);
        assert!(e.contains("needs 5 sizes (W,H,T,G,w), got 4"), "{e}");
        let e = err("prism", &[1.0, -2.0, 3.0], None);
        assert!(e.contains("LY = -2"), "{e}");
        let e = err("cylinder", &[10.0, f64::NAN], None);
        assert!(e.contains("H = NaN"), "{e}");
        // Outside [MIN_SIZE, MAX_SIZE]: a unit mistake, named with its unit.
        let e = err("prism", &[1e-200, 1.0, 1.0], None);
        assert!(e.contains("LX = 1e-200") && e.contains("mm"), "{e}");
        let e = err("notched-prism", &[2e6, 50.0, 20.0, 5.0, 10.0], None);
        assert!(
            e.contains("LX = 2e6") && e.contains("0.1 m edge is 100 mm"),
            "{e}"
        );
        // Sizes that do not make the shape: the constructor's check, naming the size.
        let e = err("dogbone", &[150.0, 150.0, 50.0, 10.0, 160.0], None);
        assert!(e.contains("w = 160"), "{e}");
        let e = err("notched-prism", &[100.0, 50.0, 20.0, 5.0, 60.0], None);
        assert!(e.contains("a = 60") && e.contains("LY = 50"), "{e}");
        let e = err("sphere", &[1.0], None);
        assert_eq!(
            e,
            "unknown shape \"sphere\": expected prism, cylinder, dogbone, notched-prism or mesh"
        );
        let p = Path::new("part.stl");
        let e = err("prism", &[1.0, 2.0, 3.0], Some(p));
        assert_eq!(e, "a mesh file is only used with shape mesh, not prism");
        assert_eq!(
            err("mesh", &[1.0], Some(p)),
            "shape mesh takes no sizes, got 1"
        );
        assert_eq!(
            err("mesh", &[], None),
            "shape mesh needs a mesh file (STL or OBJ)"
        );
        // Each error says which input it is about.
        let input =
            |n: &str, s: &[f64], m: Option<&Path>| Shape::parse_located(n, s, m).unwrap_err().0;
        assert_eq!(input("cube", &[], None), ShapeInput::Name);
        assert_eq!(input("prism", &[1.0], None), ShapeInput::Sizes);
        assert_eq!(input("prism", &[1.0, 0.0, 1.0], None), ShapeInput::Sizes);
        assert_eq!(input("mesh", &[1.0], Some(p)), ShapeInput::Sizes);
        assert_eq!(input("mesh", &[], None), ShapeInput::Mesh);
        assert_eq!(input("cylinder", &[1.0, 1.0], Some(p)), ShapeInput::Mesh);
    }

    #[test]
    fn a_shape_built_directly_is_checked_by_domain() {
        let tiny = Shape::Prism {
            lx: 1e-200,
            ly: 1e-200,
            lz: 1e-200,
        };
        let e = tiny.domain().err().unwrap().to_string();
        assert!(e.contains("LX = 1e-200") && e.contains("mm"), "{e}");
        let e = Shape::Mesh {
            path: PathBuf::from("/nonexistent/part.stl"),
        }
        .domain()
        .err()
        .unwrap()
        .to_string();
        assert!(e.contains("/nonexistent/part.stl"), "{e}");
    }

    #[test]
    fn only_the_prism_and_the_cylinder_are_convex() {
        let convex = |n: &str, s: &[f64]| Shape::parse(n, s, None).unwrap().is_convex();
        assert!(convex("prism", &[1.0, 2.0, 3.0]));
        assert!(convex("cylinder", &[10.0, 20.0]));
        assert!(!convex("dogbone", &[150.0, 150.0, 50.0, 10.0, 60.0]));
        assert!(!convex("notched-prism", &[100.0, 50.0, 20.0, 5.0, 10.0]));
        let mesh = Shape::Mesh {
            path: PathBuf::from("box.stl"),
        };
        assert!(!mesh.is_convex());
    }

    #[test]
    fn nominal_cross_sections_are_the_closed_forms() {
        let a = |n: &str, s: &[f64]| {
            Shape::parse(n, s, None)
                .unwrap()
                .nominal_cross_section()
                .unwrap()
        };
        assert_eq!(a("prism", &[30.0, 40.0, 50.0]), 1200.0);
        assert_eq!(a("cylinder", &[50.0, 100.0]), PI * 2500.0 / 4.0);
        // The neck w × T.
        assert_eq!(a("dogbone", &[150.0, 150.0, 50.0, 10.0, 60.0]), 60.0 * 50.0);
        // The un-notched section LX × LY.
        assert_eq!(a("notched-prism", &[100.0, 50.0, 20.0, 5.0, 10.0]), 5000.0);
        // A mesh: its platen faces.
        let path = box_stl("box.stl", 24.0, 30.0, 50.0);
        let s = Shape::parse("mesh", &[], Some(&path)).unwrap();
        assert!((s.nominal_cross_section().unwrap() - 720.0).abs() < 1e-9);
        // A tetrahedron has no platen face at its apex.
        let v = vec![
            Vec3::zeros(),
            Vec3::new(10.0, 0.0, 0.0),
            Vec3::new(0.0, 10.0, 0.0),
            Vec3::new(0.0, 0.0, 10.0),
        ];
        let t = vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]];
        let path = tmp("tet.stl");
        super::super::write_stl_ascii(&path, &v, &t).unwrap();
        let e = Shape::Mesh { path }
            .nominal_cross_section()
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("tet.stl") && e.contains("flat faces at the platens"),
            "{e}"
        );
    }

    #[test]
    fn the_notch_must_be_resolved_by_the_mix() {
        assert_eq!(min_notch_width(6.0), 1.0);
        let beam = |b: f64| Shape::parse("notched-prism", &[100.0, 50.0, 20.0, b, 10.0], None);
        assert!(beam(1.0).unwrap().check_resolution(6.0).is_ok());
        let e = beam(0.5)
            .unwrap()
            .check_resolution(6.0)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("b = 0.5") && e.contains("d0 = 6 mm is 1 mm"),
            "{e}"
        );
        let prism = Shape::parse("prism", &[1.0, 1.0, 1.0], None).unwrap();
        assert!(prism.check_resolution(6.0).is_ok());
    }

    #[test]
    fn recovery_hints_and_faceting_allowances_are_per_shape() {
        let s = |n: &str, v: &[f64]| Shape::parse(n, v, None).unwrap();
        let h = s("notched-prism", &[100.0, 50.0, 20.0, 5.0, 10.0])
            .recovery_hints()
            .unwrap();
        assert_eq!(h.thinnest_feature, Some(5.0));
        assert_eq!(h.notch.unwrap().notch_width, 5.0);
        assert_eq!(h.concave_radius, None);
        let h = s("dogbone", &[150.0, 150.0, 50.0, 10.0, 60.0])
            .recovery_hints()
            .unwrap();
        assert_eq!(h.concave_radius, Some(45.0));
        assert!(h.thinnest_feature.is_none() && h.notch.is_none());
        let h = s("prism", &[1.0, 1.0, 1.0]).recovery_hints().unwrap();
        assert!(h.thinnest_feature.is_none() && h.concave_radius.is_none() && h.notch.is_none());

        let hs = 9.0;
        let c = s("cylinder", &[50.0, 100.0])
            .faceting_allowance(hs)
            .unwrap();
        assert_eq!(c.extent_below, [81.0 / 25.0, 81.0 / 25.0, 0.0]);
        assert_eq!(c.volume_below, PI * 5000.0 * 81.0 / 75.0);
        assert_eq!(c.volume_above, 0.0);
        let n = s("notched-prism", &[100.0, 50.0, 20.0, 5.0, 10.0])
            .faceting_allowance(hs)
            .unwrap();
        assert_eq!(n.volume_below, PI * 25.0 * 20.0 / 8.0);
        assert_eq!(n.volume_above, n.volume_below);
        let p = s("prism", &[1.0, 1.0, 1.0]).faceting_allowance(hs).unwrap();
        assert_eq!(p, FacetingAllowance::default());
        let d = s("dogbone", &[150.0, 150.0, 50.0, 10.0, 60.0])
            .faceting_allowance(hs)
            .unwrap();
        assert!(d.volume_below > 0.0 && d.volume_above == d.volume_below);
    }

    #[test]
    fn a_mesh_failure_gets_advice_and_the_built_in_shapes_do_not() {
        let mesh = Shape::Mesh {
            path: PathBuf::from("x.stl"),
        };
        let hint = mesh.recovery_failure_hint(9.0, 0.25).unwrap();
        assert!(
            hint.contains("h = 9 mm") && hint.contains("closer than 0.250 mm"),
            "{hint}"
        );
        let prism = Shape::parse("prism", &[1.0, 1.0, 1.0], None).unwrap();
        assert!(prism.recovery_failure_hint(9.0, 0.25).is_none());
    }

    #[test]
    fn serializes_as_the_command_line_form_and_is_checked_when_read() {
        let s = Shape::parse("cylinder", &[50.0, 100.0], None).unwrap();
        let json = serde_json::to_string(&s).unwrap();
        assert_eq!(
            json,
            r#"{"shape":"cylinder","size":[50.0,100.0],"mesh":null}"#
        );
        assert_eq!(serde_json::from_str::<Shape>(&json).unwrap(), s);
        let m = Shape::Mesh {
            path: PathBuf::from("part.stl"),
        };
        let json = serde_json::to_string(&m).unwrap();
        assert_eq!(json, r#"{"shape":"mesh","size":[],"mesh":"part.stl"}"#);
        assert_eq!(serde_json::from_str::<Shape>(&json).unwrap(), m);
        // `size` and `mesh` may be left out; what is read is checked.
        let m2: Shape = serde_json::from_str(r#"{"shape":"mesh","mesh":"part.stl"}"#).unwrap();
        assert_eq!(m2, m);
        let e = serde_json::from_str::<Shape>(r#"{"shape":"prism","size":[1.0,2.0]}"#)
            .unwrap_err()
            .to_string();
        assert!(e.contains("shape prism needs 3 sizes"), "{e}");
    }
}
