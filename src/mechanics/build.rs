//! Building a [`Model`] from a [`Mesostructure`] (its nodes, tets, facets and cell masses).

use super::model::{Masses, Model, ModelOptions};
use crate::error::{Error, Result};
use crate::law::FacetLaw;
use crate::mesostructure::Mesostructure;

impl ModelOptions {
    /// The options that match a mesostructure: its facet normal definition
    /// ([`Mesostructure::normal`]) and density ([`Mesostructure::density`], t/mm³), the default
    /// volumetric strain.
    pub fn for_mesostructure(meso: &Mesostructure) -> Self {
        ModelOptions {
            normal: meso.normal,
            density: meso.density,
            ..ModelOptions::default()
        }
    }
}

impl<L: FacetLaw> Model<L> {
    /// The mechanical model of a mesostructure: its node positions (mm), tets and facets, and
    /// its cell masses, lumped and 6×6 blocks (t, t·mm, t·mm²; formulation §5.2), with the law
    /// `law` on every facet. The masses are the physical ones (no mass scaling).
    ///
    /// `options.density` must be the mesostructure's density (t/mm³; its cell masses were
    /// computed with it), otherwise an [`Error`] names it;
    /// [`ModelOptions::for_mesostructure`] gives matching options. Other errors are those of
    /// [`Model::new`].
    pub fn from_mesostructure(meso: &Mesostructure, law: L, options: ModelOptions) -> Result<Self> {
        if options.density != meso.density {
            return Err(Error::param(
                "density",
                options.density,
                &format!(
                    "must be the mesostructure's density {:e} t/mm³, with which its cell masses \
                     were computed (ModelOptions::for_mesostructure gives matching options)",
                    meso.density
                ),
            ));
        }
        Model::new(
            law,
            meso.nodes.positions.clone(),
            meso.tets.clone(),
            &meso.facets,
            Masses {
                lumped: meso.cells.mass_lumped.clone(),
                block: Some(meso.cells.mass_block.clone()),
            },
            options,
        )
    }
}
