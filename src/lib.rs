//! # ringtire — flexible ring on an elastic continuous sidewall ring (physics core)
//!
//! Planar vibration model of a heavy-load radial tire after Ding et al., *Appl. Sci.* 2018, 8,
//! 2064 ("the paper"): a flexible belt ring (radius R) on a continuous sidewall ring (R_s) on a
//! wheel, joined by distributed radial/tangential springs, with inflation pre-tension, follower
//! pressure and rotation. The equations as implemented, the corrections of the paper
//! (E1-E22) and the reference tables are in the repository's `docs/MODEL.md` (cited MODEL.md §n).
//!
//! ## Model (corrected Eq. 17, rotating frame, per unit length)
//! * Belt (u_r, u_θ): bending EI/R⁴, extension (EA + χσ0A)/R², pre-tension σ0A = ρAΩ²R² + pbR
//!   (Eq. 8) through ½β², follower pressure −(pb/R)(u_r + u_θ′) / +(pb/R)(u_r′ − u_θ) (Eq. 13/14
//!   quadratic part; E8), springs k_sr1, k_sθ1 (length element L1), inertia ρA(ü − 2Ω×u̇ − Ω²u).
//! * Sidewall (u_sr, u_sθ): E_sI_s/R_s⁴, E_sA_s, centrifugal pre-tension m_sΩ²R_s² only (E5),
//!   Coriolis term 2Ωu̇_sr in 17d (**E1**), springs k_sr2, k_sθ2 to the wheel (L2).
//! * Wheel: x*, y* (rotating components, E10), γ, with 2πk_sθ2 L2 r_w² in 17g (**E3**), ∫₀^{2π} (E2).
//! * Harmonic expansion decouples n (MODEL.md §5): [`harmonic::assemble`] gives M_n, G_n, C_n, K_n; the
//!   fixed frame uses G̃ = G + 2ΩMD, K̃ = K + ΩGD + Ω²MD² (+ΩCD for material damping) (MODEL.md §6).
//! * In-extensible limit (EA, E_sA_s → ∞) by the exact map u_r = −u_θ′ (MODEL.md §5.4); at Ω = 0 with the
//!   wheel fixed it is the paper's Eq. 37-39 ([`closed_form`]), with the Eq. 42/43 signs swapped
//!   (**E16**: f_n1 is the in-phase family, V/V_s > 0). Rotation gives the closed form of MODEL.md §4:
//!   split 4nΩ/(1+n²) (rotating frame), 2nΩ(n²−1)/(n²+1) (fixed frame).
//!
//! ## Units and conventions adopted (MODEL.md §1, E11, E12)
//! SI throughout: k's in N/m² per unit length, EI in N·m², m_s in kg/m, p in Pa, AA-DD in N/m² per
//! Pa. R_s = R, L1 = R, L2 = r_w = R_s, χ = 1 by default (χ = 0 reproduces the printed Eq. 17;
//! the difference vanishes when in-extensible, E7). EA = E_sA_s = 1e10 N, m_w = 100 kg,
//! I_w = 10 kg·m² are placeholders (not in the paper). Pressure law Eq. 47 as printed
//! (k rises as p falls, E20); negate AA..DD for the opposite reading ([`params::PressureLawParams`]).
//! Fixed-frame angle φ counter-clockwise from +X, contact at φ = −π/2; forward waves travel with
//! the spin (+θ).
//!
//! ## Modules
//! [`params`] (TOML, symbols, pressure law) · [`extensions`] (cavity, quadratic pressure law,
//! sidewall pre-tension, nonuniformity, hub compliance) · [`damping`] (Rayleigh, modal) ·
//! [`harmonic`] · [`modal`] (eigen-analysis, fast path) · [`closed_form`] · [`beam`] (Eq. 1
//! baseline, E21) · [`frf`] · [`modal_table`] (CSV exchange format) · [`mode_class`] (family and direction of a
//! mode) · [`error`].
//!
//! ## Validity limits
//! Planar (in-plane) motion only; linear, small deformation about the inflated, spinning
//! equilibrium; axisymmetric tire (the nonuniformity extension is first order and neglects
//! cross-harmonic coupling); no contact stiffness in the modal model (a road spring couples all
//! harmonics, MODEL.md §6); no standing-wave critical speed (MODEL.md §9.8); the paper's cavity resonances are
//! only present with the cavity extension; damping is not from the paper (default modal ζ = 2 %).
#![deny(unsafe_code)]
#![warn(missing_docs)]
// Units are written in brackets, e.g. `[m]`, `[N/m²]`: not intra-doc links.
#![allow(rustdoc::broken_intra_doc_links)]

pub mod beam;
pub mod closed_form;
pub mod damping;
pub mod error;
pub mod extensions;
pub mod frf;
pub mod harmonic;
pub mod modal;
pub mod modal_table;
pub mod mode_class;
pub mod params;

pub use error::{ModelError, ParamError, TableError};
pub use harmonic::{
    DofKind, Frame, HarmonicBlock, ModelOptions, WheelBc, assemble, belt_load_vector, output_row,
};
pub use modal::{Mode, modes};
pub use modal_table::{ModalRow, ModalTable};
pub use mode_class::{Direction, Family};
pub use params::{OperatingPoint, TireParams};
