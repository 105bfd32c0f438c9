//! Tyre parameter sets of the generator, in the paper's symbols (SI units, per unit length where
//! the paper's Eq. 37 puts them: MODEL.md §1), and their export in the core's TOML parameter format.
//!
//! The generator's convention: R_s = R, the spring length elements L1 = L2 = R and the wheel
//! spring radius r_w = R (MODEL.md §8), strain convention χ = 1 (Eq. 7 literally).

/// One tyre: the baseline physics (belt ring, sidewall ring, two spring families, linear
/// pressure law of Eq. 47) plus the wheel and rim data the effects need.
#[derive(Clone, Debug, PartialEq)]
pub struct TireSpec {
    pub name: String,
    /// Belt radius R (= R_s), m.
    pub radius_m: f64,
    /// Belt width b, m (the width the inflation pressure acts on).
    pub belt_width_m: f64,
    /// Belt mass per unit length ρA, kg/m.
    pub belt_mass_per_length: f64,
    /// Belt extensional stiffness EA, N.
    pub belt_ea_n: f64,
    /// Belt bending stiffness EI, N·m².
    pub belt_ei_nm2: f64,
    /// Sidewall mass per unit length m_s, kg/m.
    pub side_mass_per_length: f64,
    /// Sidewall extensional stiffness E_sA_s, N.
    pub side_ea_n: f64,
    /// Sidewall bending stiffness E_sI_s, N·m².
    pub side_ei_nm2: f64,
    /// Spring stiffnesses per unit length at `reference_pressure_pa`, N/m²:
    /// [k_sr1, k_sr2, k_sθ1, k_sθ2].
    pub springs_n_per_m2: [f64; 4],
    /// Reference pressure p0 of Eq. 47, Pa.
    pub reference_pressure_pa: f64,
    /// Eq. 47 coefficients [AA, BB, CC, DD], N/m² per Pa: k(p) = k(p0) + (p − p0)·coef.
    pub pressure_coefs: [f64; 4],
    /// Wheel mass, kg, and polar moment of inertia, kg·m² (used when the hub is compliant).
    pub wheel_mass_kg: f64,
    pub wheel_inertia_kg_m2: f64,
    /// Rim (bead seat) radius, m: the inner wall of the air cavity.
    pub rim_radius_m: f64,
}

impl TireSpec {
    /// GL073A 16.00R20 (Appl. Sci. 2018, 8, 2064, Tables 1-3; EA, E_sA_s and the wheel as
    /// the reference choices of MODEL.md §8-9; 20-inch rim).
    pub fn gl073a() -> Self {
        Self {
            name: "GL073A 16.00R20".into(),
            radius_m: 0.65,
            belt_width_m: 0.35,
            belt_mass_per_length: 19.64,
            belt_ea_n: 1e10,
            belt_ei_nm2: 48.67,
            side_mass_per_length: 10.0,
            side_ea_n: 1e10,
            side_ei_nm2: 38.479,
            springs_n_per_m2: [7.111e6, 3.957e6, 1.087e6, 9.003e6],
            reference_pressure_pa: 8e5,
            pressure_coefs: [-6.371, -1.451, -1.537, -1.244],
            wheel_mass_kg: 100.0,
            wheel_inertia_kg_m2: 10.0,
            rim_radius_m: 0.254,
        }
    }

    /// A 315/80R22.5 long-haul truck tyre (overall diameter 1.076 m, 8.3 bar), with ring
    /// parameters of the published order for heavy radial tyres (belt ≈ 60 % of a 65 kg tyre on
    /// the belt ring) and a pressure law whose stiffnesses rise with pressure.
    pub fn truck_315_80r22_5() -> Self {
        Self {
            name: "315/80R22.5".into(),
            radius_m: 0.50,
            belt_width_m: 0.25,
            belt_mass_per_length: 12.4,
            belt_ea_n: 1e10,
            belt_ei_nm2: 35.0,
            side_mass_per_length: 6.0,
            side_ea_n: 1e10,
            side_ei_nm2: 25.0,
            springs_n_per_m2: [6.5e6, 4.2e6, 1.3e6, 8.0e6],
            reference_pressure_pa: 8.3e5,
            pressure_coefs: [4.0, 1.8, 0.9, 2.5],
            wheel_mass_kg: 48.0,
            wheel_inertia_kg_m2: 3.5,
            rim_radius_m: 0.286,
        }
    }

