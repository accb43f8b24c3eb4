//! The closed vocabularies of a case file as enums ([`Vocabulary`]), re-exported by
//! [`crate::lab::case`].

use std::fmt;

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::io::vtu::VtuEncoding;
use crate::lab::axial::Platens;
use crate::solver::quasi_static::NewtonTangent;

/// A closed vocabulary of a case file: an enum whose values each have one name.
///
/// The vocabularies: `test.kind` ([`TestKind`]), `test.platens` ([`CompressionPlatens`]),
/// `solver.kind` ([`SolverKind`]), `solver.tangent` ([`NewtonTangent`], the quasi-static
/// solver's own enum: `consistent | secant | elastic`) and `output.vtu_encoding`
/// ([`VtuEncoding`], the VTU writer's: `compressed | binary | ascii`). Each value has one
/// case-file name, [`Vocabulary::name`], which [`Vocabulary::parse`] reads back (exactly: the
/// names are lower case, words joined by `-`); [`Vocabulary::ALL`] lists the values in the
/// order the messages name them. [`TestKind`], [`CompressionPlatens`] and [`SolverKind`] also
/// have `name` and `parse` of their own (no import of the trait needed), `Display` by name, and
/// serialize as their names (`"unconfined-compression"`, `"sliding"`, `"quasi-static"`: the
/// case-file form, also the `test` of `summary.json`), parsed when read.
///
/// ```
/// use ldpm::lab::case::{SolverKind, TestKind, Vocabulary};
/// use ldpm::solver::quasi_static::NewtonTangent;
///
/// let kind = TestKind::parse("three-point-bending")?;
/// assert_eq!(kind, TestKind::ThreePointBending);
/// assert_eq!(kind.name(), "three-point-bending");
/// assert_eq!(SolverKind::default(), SolverKind::Explicit);
/// assert_eq!(NewtonTangent::parse("secant")?, NewtonTangent::Secant);
/// let e = TestKind::parse("squash").unwrap_err().to_string();
/// assert!(e.starts_with("unknown test kind \"squash\""), "{e}");
/// # Ok::<(), ldpm::Error>(())
/// ```
pub trait Vocabulary: Copy + PartialEq + fmt::Debug + 'static {
    /// Every value, in the order the messages list them.
    const ALL: &'static [Self];

    /// What the values are, for the message of [`Vocabulary::parse`]: `test kind`, `platens`,
    /// `solver`, `Newton tangent`, `VTU encoding`.
    const WHAT: &'static str;

    /// The value's case-file name (lower case, words joined by `-`).
    fn name(self) -> &'static str;

    /// The value named `name` (compared exactly). Error: `unknown test kind "squash" (expected
    /// unconfined-compression, …, triaxial or three-point-bending)`.
    fn parse(name: &str) -> Result<Self> {
        Self::ALL
            .iter()
            .copied()
            .find(|v| v.name() == name)
            .ok_or_else(|| {
                Error::Invalid(format!(
                    "unknown {} \"{name}\" (expected {})",
                    Self::WHAT,
                    Self::names_or()
                ))
            })
    }

    /// The names of [`Vocabulary::ALL`] for a message: `a, b or c`.
    fn names_or() -> String {
        let names: Vec<&str> = Self::ALL.iter().map(|v| v.name()).collect();
        match names.split_last() {
            Some((last, [])) => last.to_string(),
            Some((last, rest)) => format!("{} or {last}", rest.join(", ")),
            None => String::new(),
        }
    }
}

