//! THE variable table of the RingTire FMU: the only place the FMI interface is written down.
//!
//! Standard library and the core's parameter table only: `build.rs` includes this file with
//! `#[path]` to render and validate `modelDescription.xml`, and the instance dispatches
//! `fmi2Get*/fmi2Set*` through the same rows.
//!
//! Value references are explicit and stable (never renumber a row; add new ones at free numbers).
//! They are unique per base type *and* across the whole table, so a log line naming a value
//! reference is unambiguous. Layout:
//!
//! | range | content |
//! |---|---|
//! | Real 1..=13      | inputs (hub motion, hub forces, belt point load, road) |
//! | Real 20..=25     | simulation parameters (pressure, internal step, load angle, contact) |
//! | Real 100..=114   | global outputs |
//! | Real 200..=215   | `sensor_angle[i]` |
//! | Real 300..=395   | sensor outputs, `300 + 16·k + (i−1)` for field k |
//! | Real 500..       | tire parameters by the paper's symbol |
//! | Integer 1000..   | `harmonics`, `hub_coupling`, `contact_points` |
//! | Boolean 2000..   | `contact_enabled`, `damping_enabled` |
//! | String 3000..    | `tire_file`, `road_profile_file` |
//!
//! Units and symbols follow Appl. Sci. 2018, 8, 2064 as corrected in docs/MODEL.md §1
//! (k in N/m² per unit length, EI in N·m², m_s in kg/m).

use ringtire::params::{SYMBOL_INFO, TireParams};

/// FMI 2.0 base type of a scalar variable.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum VarType {
    Real,
    Integer,
    Boolean,
    String,
}

/// FMI 2.0 causality (only the ones this FMU uses).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Causality {
    Parameter,
    CalculatedParameter,
    Input,
    Output,
    Local,
}

/// FMI 2.0 variability.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Variability {
    Constant,
    Fixed,
    Tunable,
    Discrete,
    Continuous,
}

/// FMI 2.0 `initial` attribute; `None` = attribute absent (inputs).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Initial {
    None,
    Exact,
    Approx,
    Calculated,
}

/// Start value. `Start::None` for calculated outputs.
#[derive(Clone, Debug, PartialEq)]
pub enum Start {
    None,
    Real(f64),
    Integer(i32),
    Boolean(bool),
    String(&'static str),
}

/// One field of the engine's per-step inputs (`ringtire_sim::SlaveInputs`, SI units).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum InputField {
    HubX,
    HubZ,
    HubVx,
    HubVz,
    WheelOmega,
    HubFx,
    HubFz,
    HubMy,
    BeltLoadRadial,
    BeltLoadTangential,
    RoadHeight,
    RoadSlope,
    /// Tunable parameter, forwarded to the engine as an input each step.
    InflationPressure,
}

/// Number of [`InputField`]s (index = discriminant).
pub const N_INPUTS: usize = 13;

impl InputField {
    /// Every input, in discriminant order.
    pub const ALL: [InputField; N_INPUTS] = [
        InputField::HubX,
        InputField::HubZ,
        InputField::HubVx,
        InputField::HubVz,
        InputField::WheelOmega,
        InputField::HubFx,
        InputField::HubFz,
        InputField::HubMy,
        InputField::BeltLoadRadial,
        InputField::BeltLoadTangential,
        InputField::RoadHeight,
        InputField::RoadSlope,
        InputField::InflationPressure,
    ];
}

/// One field of the engine's outputs (`ringtire_sim::SlaveOutputs`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OutputField {
    FxHub,
    FzHub,
    MyHub,
    HubX,
    HubZ,
    HubVx,
    HubVz,
    ContactLength,
    ContactCenter,
    Deflection,
    TotalEnergy,
    EffectiveRollingRadius,
    LongitudinalSlip,
    ContactPointX,
    ContactPointZ,
}

/// One field of `ringtire_sim::SensorOutputs`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SensorField {
    BeltUr,
    BeltUt,
    BeltVr,
    BeltAr,
    SideUr,
    SideUt,
}

