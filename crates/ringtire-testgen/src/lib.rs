//! ringtire-testgen: a second, independent formulation of the tyre's planar vibration, used to
//! generate test data for `ringtire-diagnose` that the diagnosis' own model did not write.
//!
//! - [`ring`]: the extensible belt ring on the extensible sidewall ring, discretised by finite
//!   differences on a staggered circumferential grid (not the harmonic expansion of the core),
//!   with the physical effects the diagnosis' catalogue names built in from their own physics
//!   (air cavity, compliant hub, local defect, nonlinear sidewall pressure law, sidewall
//!   pre-tension); modes classified from their shapes by a DFT.
//! - [`tire`]: the tyres (GL073A and two truck tyres not shipped in `data/tires/`), exported in
//!   the core's TOML parameter format.
//! - [`case`]: seeded hidden-effect cases written as modal-table CSV text with other labelling
//!   habits (unlabelled extras, doublets as one or two rows, missing modes, unknown noise).
//! - [`frf`]: hammer FRFs synthesised from the modes and shapes, written as UFF58.
//!
//! Nothing here depends on `ringtire`, `ringtire-diagnose` or `ringtire-ident`.

#![deny(unsafe_code)]

pub mod case;
pub mod frf;
pub mod ring;
pub mod tire;

pub use case::{Case, CaseOptions, Cause, generate};
pub use ring::{Effects, FdMode, Grid, ModeKind};
pub use tire::TireSpec;