    /// A 12R22.5 regional truck tyre (overall diameter 1.085 m, 9.0 bar), as above.
    pub fn truck_12r22_5() -> Self {
        Self {
            name: "12R22.5".into(),
            radius_m: 0.505,
            belt_width_m: 0.22,
            belt_mass_per_length: 11.5,
            belt_ea_n: 1e10,
            belt_ei_nm2: 30.0,
            side_mass_per_length: 5.5,
            side_ea_n: 1e10,
            side_ei_nm2: 22.0,
            springs_n_per_m2: [6.0e6, 3.8e6, 1.15e6, 7.5e6],
            reference_pressure_pa: 9.0e5,
            pressure_coefs: [3.5, 1.5, 0.8, 2.2],
            wheel_mass_kg: 45.0,
            wheel_inertia_kg_m2: 3.2,
            rim_radius_m: 0.286,
        }
    }

    /// The three tyres the cases draw from.
    pub fn all() -> Vec<TireSpec> {
        vec![
            Self::gl073a(),
            Self::truck_315_80r22_5(),
            Self::truck_12r22_5(),
        ]
    }

    /// File name stem of the tyre's parameter file: the name in lower case, letters and digits
    /// kept, everything else `_`, of its first word (`315/80R22.5` → `315_80r22_5`).
    pub fn file_stem(&self) -> String {
        let s: String = self
            .name
            .split_whitespace()
            .next()
            .unwrap_or(&self.name)
            .chars()
            .map(|c| {
                if c.is_ascii_alphanumeric() {
                    c.to_ascii_lowercase()
                } else {
                    '_'
                }
            })
            .collect();
        s
    }

    /// Spring stiffnesses of the linear pressure law (Eq. 47) at `pressure_pa`, N/m².
    pub fn linear_springs(&self, pressure_pa: f64) -> [f64; 4] {
        std::array::from_fn(|i| {
            self.springs_n_per_m2[i]
                + (pressure_pa - self.reference_pressure_pa) * self.pressure_coefs[i]
        })
    }

    /// This parameter set as a core parameter file (`data/tires/*.toml` layout, every key with
    /// its unit; R_s = L1 = L2 = r_w = R, χ = 1, modal damping, no extensions): what the
    /// diagnosis is given as the nominal tyre.
    pub fn to_core_toml(&self) -> String {
        let r = self.radius_m;
        let [k1, k2, k3, k4] = self.springs_n_per_m2;
        let [aa, bb, cc, dd] = self.pressure_coefs;
        format!(
            "# {name}: nominal parameters written by ringtire-testgen\n\
             [geometry]\n\
             belt_radius_m = {r:?}\n\
             sidewall_radius_m = {r:?}\n\
             belt_width_m = {b:?}\n\n\
             [belt]\n\
             mass_per_length_kg_per_m = {ra:?}\n\
             bending_stiffness_n_m2 = {ei:?}\n\
             extensional_stiffness_n = {ea:?}\n\n\
             [sidewall]\n\
             mass_per_length_kg_per_m = {ms:?}\n\
             bending_stiffness_n_m2 = {esis:?}\n\
             extensional_stiffness_n = {esas:?}\n\n\
             [springs]\n\
             k_sr1_n_per_m2 = {k1:?}\n\
             k_sr2_n_per_m2 = {k2:?}\n\
             k_st1_n_per_m2 = {k3:?}\n\
             k_st2_n_per_m2 = {k4:?}\n\n\
             [pressure_law]\n\
             reference_pressure_pa = {p0:?}\n\
             aa = {aa:?}\n\
             bb = {bb:?}\n\
             cc = {cc:?}\n\
             dd = {dd:?}\n\n\
             [wheel]\n\
             mass_kg = {mw:?}\n\
             inertia_kg_m2 = {iw:?}\n\
             spring_radius_m = {r:?}\n\n\
             [conventions]\n\
             chi = 1.0\n\
             l1_m = {r:?}\n\
             l2_m = {r:?}\n\n\
             [damping]\n\
             model = \"modal\"\n\
             alpha_r_per_s = 0.0\n\
             beta_r_s = 0.0\n\
             zeta = 0.02\n\n\
             [extensions]\n",
            name = self.name,
            b = self.belt_width_m,
            ra = self.belt_mass_per_length,
            ei = self.belt_ei_nm2,
            ea = self.belt_ea_n,
            ms = self.side_mass_per_length,
            esis = self.side_ei_nm2,
            esas = self.side_ea_n,
            p0 = self.reference_pressure_pa,
            mw = self.wheel_mass_kg,
            iw = self.wheel_inertia_kg_m2,
        )
    }
}