/// A configuration value fixed at initialisation (`ringtire_sim::SlaveConfig` / `ContactParams`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ConfigField {
    InternalStep,
    BeltLoadAngle,
    BeltLoadHalfWidth,
    ContactTreadStiffness,
    ContactTreadDamping,
    ContactFrictionMu,
    ContactSlipRegularisation,
    ContactWindowHalfAngle,
    Harmonics,
    HubCoupling,
    ContactPoints,
    ContactEnabled,
    DampingEnabled,
    TireFile,
    RoadProfileFile,
}

/// What a row is bound to inside the slave.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Binding {
    Input(InputField),
    Output(OutputField),
    Sensor(usize, SensorField),
    /// `sensor_angle[i]`, 0-based index.
    SensorAngle(usize),
    Config(ConfigField),
    /// A `ringtire::params::TireParams` symbol (`set_symbol`/`get_symbol`).
    TireParam(&'static str),
}

/// One scalar variable.
#[derive(Clone, Debug)]
pub struct Var {
    pub name: String,
    pub vr: u32,
    pub ty: VarType,
    pub causality: Causality,
    pub variability: Variability,
    pub initial: Initial,
    /// Unit name declared in `UnitDefinitions` (Real only; `""` for other types).
    pub unit: &'static str,
    pub start: Start,
    pub description: String,
    pub binding: Binding,
    /// Enumeration-like integer: allowed (min, max).
    pub int_range: Option<(i32, i32)>,
    /// Real: declared (min, max) of `modelDescription.xml`, either end optional.
    pub real_range: Option<(Option<f64>, Option<f64>)>,
}

/// Unit definitions: (name, [kg, m, s, A, K, mol, cd, rad] exponents). Every Real unit must be here.
pub const UNITS: &[(&str, [i8; 8])] = &[
    ("1", [0, 0, 0, 0, 0, 0, 0, 0]),
    ("m", [0, 1, 0, 0, 0, 0, 0, 0]),
    ("m/s", [0, 1, -1, 0, 0, 0, 0, 0]),
    ("m/s2", [0, 1, -2, 0, 0, 0, 0, 0]),
    ("s", [0, 0, 1, 0, 0, 0, 0, 0]),
    ("kg", [1, 0, 0, 0, 0, 0, 0, 0]),
    ("kg/m", [1, -1, 0, 0, 0, 0, 0, 0]),
    ("kg.m2", [1, 2, 0, 0, 0, 0, 0, 0]),
    ("N", [1, 1, -2, 0, 0, 0, 0, 0]),
    ("N.m", [1, 2, -2, 0, 0, 0, 0, 0]),
    ("J", [1, 2, -2, 0, 0, 0, 0, 0]),
    ("N/m", [1, 0, -2, 0, 0, 0, 0, 0]),
    ("N/m2", [1, -1, -2, 0, 0, 0, 0, 0]),
    ("N.s/m2", [1, -1, -1, 0, 0, 0, 0, 0]),
    ("N.m2", [1, 3, -2, 0, 0, 0, 0, 0]),
    ("Pa", [1, -1, -2, 0, 0, 0, 0, 0]),
    ("rad", [0, 0, 0, 0, 0, 0, 0, 1]),
    ("rad/s", [0, 0, -1, 0, 0, 0, 0, 1]),
    ("1/s", [0, 0, -1, 0, 0, 0, 0, 0]),
    ("1/Pa", [-1, 1, 2, 0, 0, 0, 0, 0]),
    ("N.m/rad", [1, 2, -2, 0, 0, 0, 0, -1]),
];

