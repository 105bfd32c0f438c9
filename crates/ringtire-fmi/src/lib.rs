//! `ringtire-fmi`: the RingTire FMI 2.0 Co-Simulation slave.
//!
//! Data flow: [`variables`] (THE variable table) → `build.rs` renders and validates
//! `modelDescription.xml` ([`description`]) → [`instance::Instance`] (state machine, value
//! reference dispatch, sub-stepping, FMU state, serialisation, directional derivatives) owning
//! the engine `ringtire_sim::TireSlave`, configured through [`setup`] → [`ffi`] (the C ABI, the
//! only `unsafe` in the crate) → [`pack::pack_fmu`] writes `RingTire.fmu`.
#![deny(unsafe_code)]

pub mod description;
pub mod ffi;
pub mod instance;
pub mod pack;
pub mod resources;
pub mod setup;
pub mod variables;

pub use instance::{GUID, MODEL_DESCRIPTION};
pub use pack::pack_fmu;
