//! ringtire-sim: time integration and the co-simulation engine of the ring tyre model
//! (Appl. Sci. 2018, 8, 2064; corrected as in docs/MODEL.md, cited MODEL.md §n).
//!
//! - [`linear`]: exact per-harmonic discretisation (matrix exponential, Van Loan), its modal
//!   (real block-diagonal) form used by the engine, and the
//!   independent RK4 reference on the same matrices;
//! - [`expm`]: scaling-and-squaring Padé-13 matrix exponential without allocation;
//! - [`blocks`], [`model`]: per-harmonic M, G, C, K (rotating and fixed frame, MODEL.md §5-6); the engine
//!   takes them from the core's `ringtire::harmonic::assemble` (with its extensions);
//! - [`contact`]: planar road contact, its station law [`contact::station_load`] and road
//!   profiles;
//! - [`slave`]: [`TireSlave`], the engine the FMU wraps;
//! - [`scenarios`]: hammer, static deflection, rolling, cleat, pressure step.

// `unsafe` only where a `// SAFETY:` comment says why it is sound (the one kernel dispatch
// macro of `slave`), and every unsafe operation in its own block.
#![deny(unsafe_op_in_unsafe_fn)]
#![deny(clippy::undocumented_unsafe_blocks)]
// Dense small-matrix kernels index several arrays with one loop variable on purpose.
#![allow(clippy::needless_range_loop)]

pub mod blocks;
pub mod contact;
pub mod error;
pub mod expm;
mod kern;
pub mod linear;
pub mod model;
pub mod scenarios;
pub mod slave;
pub mod sweep;
pub mod tread;

pub use contact::{ContactParams, Road, RoadProfile};
pub use error::SimError;
pub use slave::{
    BlockMatrices, EngineState, HubCoupling, HubOutputs, HubRates, Kernels, SensorOutputs,
    SlaveConfig, SlaveInputs, SlaveOutputs, TireSlave, fnv1a, read_sealed, write_sealed,
};

/// The README's Rust examples, compiled and run as doctests.
#[cfg(doctest)]
#[doc = include_str!("../../../README.md")]
pub struct ReadmeDoctests;