/// `test.kind`: which experiment a case file describes (the `run_<kind>` functions of
/// [`crate::lab::run`]; [`crate::lab::run::runner`] says which solver runs which).
///
/// Serialized as its [`name`](TestKind::name), as in the case file and `summary.json`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(try_from = "String", into = "&'static str")]
pub enum TestKind {
    /// `unconfined-compression`: axial compression (along z) between platens held as
    /// `test.platens` says ([`CompressionPlatens`]); stress over the nominal cross-section, MPa
    /// ([`crate::lab::axial`]). Explicit and quasi-static.
    UnconfinedCompression,
    /// `uniaxial-strain`: axial compression of a cylinder whose lateral surface is held radially
    /// ([`crate::lab::confined`]). Explicit.
    UniaxialStrain,
    /// `direct-tension`: axial tension between non-rotating grips ([`Platens::Grips`],
    /// [`crate::lab::axial`]). Explicit and quasi-static.
    DirectTension,
    /// `free-vibration`: a cantilever released from a force pulse in x, N; its first frequency,
    /// Hz, from the record of a monitored node ([`crate::lab::vibration`]). Explicit.
    FreeVibration,
    /// `hydrostatic`: a pressure, MPa, on every face raised to `test.confinement`
    /// ([`crate::lab::hydrostatic`]). Explicit.
    Hydrostatic,
    /// `triaxial`: a confining pressure σ_c, MPa, then axial compression of a cylinder
    /// ([`crate::lab::triaxial`]). Explicit.
    Triaxial,
    /// `three-point-bending`: a notched prism on elastic arms, loaded at mid-span; the
    /// load–CMOD curve ([`crate::lab::bending`]). Explicit.
    ThreePointBending,
}

impl TestKind {
    /// Every test kind, in the order of the user guide.
    pub const ALL: [TestKind; 7] = [
        TestKind::UnconfinedCompression,
        TestKind::UniaxialStrain,
        TestKind::DirectTension,
        TestKind::FreeVibration,
        TestKind::Hydrostatic,
        TestKind::Triaxial,
        TestKind::ThreePointBending,
    ];

    /// The case-file name: `unconfined-compression`, `uniaxial-strain`, `direct-tension`,
    /// `free-vibration`, `hydrostatic`, `triaxial` or `three-point-bending`.
    pub const fn name(self) -> &'static str {
        match self {
            TestKind::UnconfinedCompression => "unconfined-compression",
            TestKind::UniaxialStrain => "uniaxial-strain",
            TestKind::DirectTension => "direct-tension",
            TestKind::FreeVibration => "free-vibration",
            TestKind::Hydrostatic => "hydrostatic",
            TestKind::Triaxial => "triaxial",
            TestKind::ThreePointBending => "three-point-bending",
        }
    }

    /// The test kind named `name` ([`Vocabulary::parse`]).
    pub fn parse(name: &str) -> Result<TestKind> {
        <TestKind as Vocabulary>::parse(name)
    }
}

impl Vocabulary for TestKind {
    const ALL: &'static [TestKind] = &TestKind::ALL;
    const WHAT: &'static str = "test kind";
    fn name(self) -> &'static str {
        TestKind::name(self)
    }
}

/// `test.platens`: how the platens of an unconfined compression hold the loaded faces z =
/// z_min and z = z_max.
///
/// The case-file choices of [`Platens`], the platen conditions of [`crate::lab::axial`], which
/// also has the grips of direct tension ([`Platens::Grips`], not a case-file choice): each
/// variant maps to the [`Platens`] variant of the same name ([`CompressionPlatens::platens`],
/// `From`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(try_from = "String", into = "&'static str")]
pub enum CompressionPlatens {
    /// `sliding` (the default): frictionless, non-tilting platens ([`Platens::Sliding`]).
    #[default]
    Sliding,
    /// `bonded`: platens bonded to the faces, no lateral motion, no rotation
    /// ([`Platens::Bonded`]).
    Bonded,
    /// `sliding-tilting`: frictionless platens, the top one on a spherical seat at its face
    /// centroid ([`Platens::SlidingTilting`]; a rigid tie of the explicit solver, so not with
    /// `solver.kind = "quasi-static"`).
    SlidingTilting,
}

impl CompressionPlatens {
    /// Every platen condition of a case file.
    pub const ALL: [CompressionPlatens; 3] = [
        CompressionPlatens::Sliding,
        CompressionPlatens::Bonded,
        CompressionPlatens::SlidingTilting,
    ];

    /// The case-file name: `sliding`, `bonded` or `sliding-tilting`.
    pub const fn name(self) -> &'static str {
        match self {
            CompressionPlatens::Sliding => "sliding",
            CompressionPlatens::Bonded => "bonded",
            CompressionPlatens::SlidingTilting => "sliding-tilting",
        }
    }

    /// The platen condition named `name` ([`Vocabulary::parse`]).
    pub fn parse(name: &str) -> Result<CompressionPlatens> {
        <CompressionPlatens as Vocabulary>::parse(name)
    }

    /// The axial test's platen condition: the [`Platens`] variant of the same name.
    pub const fn platens(self) -> Platens {
        match self {
            CompressionPlatens::Sliding => Platens::Sliding,
            CompressionPlatens::Bonded => Platens::Bonded,
            CompressionPlatens::SlidingTilting => Platens::SlidingTilting,
        }
    }
}