/// Tire parameters, one per `TireParams::SYMBOLS` entry, in its order: (paper symbol, value
/// reference). Unit, start value (`TireParams::gl073a()`) and description come from the core's
/// `ringtire::params::SYMBOL_INFO` (`tire_param_row`); the test `tire_param_rows_match_core`
/// pins the order. Extension symbols: writing a value different from the current one enables
/// that extension (see `ringtire::extensions`).
pub const TIRE_PARAMS: &[(&str, u32)] = &[
    ("R", 500),
    ("R_s", 501),
    ("b", 502),
    ("rhoA", 503),
    ("m_s", 504),
    ("EI", 505),
    ("EsIs", 506),
    ("EA", 507),
    ("EsAs", 508),
    ("k_sr1", 509),
    ("k_sr2", 510),
    ("k_st1", 511),
    ("k_st2", 512),
    ("p0", 513),
    ("AA", 514),
    ("BB", 515),
    ("CC", 516),
    ("DD", 517),
    ("m_w", 518),
    ("I_w", 519),
    ("r_w", 520),
    ("chi", 521),
    ("L1", 522),
    ("L2", 523),
    ("alpha_R", 524),
    ("beta_R", 525),
    ("zeta", 526),
    ("AA2", 527),
    ("BB2", 528),
    ("CC2", 529),
    ("DD2", 530),
    ("cav_c", 531),
    ("cav_R", 532),
    ("cav_m", 533),
    ("cav_k", 534),
    ("cav_gas", 543),
    ("eta_s", 535),
    ("nu_m", 536),
    ("nu_angle", 537),
    ("nu_k", 538),
    ("k_hub", 539),
    ("k_hub_rot", 540),
    ("h_sec", 541),
    ("v_rated", 542),
];

/// The FMI unit (a name of [`UNITS`]) of a unit as the core's symbol table spells it; `None`
/// when the table has no unit of that dimension (the build then fails naming the symbol).
pub fn fmi_unit(core_unit: &str) -> Option<&'static str> {
    Some(match core_unit {
        "m" => "m",
        "kg/m" => "kg/m",
        "N m^2" => "N.m2",
        "N" => "N",
        "N/m^2" => "N/m2",
        "Pa" => "Pa",
        // (N/m²)/Pa: a stiffness per unit length per pascal is dimensionless
        "N/m^2/Pa" | "-" => "1",
        "N/m^2/Pa^2" => "1/Pa",
        "kg" => "kg",
        "kg m^2" => "kg.m2",
        "1/s" => "1/s",
        "s" => "s",
        "m/s" => "m/s",
        "rad" => "rad",
        "N/m" => "N/m",
        "N m/rad" => "N.m/rad",
        _ => return None,
    })
}

/// The row of tire parameter `symbol` at value reference `vr`: unit, start value and
/// description from the core.
fn tire_param_row(symbol: &'static str, vr: u32, defaults: &TireParams) -> Var {
    let info = SYMBOL_INFO.iter().find(|i| i.name == symbol);
    let (unit, doc) = match info {
        Some(i) => (fmi_unit(i.unit).unwrap_or(i.unit), i.doc),
        None => ("", "not in ringtire::params::SYMBOL_INFO"),
    };
    let start = defaults.get_symbol(symbol).unwrap_or(f64::NAN);
    fixed_real(symbol, vr, unit, start, Binding::TireParam(symbol), doc)
}

/// Smallest fraction of its value at p0 a sidewall spring may fall to inside the valid pressure
/// range; equal to `ringtire::params::MIN_STIFFNESS_FRACTION` (pinned by a test).
pub const MIN_STIFFNESS_FRACTION: f64 = 0.1;

/// Valid `inflation_pressure` range \[Pa\] of the default tire (`TireParams::gl073a()`):
/// (min, max), max `None` when unbounded, for the linear Eq. 47 (no quadratic term by default);
/// a test pins it to the core's `TireParams::valid_pressure_range`.
pub fn default_pressure_range() -> (f64, Option<f64>) {
    let defaults = TireParams::gl073a();
    let get = |sym: &str| defaults.get_symbol(sym).unwrap_or(f64::NAN);
    let p0 = get("p0");
    let (mut lo, mut hi) = (0.0f64, f64::INFINITY);
    for (k, c) in [
        ("k_sr1", "AA"),
        ("k_sr2", "BB"),
        ("k_st1", "CC"),
        ("k_st2", "DD"),
    ] {
        // k(p) = K + (p − p0)·c ≥ F·K
        let (k, c) = (get(k), get(c));
        let end = p0 - (1.0 - MIN_STIFFNESS_FRACTION) * k / c;
        if c > 0.0 {
            lo = lo.max(end);
        } else if c < 0.0 {
            hi = hi.min(end);
        }
    }
    (lo, hi.is_finite().then_some(hi))
}

