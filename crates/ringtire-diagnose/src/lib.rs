//! ringtire-diagnose: shows what the tyre simulation gets wrong, names the missing physical
//! effect, extends the model with it and measures the gain on held-out data (issue 5).
//!
//! Pipeline ([`diagnose()`]):
//! 1. baseline fit of the ring model (Eq. 39 with the Eq. 47 pressure law; Table-1 unknowns and
//!    AA..DD free) or of the beam of Eq. 1; per-mode measured vs predicted table;
//! 2. every applicable [`causes::Cause`] of the catalogue is fitted on top (DE on its own few
//!    parameters from the baseline optimum, then LM on all);
//! 3. held-out comparison (with ≥ 3 pressures: leave-one-interior-pressure-out pooled with an
//!    interleaved mode split — leaving an end pressure out would test extrapolation of the
//!    pressure law, not physics; otherwise the mode split alone) and a χ² / F test against the
//!    noise; greedy forward selection, with a joint fit of pairs when no single cause passes,
//!    names one or more causes;
//! 4. the gain 1 − after/before with a seeded bootstrap uncertainty, and the extended parameter file;
//! 5. whether the misfit is explained: goodness of fit and residual trends of the baseline and
//!    of the final model against the noise, and the extra measured modes left without a
//!    partner. The verdict names a cause only when the extended model is within the noise;
//!    `none` when the baseline is; otherwise `unexplained`, with the reasons in `warnings`.
//!
//! Rows with an empty `n` or `family` (cavity and wheel/hub peaks, a split doublet's other
//! member) are read ([`table::UnassignedRow`]) and matched to the modes of each candidate model
//! that no labelled row claims (`fitting`). The noise is `--noise`, the identification's
//! per-mode uncertainty, or a roughness estimate of the residuals that a smooth model error does
//! not inflate ([`stats::roughness_noise`]); never the rms of the residuals.
//!
//! One physics implementation: [`model::TireModel`] is a parameter adapter (the paper's symbols,
//! `to_params`/`from_params`) whose modes are the core's (`ringtire::modal::structural_modes`,
//! `ringtire::beam`); the optimisers are `ringtire_ident::optim` (unit-box adapter in `optim`);
//! the modal table is the core's `ringtire::modal_table` format.

#![deny(unsafe_code)]

pub mod causes;
pub mod diagnose;
pub mod error;
pub mod fitting;
pub mod frf;
pub mod model;
mod optim;
mod plots;
pub mod report;
pub mod stats;
pub mod synth;
pub mod table;

pub use diagnose::{DiagnoseOptions, diagnose};
pub use error::DiagnoseError;
pub use fitting::{Budget, FreeParam};
pub use model::{ModelKind, TireModel};
pub use report::Report;
pub use table::{Frf, MAX_HARMONIC, Measured, ModalRow, UnassignedRow};