impl From<CompressionPlatens> for Platens {
    fn from(p: CompressionPlatens) -> Platens {
        p.platens()
    }
}

impl Vocabulary for CompressionPlatens {
    const ALL: &'static [CompressionPlatens] = &CompressionPlatens::ALL;
    const WHAT: &'static str = "platens";
    fn name(self) -> &'static str {
        CompressionPlatens::name(self)
    }
}

/// `solver.kind`: which solver runs the test.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(try_from = "String", into = "&'static str")]
pub enum SolverKind {
    /// `explicit` (the default): central-difference dynamics with the stable (or a fixed) time
    /// step, s, and optional mass scaling ([`crate::solver::Explicit`]).
    #[default]
    Explicit,
    /// `quasi-static`: incremental Newton iterations in platen-strain steps, no inertia
    /// ([`crate::solver::quasi_static::QuasiStatic`]; compression and tension only).
    QuasiStatic,
}

impl SolverKind {
    /// Both solvers.
    pub const ALL: [SolverKind; 2] = [SolverKind::Explicit, SolverKind::QuasiStatic];

    /// The case-file name: `explicit` or `quasi-static`.
    pub const fn name(self) -> &'static str {
        match self {
            SolverKind::Explicit => "explicit",
            SolverKind::QuasiStatic => "quasi-static",
        }
    }

    /// The solver named `name` ([`Vocabulary::parse`]).
    pub fn parse(name: &str) -> Result<SolverKind> {
        <SolverKind as Vocabulary>::parse(name)
    }
}

impl Vocabulary for SolverKind {
    const ALL: &'static [SolverKind] = &SolverKind::ALL;
    const WHAT: &'static str = "solver";
    fn name(self) -> &'static str {
        SolverKind::name(self)
    }
}

/// `solver.tangent = "consistent" | "secant" | "elastic"`: the quasi-static solver's
/// [`NewtonTangent`] (the variant of the same name).
impl Vocabulary for NewtonTangent {
    const ALL: &'static [NewtonTangent] = &[
        NewtonTangent::Consistent,
        NewtonTangent::Secant,
        NewtonTangent::Elastic,
    ];
    const WHAT: &'static str = "Newton tangent";
    fn name(self) -> &'static str {
        match self {
            NewtonTangent::Consistent => "consistent",
            NewtonTangent::Secant => "secant",
            NewtonTangent::Elastic => "elastic",
        }
    }
}

/// `output.vtu_encoding = "compressed" | "binary" | "ascii"`: [`VtuEncoding`] by its own
/// [`VtuEncoding::name`].
impl Vocabulary for VtuEncoding {
    const ALL: &'static [VtuEncoding] = &[
        VtuEncoding::Compressed,
        VtuEncoding::Binary,
        VtuEncoding::Ascii,
    ];
    const WHAT: &'static str = "VTU encoding";
    fn name(self) -> &'static str {
        VtuEncoding::name(self)
    }
}

/// `Display`, `TryFrom<String>` (for serde's `try_from`) and `Into<&'static str>` (for serde's
/// `into`) of the enums of this module, by their names.
macro_rules! by_name {
    ($($t:ident),*) => {$(
        impl fmt::Display for $t {
            fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str(self.name())
            }
        }

        impl TryFrom<String> for $t {
            type Error = Error;
            fn try_from(name: String) -> Result<$t> {
                $t::parse(&name)
            }
        }

        impl From<$t> for &'static str {
            fn from(v: $t) -> &'static str {
                v.name()
            }
        }
    )*};
}

by_name!(TestKind, CompressionPlatens, SolverKind);

#[cfg(test)]
mod tests {
    use super::*;

    /// Every value parses back from its name, the names are distinct, and `ALL` has no value
    /// twice.
    fn round_trip<T: Vocabulary>() {
        for (i, v) in T::ALL.iter().enumerate() {
            assert_eq!(T::parse(v.name()).unwrap(), *v, "{}", v.name());
            for w in &T::ALL[..i] {
                assert_ne!(w.name(), v.name());
            }
        }
    }

