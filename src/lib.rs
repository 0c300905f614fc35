//! # epiflex
//!
//! Mechanics of epithelial tissue cross-sections: the discrete 2D vertex model
//! of a chain of quadrilateral cells with apical, basal and lateral surface
//! tensions, an area term, a bending basement membrane and an elastic stroma,
//! under periodic boundaries and imposed strain (Andrensek & Krajnc, "Emergent
//! epithelial elasticity governed by interfacial surface mechanics and
//! substrate interaction"; conventions fixed by docs/model.md).
//!
//! ```
//! use epiflex::{Model, Params, Tissue};
//! let p = Params { gamma: 4.0, strain: 0.02, ..Params::new(12) };
//! let model = Model::new(&p)?;
//! let flat = Tissue::flat(&p)?;
//! println!("E = {}, mu = {}", model.energy(&flat), model.load(&flat));
//! # Ok::<(), epiflex::Error>(())
//! ```

// Index loops over coupled arrays (dofs, gradients, stencils) read like the
// formulas they implement; iterator chains would hide the indices.
#![allow(clippy::needless_range_loop)]

pub mod branch;
pub mod cancel;
pub mod commands;
pub mod contact;
pub mod continuation;
pub(crate) mod diagnostics;
pub(crate) mod edges;
pub mod energy;
pub mod error;
pub mod figures;
pub mod files;
pub(crate) mod geometry;
pub mod infer;
pub mod io;
pub mod measure;
pub mod minimize;
pub mod modes;
pub(crate) mod numeric;
pub mod params;
pub mod plot;
pub mod relax;
pub mod render;
pub mod ring;
pub mod schema;
pub mod stability;
pub mod sweep;
pub mod theory;
pub mod tissue;

pub use edges::Edge;
pub use energy::Model;
pub use error::{Error, Result};
pub use modes::Phase;
pub use numeric::Real;
pub use params::{Params, StrainReference, Stroma};
pub use tissue::Tissue;