/// Real value references of the tire-parameter rows start here.
pub const TIRE_PARAM_VR_BASE: u32 = 500;
/// Sensor output value reference: `SENSOR_VR_BASE + 16·k + i` (k = field index, i = 0-based sensor).
pub const SENSOR_VR_BASE: u32 = 300;
/// Number of sensors.
pub const N_SENSORS: usize = 16;

/// Default sensor angles: equally spaced, sensor 1 at the contact (φ = −π/2, fixed frame,
/// counter-clockwise from +X), sensor i at −π/2 + (i−1)·2π/16.
pub fn default_sensor_angle(i: usize) -> f64 {
    -std::f64::consts::FRAC_PI_2 + (i as f64) * 2.0 * std::f64::consts::PI / N_SENSORS as f64
}

const SENSOR_FIELDS: [(SensorField, &str, &str, &str); 6] = [
    (
        SensorField::BeltUr,
        "belt_ur",
        "m",
        "belt radial displacement u_r at the sensor angle (outward +)",
    ),
    (
        SensorField::BeltUt,
        "belt_ut",
        "m",
        "belt tangential displacement u_theta at the sensor angle (counter-clockwise +)",
    ),
    (
        SensorField::BeltVr,
        "belt_vr",
        "m/s",
        "belt radial velocity at the sensor angle (fixed frame, outward +)",
    ),
    (
        SensorField::BeltAr,
        "belt_ar",
        "m/s2",
        "belt radial acceleration at the sensor angle (fixed frame, outward +)",
    ),
    (
        SensorField::SideUr,
        "side_ur",
        "m",
        "sidewall-ring radial displacement u_sr at the sensor angle",
    ),
    (
        SensorField::SideUt,
        "side_ut",
        "m",
        "sidewall-ring tangential displacement u_stheta at the sensor angle",
    ),
];

#[allow(clippy::too_many_arguments)]
fn row(
    name: &str,
    vr: u32,
    ty: VarType,
    causality: Causality,
    variability: Variability,
    initial: Initial,
    unit: &'static str,
    start: Start,
    description: &str,
    binding: Binding,
) -> Var {
    Var {
        name: name.to_string(),
        vr,
        ty,
        causality,
        variability,
        initial,
        unit,
        start,
        description: description.to_string(),
        binding,
        int_range: None,
        real_range: None,
    }
}

fn input(name: &str, vr: u32, unit: &'static str, field: InputField, description: &str) -> Var {
    row(
        name,
        vr,
        VarType::Real,
        Causality::Input,
        Variability::Continuous,
        Initial::None,
        unit,
        Start::Real(0.0),
        description,
        Binding::Input(field),
    )
}

fn output(name: &str, vr: u32, unit: &'static str, field: OutputField, description: &str) -> Var {
    row(
        name,
        vr,
        VarType::Real,
        Causality::Output,
        Variability::Continuous,
        Initial::Calculated,
        unit,
        Start::None,
        description,
        Binding::Output(field),
    )
}

fn fixed_real(name: &str, vr: u32, unit: &'static str, start: f64, b: Binding, d: &str) -> Var {
    row(
        name,
        vr,
        VarType::Real,
        Causality::Parameter,
        Variability::Fixed,
        Initial::Exact,
        unit,
        Start::Real(start),
        d,
        b,
    )
}

/// Default internal (engine) step, s.
pub const DEFAULT_INTERNAL_STEP: f64 = 1.0e-4;
/// Default number of harmonics N (n = 0..=N).
pub const DEFAULT_HARMONICS: i32 = 16;
/// Default inflation pressure, Pa (= p0 of GL073A, Table 1).
pub const DEFAULT_PRESSURE: f64 = 8.0e5;
/// Default resource file names inside `resources/`.
pub const DEFAULT_TIRE_FILE: &str = "gl073a.toml";
pub const DEFAULT_ROAD_FILE: &str = "cleat.csv";