    #[test]
    fn every_value_round_trips_through_its_name() {
        round_trip::<TestKind>();
        round_trip::<CompressionPlatens>();
        round_trip::<SolverKind>();
        round_trip::<NewtonTangent>();
        round_trip::<VtuEncoding>();
    }

    #[test]
    fn the_names_are_the_case_file_words() {
        let names = |all: &[&str]| all.join(" ");
        assert_eq!(
            names(&TestKind::ALL.map(TestKind::name)),
            "unconfined-compression uniaxial-strain direct-tension free-vibration hydrostatic \
             triaxial three-point-bending"
        );
        assert_eq!(
            names(&CompressionPlatens::ALL.map(CompressionPlatens::name)),
            "sliding bonded sliding-tilting"
        );
        assert_eq!(
            names(&SolverKind::ALL.map(SolverKind::name)),
            "explicit quasi-static"
        );
        let tangents: Vec<&str> = NewtonTangent::ALL.iter().map(|t| t.name()).collect();
        assert_eq!(names(&tangents), "consistent secant elastic");
        assert_eq!(VtuEncoding::names_or(), "compressed, binary or ascii");
        // The defaults of the case file.
        assert_eq!(CompressionPlatens::default(), CompressionPlatens::Sliding);
        assert_eq!(SolverKind::default(), SolverKind::Explicit);
        assert_eq!(NewtonTangent::default(), NewtonTangent::Consistent);
        assert_eq!(VtuEncoding::default(), VtuEncoding::Compressed);
    }

    #[test]
    fn unknown_names_are_refused_listing_the_vocabulary() {
        let e = TestKind::parse("squash").unwrap_err().to_string();
        assert_eq!(
            e,
            "unknown test kind \"squash\" (expected unconfined-compression, uniaxial-strain, \
             direct-tension, free-vibration, hydrostatic, triaxial or three-point-bending)"
        );
        let e = CompressionPlatens::parse("glued").unwrap_err().to_string();
        assert_eq!(
            e,
            "unknown platens \"glued\" (expected sliding, bonded or sliding-tilting)"
        );
        let e = SolverKind::parse("implicit").unwrap_err().to_string();
        assert_eq!(
            e,
            "unknown solver \"implicit\" (expected explicit or quasi-static)"
        );
        let e = NewtonTangent::parse("newton").unwrap_err().to_string();
        assert_eq!(
            e,
            "unknown Newton tangent \"newton\" (expected consistent, secant or elastic)"
        );
        let e = VtuEncoding::parse("zip").unwrap_err().to_string();
        assert_eq!(
            e,
            "unknown VTU encoding \"zip\" (expected compressed, binary or ascii)"
        );
        // Exact: no other letter case, no surrounding blanks.
        assert!(SolverKind::parse("Explicit").is_err());
        assert!(SolverKind::parse(" explicit").is_err());
    }

    #[test]
    fn serde_uses_the_names() {
        for k in TestKind::ALL {
            let json = serde_json::to_string(&k).unwrap();
            assert_eq!(json, format!("\"{}\"", k.name()));
            assert_eq!(serde_json::from_str::<TestKind>(&json).unwrap(), k);
            assert_eq!(k.to_string(), k.name());
        }
        for p in CompressionPlatens::ALL {
            let json = serde_json::to_string(&p).unwrap();
            assert_eq!(json, format!("\"{}\"", p.name()));
            assert_eq!(
                serde_json::from_str::<CompressionPlatens>(&json).unwrap(),
                p
            );
            assert_eq!(p.to_string(), p.name());
        }
        for s in SolverKind::ALL {
            let json = serde_json::to_string(&s).unwrap();
            assert_eq!(json, format!("\"{}\"", s.name()));
            assert_eq!(serde_json::from_str::<SolverKind>(&json).unwrap(), s);
            assert_eq!(s.to_string(), s.name());
        }
        let e = serde_json::from_str::<SolverKind>("\"implicit\"")
            .unwrap_err()
            .to_string();
        assert!(e.contains("unknown solver \"implicit\""), "{e}");
    }

    #[test]
    fn compression_platens_map_to_the_axial_platens_of_the_same_name() {
        for p in CompressionPlatens::ALL {
            let q = Platens::from(p);
            assert_eq!(format!("{p:?}"), format!("{q:?}"));
        }
    }
}
