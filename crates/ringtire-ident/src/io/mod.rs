//! Readers and writers (FORMATS.md): UFF58 ASCII/binary, FRF CSV, time-series CSV, sidecar
//! TOML. The modal table is the core's `ringtire::modal_table` format.

pub mod csv;
mod records;
pub mod sidecar;
pub mod timeseries;
pub mod uff;

pub use csv::{parse_frf_csv, read_frf_csv, write_frf_csv};
pub use sidecar::Sidecar;
pub use timeseries::{
    H1Options, TimeSeries, Window, h1, parse_timeseries_csv, read_timeseries_csv,
};
pub use uff::{parse_uff, parse_uff_with_notes, read_uff, read_uff_with_notes, write_uff_ascii};