/// Build the full table, in ModelVariables order.
pub fn variables() -> Vec<Var> {
    use InputField as I;
    use OutputField as O;
    let mut v = vec![
        input(
            "hub_x",
            1,
            "m",
            I::HubX,
            "hub (wheel-centre) longitudinal position, fixed frame, X forward; motion-in mode",
        ),
        input(
            "hub_z",
            2,
            "m",
            I::HubZ,
            "hub vertical position relative to the unloaded-tire rest height, Z up, at the communication point; over the step the hub moves on with hub_vz (or der(hub_z)); motion-in mode",
        ),
        input(
            "hub_vx",
            3,
            "m/s",
            I::HubVx,
            "hub longitudinal velocity (X forward); motion-in mode",
        ),
        input(
            "hub_vz",
            4,
            "m/s",
            I::HubVz,
            "hub vertical velocity (Z up) at the communication point; over the step it changes with der(hub_vz) when given; motion-in mode",
        ),
        input(
            "wheel_omega",
            5,
            "rad/s",
            I::WheelOmega,
            "wheel spin rate Omega, positive when rolling forward (hub_vx > 0); free rolling at Omega = hub_vx / effective_rolling_radius (not hub_vx / R); motion-in mode",
        ),
        input(
            "hub_fx",
            6,
            "N",
            I::HubFx,
            "longitudinal force applied to the wheel mass (Eq. 17e), X forward; force-in mode",
        ),
        input(
            "hub_fz",
            7,
            "N",
            I::HubFz,
            "vertical force applied to the wheel mass (Eq. 17f), Z up (a load is negative); force-in mode",
        ),
        input(
            "hub_my",
            8,
            "N.m",
            I::HubMy,
            "torque applied to the wheel about +Y (Eq. 17g); force-in mode",
        ),
        input(
            "belt_load_radial",
            9,
            "N",
            I::BeltLoadRadial,
            "point load on the belt at belt_load_angle, radial, outward + (hammer test: an inward blow is negative)",
        ),
        input(
            "belt_load_tangential",
            10,
            "N",
            I::BeltLoadTangential,
            "point load on the belt at belt_load_angle, tangential, counter-clockwise +",
        ),
        input(
            "road_height",
            11,
            "m",
            I::RoadHeight,
            "road height offset added to the road profile, Z up",
        ),
        input(
            "road_slope",
            12,
            "rad",
            I::RoadSlope,
            "road slope angle added to the profile slope",
        ),
        {
            let mut r = row(
                "inflation_pressure",
                20,
                VarType::Real,
                Causality::Parameter,
                Variability::Tunable,
                Initial::Exact,
                "Pa",
                Start::Real(DEFAULT_PRESSURE),
                "inflation pressure p (gauge); sidewall stiffness follows Eq. 47, pressure pre-tension Eq. 8; min/max: where every Eq. 47 spring of the default tire keeps >= 10 % of its p0 value (other tire parameters: checked at fmi2ExitInitializationMode)",
                Binding::Input(I::InflationPressure),
            );
            let (lo, hi) = default_pressure_range();
            r.real_range = Some((Some(lo), hi));
            r
        },
        fixed_real(
            "internal_step",
            21,
            "s",
            DEFAULT_INTERNAL_STEP,
            Binding::Config(ConfigField::InternalStep),
            "internal engine step; each communication step is sub-stepped with min(remaining, internal_step)",
        ),
        fixed_real(
            "belt_load_angle",
            22,
            "rad",
            0.0,
            Binding::Config(ConfigField::BeltLoadAngle),
            "fixed-frame angle of the belt point load, counter-clockwise from +X (0 = front, contact = -pi/2)",
        ),
        fixed_real(
            "belt_load_half_width",
            28,
            "rad",
            0.0,
            Binding::Config(ConfigField::BeltLoadHalfWidth),
            "half-width of the belt load patch (0 = point load; a patch weights harmonic n by sinc(n*alpha))",
        ),
        fixed_real(
            "contact_tread_stiffness",
            23,
            "N/m2",
            2.0e7,
            Binding::Config(ConfigField::ContactTreadStiffness),
            "radial tread (road contact) stiffness k_t per unit belt length",
        ),
        fixed_real(
            "contact_tread_damping",
            24,
            "N.s/m2",
            1.0e4,
            Binding::Config(ConfigField::ContactTreadDamping),
            "radial tread (road contact) damping c_t per unit belt length",
        ),
        fixed_real(
            "contact_friction_mu",
            25,
            "1",
            0.9,
            Binding::Config(ConfigField::ContactFrictionMu),
            "tread-road friction coefficient",
        ),
        fixed_real(
            "contact_slip_regularisation",
            26,
            "m/s",
            0.05,
            Binding::Config(ConfigField::ContactSlipRegularisation),
            "not used: friction is limited by the brush tread (tread shear deflection, stick/slide at mu times the pressure), which needs no regularisation; kept so that value references stay stable",
        ),
        fixed_real(
            "contact_window_half_angle",
            27,
            "rad",
            0.5,
            Binding::Config(ConfigField::ContactWindowHalfAngle),
            "half-angle of the contact station window around the contact angle -pi/2",
        ),
        output(
            "Fx_hub",
            100,
            "N",
            O::FxHub,
            "longitudinal force the tyre exerts on the wheel centre, wheel-centre frame, X forward; motion-in mode: mean over the last communication step (impulse / step size)",
        ),
        output(
            "Fz_hub",
            101,
            "N",
            O::FzHub,
            "vertical force the tyre exerts on the wheel centre, Z up (> 0 under static load); motion-in mode: mean over the last communication step (impulse / step size)",
        ),
        output(
            "My_hub",
            102,
            "N.m",
            O::MyHub,
            "moment the tyre exerts on the wheel about +Y; motion-in mode: mean over the last communication step",
        ),
        output(
            "hub_x_out",
            103,
            "m",
            O::HubX,
            "hub longitudinal position (force-in: computed; motion-in: the hub at the end of the step, moved on from hub_x)",
        ),
        output(
            "hub_z_out",
            104,
            "m",
            O::HubZ,
            "hub vertical position, Z up (force-in: computed; motion-in: the hub at the end of the step, moved on from hub_z)",
        ),
        output(
            "hub_vx_out",
            105,
            "m/s",
            O::HubVx,
            "hub longitudinal velocity (force-in: computed)",
        ),
        output(
            "hub_vz_out",
            106,
            "m/s",
            O::HubVz,
            "hub vertical velocity (force-in: computed; motion-in: at the end of the step)",
        ),
        output(
            "contact_length",
            107,
            "m",
            O::ContactLength,
            "length of the belt-road contact patch",
        ),
        output(
            "contact_center",
            108,
            "m",
            O::ContactCenter,
            "contact pressure centroid X, forward of the wheel centre",
        ),
        output(
            "deflection",
            109,
            "m",
            O::Deflection,
            "tyre deflection: road height under the wheel centre minus hub_z (compression +)",
        ),
        output(
            "total_energy",
            110,
            "J",
            O::TotalEnergy,
            "ring kinetic + elastic energy (fixed-frame Hamiltonian) + tread energy",
        ),
        output(
            "effective_rolling_radius",
            111,
            "m",
            O::EffectiveRollingRadius,
            "effective rolling radius r_e = hub_vx / wheel_omega at which Fx_hub = 0 for the current load and speed (steady brush patch, from the belt surface speed in the contact); R without contact",
        ),
        output(
            "longitudinal_slip",
            112,
            "1",
            O::LongitudinalSlip,
            "longitudinal slip (wheel_omega * effective_rolling_radius - hub_vx) / |hub_vx|, drive positive (|hub_vx| below 0.1 m/s counts as 0.1 m/s)",
        ),
        output(
            "contact_point_x",
            113,
            "m",
            O::ContactPointX,
            "contact point (pressure centroid of the road points under the patch) X, forward of the wheel centre, fixed frame; 0 without contact",
        ),
        output(
            "contact_point_z",
            114,
            "m",
            O::ContactPointZ,
            "contact point (pressure centroid of the road points under the patch) Z relative to the wheel centre, Z up (about minus the loaded radius); 0 without contact",
        ),
    ];
    // Tire parameters from the core's symbol table.
    let defaults = TireParams::gl073a();
    for &(sym, vr) in TIRE_PARAMS {
        v.push(tire_param_row(sym, vr, &defaults));
    }
    for i in 0..N_SENSORS {
        v.push(fixed_real(
            &format!("sensor_angle[{}]", i + 1),
            200 + i as u32,
            "rad",
            default_sensor_angle(i),
            Binding::SensorAngle(i),
            &format!(
                "fixed-frame angle of sensor {}, counter-clockwise from +X (contact at -pi/2)",
                i + 1
            ),
        ));
    }
    for (k, (field, fname, unit, d)) in SENSOR_FIELDS.iter().enumerate() {
        for i in 0..N_SENSORS {
            v.push(row(
                &format!("sensor[{}].{}", i + 1, fname),
                SENSOR_VR_BASE + (N_SENSORS * k + i) as u32,
                VarType::Real,
                Causality::Output,
                Variability::Continuous,
                Initial::Calculated,
                unit,
                Start::None,
                &format!("{d} (sensor {})", i + 1),
                Binding::Sensor(i, *field),
            ));
        }
    }
    let int_par = |name: &str, vr: u32, start: i32, range: (i32, i32), f: ConfigField, d: &str| {
        let mut r = row(
            name,
            vr,
            VarType::Integer,
            Causality::Parameter,
            Variability::Fixed,
            Initial::Exact,
            "",
            Start::Integer(start),
            d,
            Binding::Config(f),
        );
        r.int_range = Some(range);
        r
    };
    v.push(int_par(
        "harmonics",
        1000,
        DEFAULT_HARMONICS,
        (1, 200),
        ConfigField::Harmonics,
        "number of circumferential harmonics N of the modal expansion (n = 0..N)",
    ));
    v.push(int_par("hub_coupling", 1001, 0, (0, 1), ConfigField::HubCoupling,
        "hub coupling: 0 = motion in (hub_x, hub_z, hub_vx, hub_vz, wheel_omega in; Fx_hub, Fz_hub, My_hub out), 1 = force in (hub_fx, hub_fz, hub_my act on the wheel mass, hub motion out)"));
    v.push(int_par(
        "contact_points",
        1002,
        64,
        (3, 4096),
        ConfigField::ContactPoints,
        "number of contact stations over the contact window",
    ));
    let bool_par = |name: &str, vr: u32, start: bool, f: ConfigField, d: &str| {
        row(
            name,
            vr,
            VarType::Boolean,
            Causality::Parameter,
            Variability::Fixed,
            Initial::Exact,
            "",
            Start::Boolean(start),
            d,
            Binding::Config(f),
        )
    };
    v.push(bool_par(
        "contact_enabled",
        2000,
        true,
        ConfigField::ContactEnabled,
        "road contact on (false: free tire, e.g. hammer test on a suspended tire)",
    ));
    v.push(bool_par(
        "damping_enabled",
        2001,
        true,
        ConfigField::DampingEnabled,
        "structural damping on",
    ));
    let str_par = |name: &str, vr: u32, start: &'static str, f: ConfigField, d: &str| {
        row(
            name,
            vr,
            VarType::String,
            Causality::Parameter,
            Variability::Fixed,
            Initial::Exact,
            "",
            Start::String(start),
            d,
            Binding::Config(f),
        )
    };
    v.push(str_par(
        "tire_file",
        3000,
        DEFAULT_TIRE_FILE,
        ConfigField::TireFile,
        "tire parameter TOML; a relative path is resolved in the FMU's resources/ folder",
    ));
    v.push(str_par(
        "road_profile_file",
        3001,
        DEFAULT_ROAD_FILE,
        ConfigField::RoadProfileFile,
        "road profile CSV (distance_m,height_m); relative to resources/; empty string = flat road",
    ));
    v
}
