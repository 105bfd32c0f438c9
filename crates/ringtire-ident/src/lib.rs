//! ringtire-ident: measured data in, modal identification, parameter fit.
//!
//! Pipeline: readers ([`io`]) → FRFs ([`frf`]) → LSCE/LSCF poles ([`lsce`], [`lscf`]) →
//! stabilisation and pole selection ([`stabilization`]) → residues and shapes ([`lsfd`]) →
//! labelling ([`label`]) into a modal table ([`ema`]) → matching ([`matching`]) and fit
//! ([`fit`]) with the optimisers in [`optim`]; gross outliers of a fit ([`outliers`]). Data
//! formats: `FORMATS.md`.
#![deny(unsafe_code)]
// `!(x > 0.0)` is deliberate throughout: it also rejects NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod ema;
pub mod error;
pub mod fit;
pub mod frf;
pub mod io;
pub mod label;
pub mod lsce;
pub mod lscf;
pub mod lsfd;
pub mod matching;
pub mod optim;
pub mod outliers;
pub mod stabilization;
pub mod synth;

pub use error::{IdentError, ReadError};
