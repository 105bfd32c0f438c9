//! One FMU instance in safe Rust: the FMI 2.0 Co-Simulation state machine (FMI 2.0.4 §4.2.4),
//! value-reference dispatch through the variable table, sub-stepped `do_step`, FMU state
//! snapshots and their versioned serialisation, directional derivatives.
//!
//! `crate::ffi` turns C arguments into calls here; nothing here touches a raw pointer.

use crate::engine::{Engine, Inputs, Outputs, Setup, StepError};
use crate::resources::ResourceDir;
use crate::variables::{
    Binding, Causality, ConfigField, InputField, N_INPUTS, N_SENSORS, OutputField, SensorField,
    Start, Var, VarType, Variability,
};
use std::path::PathBuf;
use std::sync::OnceLock;

/// fmi2Status.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
#[repr(i32)]
pub enum Status {
    Ok = 0,
    Warning = 1,
    Discard = 2,
    Error = 3,
    Fatal = 4,
    Pending = 5,
}

/// States of the FMI 2.0 CS state machine (StepCanceled/StepInProgress never occur: no async step).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FmiState {
    Instantiated,
    InitializationMode,
    StepComplete,
    StepFailed,
    Terminated,
    Error,
}

/// Which FMI function is being called (for the allowed-state check and log lines).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Call {
    SetDebugLogging,
    SetupExperiment,
    EnterInitializationMode,
    ExitInitializationMode,
    Terminate,
    Reset,
    Get,
    Set,
    GetFMUstate,
    SetFMUstate,
    FreeFMUstate,
    Serialize,
    DeSerialize,
    GetDirectionalDerivative,
    SetRealInputDerivatives,
    GetRealOutputDerivatives,
    DoStep,
    CancelStep,
    GetStatus,
    FreeInstance,
}

impl Call {
    /// Allowed states per function (FMI 2.0.4 §4.2.4 table; Reference-FMUs' masks).
    pub fn allowed(self, s: FmiState) -> bool {
        use FmiState as S;
        let all = true;
        match self {
            Call::SetDebugLogging | Call::Reset | Call::FreeInstance => all,
            Call::GetFMUstate
            | Call::SetFMUstate
            | Call::FreeFMUstate
            | Call::Serialize
            | Call::DeSerialize => all,
            Call::SetupExperiment | Call::EnterInitializationMode => s == S::Instantiated,
            Call::ExitInitializationMode => s == S::InitializationMode,
            Call::Terminate => matches!(s, S::StepComplete | S::StepFailed),
            Call::Get | Call::GetDirectionalDerivative => s != S::Instantiated,
            Call::Set | Call::SetRealInputDerivatives => {
                matches!(s, S::Instantiated | S::InitializationMode | S::StepComplete)
            }
            Call::GetRealOutputDerivatives => {
                matches!(
                    s,
                    S::StepComplete | S::StepFailed | S::Terminated | S::Error
                )
            }
            Call::DoStep => s == S::StepComplete,
            Call::CancelStep => false, // only after fmi2DoStep returned fmi2Pending: never here
            Call::GetStatus => matches!(s, S::StepComplete | S::StepFailed | S::Terminated),
        }
    }
}

/// An error from a call: the status to return and one log line.
#[derive(Clone, Debug, PartialEq)]
pub struct CallError {
    pub status: Status,
    pub message: String,
}

fn err(message: impl Into<String>) -> CallError {
    CallError {
        status: Status::Error,
        message: message.into(),
    }
}

fn discard(message: impl Into<String>) -> CallError {
    CallError {
        status: Status::Discard,
        message: message.into(),
    }
}

pub type CallResult<T = ()> = Result<T, CallError>;

/// The variable table plus a dense value-reference index (built once, immutable afterwards).
pub struct Table {
    pub vars: Vec<Var>,
    by_vr: Vec<u16>,
    /// Compact copy of the dispatch fields, indexed by value reference (hot get/set path).
    slots: Vec<Option<Slot>>,
}

/// The dispatch fields of one row.
#[derive(Clone, Copy, Debug)]
pub struct Slot {
    pub ty: VarType,
    pub causality: Causality,
    pub binding: Binding,
}

impl Table {
    /// Row for (type, value reference).
    #[inline]
    pub fn lookup(&self, ty: VarType, vr: u32) -> Option<&Var> {
        let k = *self.by_vr.get(vr as usize)?;
        let v = self.vars.get(k as usize)?;
        (v.ty == ty).then_some(v)
    }

    /// Dispatch fields for (type, value reference).
    #[inline]
    pub fn slot(&self, ty: VarType, vr: u32) -> Option<Slot> {
        match self.slots.get(vr as usize) {
            Some(Some(s)) if s.ty == ty => Some(*s),
            _ => None,
        }
    }
}

/// The (immutable) table.
pub fn table() -> &'static Table {
    static T: OnceLock<Table> = OnceLock::new();
    T.get_or_init(|| {
        let vars = crate::variables::variables();
        let max = vars.iter().map(|v| v.vr).max().unwrap_or(0) as usize;
        let mut by_vr = vec![u16::MAX; max + 1];
        let mut slots = vec![None; max + 1];
        for (i, v) in vars.iter().enumerate() {
            by_vr[v.vr as usize] = i as u16;
            slots[v.vr as usize] = Some(Slot {
                ty: v.ty,
                causality: v.causality,
                binding: v.binding,
            });
        }
        Table { vars, by_vr, slots }
    })
}

/// GUID of this build (SHA-256 of the variable table's rendering, see build.rs).
pub const GUID: &str = include_str!(concat!(env!("OUT_DIR"), "/guid.txt"));
/// The generated model description.
pub const MODEL_DESCRIPTION: &str = include_str!(concat!(env!("OUT_DIR"), "/modelDescription.xml"));

/// Everything that makes up the FMU state (cloned for fmi2GetFMUstate).
#[derive(Clone)]
pub struct Data<E: Engine> {
    pub state: FmiState,
    pub params: E::Params,
    /// Tire parameters set explicitly by the master (re-applied when `tire_file` changes).
    overrides: Vec<(&'static str, f64)>,
    pub setup: Setup<E::Params>,
    pub tire_file: String,
    pub road_profile_file: String,
    pub inputs: Inputs,
    /// First input derivatives (fmi2SetRealInputDerivatives), cleared by fmi2SetReal.
    pub input_der: Inputs,
    pub engine: Option<E>,
    dirty: bool,
    pub out: Outputs,
    /// `out` is complete; otherwise only its hub part belongs to the current state (the rest
    /// is fetched from the engine on the first read that needs it, so a master that reads only
    /// the hub forces does not pay for sensors, patch and energy)
    out_complete: bool,
    pub time: f64,
    pub start_time: f64,
    pub stop_time: Option<f64>,
    pub last_successful_time: f64,
    pub wants_terminate: bool,
}

/// Host log sink: (status, category, message).
pub type LogFn = Box<dyn Fn(Status, &str, &str) + Send>;

/// One FMU instance.
pub struct Instance<E: Engine> {
    pub name: String,
    pub data: Data<E>,
    pub resources: Option<ResourceDir>,
    log_fn: LogFn,
    debug_logging: bool,
    categories: Vec<String>,
}

fn start_inputs() -> Inputs {
    let mut u = [0.0; N_INPUTS];
    for v in &table().vars {
        if let (Binding::Input(f), Start::Real(x)) = (v.binding, &v.start) {
            u[f as usize] = *x;
        }
    }
    u
}

/// The setup given by the start values of the table (what a fresh instance uses).
pub fn start_setup<P: Clone>(params: P) -> Setup<P> {
    let mut s = Setup {
        params,
        harmonics: 0,
        internal_step_s: 0.0,
        hub_coupling: 0,
        contact_enabled: true,
        tread_stiffness_n_per_m2: 0.0,
        tread_damping_ns_per_m2: 0.0,
        friction_mu: 0.0,
        slip_regularisation_mps: 0.0,
        window_half_angle_rad: 0.0,
        contact_points: 0,
        road_file: None,
        sensor_angles_rad: [0.0; N_SENSORS],
        belt_load_angle_rad: 0.0,
        belt_load_half_width_rad: 0.0,
        damping_enabled: true,
    };
    for v in &table().vars {
        match (v.binding, &v.start) {
            (Binding::SensorAngle(i), Start::Real(x)) => s.sensor_angles_rad[i] = *x,
            (Binding::Config(f), st) => {
                let _ = apply_config(&mut s, f, st);
            }
            _ => {}
        }
    }
    s
}

/// Write one config value into the setup; Err names the expected type.
fn apply_config<P>(s: &mut Setup<P>, f: ConfigField, v: &Start) -> Result<(), &'static str> {
    use ConfigField as C;
    match (f, v) {
        (C::InternalStep, Start::Real(x)) => s.internal_step_s = *x,
        (C::BeltLoadAngle, Start::Real(x)) => s.belt_load_angle_rad = *x,
        (C::BeltLoadHalfWidth, Start::Real(x)) => s.belt_load_half_width_rad = *x,
        (C::ContactTreadStiffness, Start::Real(x)) => s.tread_stiffness_n_per_m2 = *x,
        (C::ContactTreadDamping, Start::Real(x)) => s.tread_damping_ns_per_m2 = *x,
        (C::ContactFrictionMu, Start::Real(x)) => s.friction_mu = *x,
        (C::ContactSlipRegularisation, Start::Real(x)) => s.slip_regularisation_mps = *x,
        (C::ContactWindowHalfAngle, Start::Real(x)) => s.window_half_angle_rad = *x,
        (C::Harmonics, Start::Integer(k)) => s.harmonics = *k,
        (C::HubCoupling, Start::Integer(k)) => s.hub_coupling = *k,
        (C::ContactPoints, Start::Integer(k)) => s.contact_points = *k,
        (C::ContactEnabled, Start::Boolean(b)) => s.contact_enabled = *b,
        (C::DampingEnabled, Start::Boolean(b)) => s.damping_enabled = *b,
        (C::TireFile | C::RoadProfileFile, Start::String(_)) => {}
        _ => return Err("type mismatch"),
    }
    Ok(())
}

fn config_real<P>(s: &Setup<P>, f: ConfigField) -> f64 {
    use ConfigField as C;
    match f {
        C::InternalStep => s.internal_step_s,
        C::BeltLoadAngle => s.belt_load_angle_rad,
        C::BeltLoadHalfWidth => s.belt_load_half_width_rad,
        C::ContactTreadStiffness => s.tread_stiffness_n_per_m2,
        C::ContactTreadDamping => s.tread_damping_ns_per_m2,
        C::ContactFrictionMu => s.friction_mu,
        C::ContactSlipRegularisation => s.slip_regularisation_mps,
        C::ContactWindowHalfAngle => s.window_half_angle_rad,
        _ => f64::NAN,
    }
}

/// A hub output (always current after a step); every other output binding needs the complete
/// outputs. Non-output bindings count as hub (they need nothing from the engine's outputs).
fn is_hub_output(b: Binding) -> bool {
    match b {
        Binding::Output(f) => !matches!(
            f,
            OutputField::ContactLength
                | OutputField::ContactCenter
                | OutputField::TotalEnergy
                | OutputField::EffectiveRollingRadius
                | OutputField::LongitudinalSlip
                | OutputField::ContactPointX
                | OutputField::ContactPointZ
        ),
        Binding::Sensor(..) => false,
        _ => true,
    }
}

#[inline]
fn output_value(o: &Outputs, b: Binding) -> f64 {
    match b {
        Binding::Output(f) => match f {
            OutputField::FxHub => o.fx_hub_n,
            OutputField::FzHub => o.fz_hub_n,
            OutputField::MyHub => o.my_hub_nm,
            OutputField::HubX => o.hub_x_m,
            OutputField::HubZ => o.hub_z_m,
            OutputField::HubVx => o.hub_vx_mps,
            OutputField::HubVz => o.hub_vz_mps,
            OutputField::ContactLength => o.contact_length_m,
            OutputField::ContactCenter => o.contact_center_m,
            OutputField::Deflection => o.deflection_m,
            OutputField::TotalEnergy => o.total_energy_j,
            OutputField::EffectiveRollingRadius => o.effective_rolling_radius_m,
            OutputField::LongitudinalSlip => o.longitudinal_slip,
            OutputField::ContactPointX => o.contact_point_x_m,
            OutputField::ContactPointZ => o.contact_point_z_m,
        },
        Binding::Sensor(i, f) => {
            let s = &o.sensors[i];
            match f {
                SensorField::BeltUr => s.belt_ur,
                SensorField::BeltUt => s.belt_ut,
                SensorField::BeltVr => s.belt_vr,
                SensorField::BeltAr => s.belt_ar,
                SensorField::SideUr => s.side_ur,
                SensorField::SideUt => s.side_ut,
            }
        }
        _ => f64::NAN,
    }
}

/// Relative tolerance for "the communication point continues the last one" and stop time.
pub fn time_tol(t: f64) -> f64 {
    1e-9 * t.abs().max(1.0)
}

impl<E: Engine> Instance<E> {
    /// fmi2Instantiate after the C layer checked type, GUID and strings.
    pub fn new(
        name: &str,
        resources: Option<ResourceDir>,
        logging_on: bool,
        log_fn: LogFn,
    ) -> CallResult<Self> {
        let params = load_default_params::<E>(resources.as_ref())?;
        let setup = start_setup(params.clone());
        let data = Data {
            state: FmiState::Instantiated,
            params,
            overrides: Vec::new(),
            setup,
            tire_file: crate::variables::DEFAULT_TIRE_FILE.to_string(),
            road_profile_file: crate::variables::DEFAULT_ROAD_FILE.to_string(),
            inputs: start_inputs(),
            input_der: [0.0; N_INPUTS],
            engine: None,
            dirty: true,
            out: Outputs::default(),
            out_complete: true,
            time: 0.0,
            start_time: 0.0,
            stop_time: None,
            last_successful_time: 0.0,
            wants_terminate: false,
        };
        Ok(Instance {
            name: name.to_string(),
            data,
            resources,
            log_fn,
            debug_logging: logging_on,
            categories: Vec::new(),
        })
    }

    /// Log through the host. Errors, discards and warnings always; the rest only with debug
    /// logging on (and the category enabled).
    pub fn log(&self, status: Status, category: &str, msg: &str) {
        let always = status >= Status::Warning;
        let enabled = self.debug_logging
            && (self.categories.is_empty()
                || self
                    .categories
                    .iter()
                    .any(|c| c == category || c == "logAll"));
        if always || enabled {
            (self.log_fn)(status, category, msg);
        }
    }

    /// Check the state machine for `call`; a wrong state is an fmi2Error.
    pub fn check_state(&self, call: Call) -> CallResult {
        if call.allowed(self.data.state) {
            Ok(())
        } else {
            Err(err(format!(
                "fmi2{call:?} is not allowed in state {:?}",
                self.data.state
            )))
        }
    }

    /// Apply an error's consequence (fmi2Error → state Error, FMI 2.0.4 §2.1.3) and log it.
    pub fn fail(&mut self, call: Call, e: &CallError) -> Status {
        if e.status >= Status::Error {
            self.data.state = FmiState::Error;
        }
        let cat = match e.status {
            Status::Discard => "logStatusDiscard",
            Status::Warning => "logStatusWarning",
            _ => "logStatusError",
        };
        self.log(e.status, cat, &format!("fmi2{call:?}: {}", e.message));
        e.status
    }

    pub fn set_debug_logging(&mut self, on: bool, categories: Vec<String>) -> CallResult {
        for c in &categories {
            if !crate::description::LOG_CATEGORIES
                .iter()
                .any(|(n, _)| n == c)
            {
                return Err(err(format!("unknown log category \"{c}\"")));
            }
        }
        self.debug_logging = on;
        self.categories = categories;
        Ok(())
    }

    pub fn setup_experiment(&mut self, start: f64, stop: Option<f64>) -> CallResult {
        if !start.is_finite() {
            return Err(err(format!("startTime {start} is not finite")));
        }
        if let Some(s) = stop
            && (!s.is_finite() || s < start)
        {
            return Err(err(format!(
                "stopTime {s} must be finite and >= startTime {start}"
            )));
        }
        self.data.start_time = start;
        self.data.time = start;
        self.data.last_successful_time = start;
        self.data.stop_time = stop;
        Ok(())
    }

    pub fn enter_initialization_mode(&mut self) -> CallResult {
        self.data.state = FmiState::InitializationMode;
        Ok(())
    }

    pub fn exit_initialization_mode(&mut self) -> CallResult {
        // the parameters are final now: the pressure must lie in their law's valid range
        let p = self.data.inputs[InputField::InflationPressure as usize];
        E::check_pressure(&self.data.params, p)
            .map_err(|m| err(format!("inflation_pressure: {m}")))?;
        self.ensure_engine()?;
        self.data.state = FmiState::StepComplete;
        Ok(())
    }

    pub fn terminate(&mut self) -> CallResult {
        self.data.state = FmiState::Terminated;
        Ok(())
    }

    /// fmi2Reset: back to Instantiated with every start value.
    pub fn reset(&mut self) -> CallResult {
        let params = load_default_params::<E>(self.resources.as_ref())?;
        let setup = start_setup(params.clone());
        let d = &mut self.data;
        d.state = FmiState::Instantiated;
        d.params = params;
        d.overrides.clear();
        d.setup = setup;
        d.tire_file = crate::variables::DEFAULT_TIRE_FILE.to_string();
        d.road_profile_file = crate::variables::DEFAULT_ROAD_FILE.to_string();
        d.inputs = start_inputs();
        d.input_der = [0.0; N_INPUTS];
        d.engine = None;
        d.dirty = true;
        d.out = Outputs::default();
        d.out_complete = true;
        d.time = 0.0;
        d.start_time = 0.0;
        d.stop_time = None;
        d.last_successful_time = 0.0;
        d.wants_terminate = false;
        Ok(())
    }

    /// Build (or rebuild after a fixed-parameter change) the engine.
    pub fn ensure_engine(&mut self) -> CallResult {
        if self.data.engine.is_some() && !self.data.dirty {
            return Ok(());
        }
        let mut setup = self.data.setup.clone();
        setup.params = self.data.params.clone();
        setup.road_file = if self.data.road_profile_file.is_empty() {
            None
        } else {
            Some(self.resolve(&self.data.road_profile_file, "road_profile_file")?)
        };
        let mut e =
            E::build(&setup).map_err(|m| err(format!("cannot build the tire engine: {m}")))?;
        self.data.out = e.outputs();
        self.data.out_complete = true;
        self.data.setup = setup;
        self.data.engine = Some(e);
        self.data.dirty = false;
        Ok(())
    }

    fn resolve(&self, file: &str, what: &str) -> CallResult<PathBuf> {
        let p = PathBuf::from(file);
        if p.is_absolute() {
            return Ok(p);
        }
        match &self.resources {
            Some(r) => Ok(r.path.join(p)),
            None => Err(err(format!(
                "{what} \"{file}\" is relative but fmi2Instantiate got no fmuResourceLocation"
            ))),
        }
    }

    fn lookup(&self, ty: VarType, vr: u32) -> CallResult<&'static Var> {
        table()
            .lookup(ty, vr)
            .ok_or_else(|| err(format!("unknown {ty:?} value reference {vr}")))
    }

    // ---- get ----

    pub fn get_real(&mut self, vrs: &[u32], out: &mut [f64]) -> CallResult {
        let tab = table();
        // Only in Initialization Mode can outputs be read before the engine exists.
        let needs_engine = self.data.state == FmiState::InitializationMode
            && vrs.iter().any(|&vr| {
                matches!(
                    tab.slot(VarType::Real, vr).map(|v| v.causality),
                    Some(Causality::Output)
                )
            });
        if needs_engine {
            self.ensure_engine()?;
        }
        if !self.data.out_complete
            && vrs.iter().any(|&vr| {
                tab.slot(VarType::Real, vr)
                    .is_some_and(|v| !is_hub_output(v.binding))
            })
            && let Some(e) = self.data.engine.as_mut()
        {
            self.data.out = e.outputs();
            self.data.out_complete = true;
        }
        for (vr, o) in vrs.iter().zip(out.iter_mut()) {
            let Some(s) = tab.slot(VarType::Real, *vr) else {
                return Err(err(format!("unknown Real value reference {vr}")));
            };
            *o = match s.binding {
                Binding::Input(f) => self.data.inputs[f as usize],
                Binding::Output(_) | Binding::Sensor(..) => output_value(&self.data.out, s.binding),
                Binding::SensorAngle(i) => self.data.setup.sensor_angles_rad[i],
                Binding::Config(f) => config_real(&self.data.setup, f),
                Binding::TireParam(sym) => {
                    E::get_param(&self.data.params, sym).map_err(|m| err(format!("{sym}: {m}")))?
                }
            };
        }
        Ok(())
    }

    pub fn get_integer(&self, vrs: &[u32], out: &mut [i32]) -> CallResult {
        for (vr, o) in vrs.iter().zip(out.iter_mut()) {
            let v = self.lookup(VarType::Integer, *vr)?;
            let s = &self.data.setup;
            *o = match v.binding {
                Binding::Config(ConfigField::Harmonics) => s.harmonics,
                Binding::Config(ConfigField::HubCoupling) => s.hub_coupling,
                Binding::Config(ConfigField::ContactPoints) => s.contact_points,
                _ => return Err(err(format!("{} is not readable as Integer", v.name))),
            };
        }
        Ok(())
    }

    pub fn get_boolean(&self, vrs: &[u32], out: &mut [bool]) -> CallResult {
        for (vr, o) in vrs.iter().zip(out.iter_mut()) {
            let v = self.lookup(VarType::Boolean, *vr)?;
            let s = &self.data.setup;
            *o = match v.binding {
                Binding::Config(ConfigField::ContactEnabled) => s.contact_enabled,
                Binding::Config(ConfigField::DampingEnabled) => s.damping_enabled,
                _ => return Err(err(format!("{} is not readable as Boolean", v.name))),
            };
        }
        Ok(())
    }

    /// String values, as owned strings (the C layer keeps them alive until the next call).
    pub fn get_string(&self, vrs: &[u32], out: &mut Vec<String>) -> CallResult {
        out.clear();
        for vr in vrs {
            let v = self.lookup(VarType::String, *vr)?;
            out.push(match v.binding {
                Binding::Config(ConfigField::TireFile) => self.data.tire_file.clone(),
                Binding::Config(ConfigField::RoadProfileFile) => {
                    self.data.road_profile_file.clone()
                }
                _ => return Err(err(format!("{} is not readable as String", v.name))),
            });
        }
        Ok(())
    }

    // ---- set ----

    /// Can `v` be set in the current state? (FMI 2.0.4 §4.2.4 and the variability rules.)
    fn check_settable(&self, v: &Var) -> CallResult {
        let st = self.data.state;
        match v.causality {
            Causality::Input => Ok(()),
            Causality::Parameter => match (v.variability, st) {
                (_, FmiState::Instantiated | FmiState::InitializationMode) => Ok(()),
                (Variability::Tunable, FmiState::StepComplete) => Ok(()),
                _ => Err(err(format!(
                    "{} is a fixed parameter and cannot be set in state {st:?}",
                    v.name
                ))),
            },
            _ => Err(err(format!(
                "{} has causality {:?} and cannot be set",
                v.name, v.causality
            ))),
        }
    }

    pub fn set_real(&mut self, vrs: &[u32], vals: &[f64]) -> CallResult {
        let tab = table();
        for (vr, &x) in vrs.iter().zip(vals.iter()) {
            // Hot path: a finite input needs no further checks (inputs are settable in every
            // state that allows fmi2SetReal).
            if let Some(Slot {
                binding: Binding::Input(f),
                causality: Causality::Input,
                ..
            }) = tab.slot(VarType::Real, *vr)
                && x.is_finite()
            {
                self.data.inputs[f as usize] = x;
                self.data.input_der[f as usize] = 0.0;
                continue;
            }
            let v = self.lookup(VarType::Real, *vr)?;
            self.check_settable(v)?;
            if !x.is_finite() {
                return Err(err(format!(
                    "{} (vr {vr}): value {x} is not finite",
                    v.name
                )));
            }
            match v.binding {
                Binding::Input(f) => {
                    if f == InputField::InflationPressure && x < 0.0 {
                        return Err(err(format!("inflation_pressure {x} Pa must be >= 0")));
                    }
                    // Once stepping, the parameters are final: check against their range now
                    // (before, the parameters may still change: fmi2ExitInitializationMode checks).
                    if f == InputField::InflationPressure
                        && self.data.state == FmiState::StepComplete
                    {
                        E::check_pressure(&self.data.params, x)
                            .map_err(|m| err(format!("inflation_pressure: {m}")))?;
                    }
                    self.data.inputs[f as usize] = x;
                    self.data.input_der[f as usize] = 0.0;
                }
                Binding::SensorAngle(i) => {
                    self.data.setup.sensor_angles_rad[i] = x;
                    self.data.dirty = true;
                }
                Binding::Config(f) => {
                    let ok = match f {
                        ConfigField::InternalStep => x > 0.0 && x <= 1.0,
                        ConfigField::BeltLoadAngle => true,
                        _ => x >= 0.0,
                    };
                    if !ok {
                        return Err(err(format!(
                            "{}: value {x} {} out of range",
                            v.name, v.unit
                        )));
                    }
                    let _ = apply_config(&mut self.data.setup, f, &Start::Real(x));
                    self.data.dirty = true;
                }
                Binding::TireParam(sym) => {
                    // Writing the current value is a no-op: a master that writes back every
                    // start value must not switch on extensions or change the damping model.
                    if E::get_param(&self.data.params, sym)
                        .is_ok_and(|c| c.to_bits() == x.to_bits())
                    {
                        continue;
                    }
                    E::set_param(&mut self.data.params, sym, x)
                        .map_err(|m| err(format!("{}: {m}", v.name)))?;
                    self.data.overrides.retain(|(s, _)| *s != sym);
                    self.data.overrides.push((sym, x));
                    self.data.dirty = true;
                }
                Binding::Output(_) | Binding::Sensor(..) => unreachable_setter(v)?,
            }
        }
        Ok(())
    }

    pub fn set_integer(&mut self, vrs: &[u32], vals: &[i32]) -> CallResult {
        for (vr, &x) in vrs.iter().zip(vals.iter()) {
            let v = self.lookup(VarType::Integer, *vr)?;
            self.check_settable(v)?;
            if let Some((lo, hi)) = v.int_range
                && (x < lo || x > hi)
            {
                return Err(err(format!(
                    "{} (vr {vr}): value {x} outside [{lo}, {hi}]",
                    v.name
                )));
            }
            if let Binding::Config(f) = v.binding {
                apply_config(&mut self.data.setup, f, &Start::Integer(x))
                    .map_err(|m| err(format!("{}: {m}", v.name)))?;
                self.data.dirty = true;
            }
        }
        Ok(())
    }

    pub fn set_boolean(&mut self, vrs: &[u32], vals: &[bool]) -> CallResult {
        for (vr, &x) in vrs.iter().zip(vals.iter()) {
            let v = self.lookup(VarType::Boolean, *vr)?;
            self.check_settable(v)?;
            if let Binding::Config(f) = v.binding {
                apply_config(&mut self.data.setup, f, &Start::Boolean(x))
                    .map_err(|m| err(format!("{}: {m}", v.name)))?;
                self.data.dirty = true;
            }
        }
        Ok(())
    }

    pub fn set_string(&mut self, vrs: &[u32], vals: &[&str]) -> CallResult {
        for (vr, &x) in vrs.iter().zip(vals.iter()) {
            let v = self.lookup(VarType::String, *vr)?;
            self.check_settable(v)?;
            match v.binding {
                Binding::Config(ConfigField::TireFile) => {
                    let path = self.resolve(x, "tire_file")?;
                    let mut p = E::load_params(&path)
                        .map_err(|m| err(format!("tire_file \"{}\": {m}", path.display())))?;
                    for (sym, val) in &self.data.overrides {
                        E::set_param(&mut p, sym, *val)
                            .map_err(|m| err(format!("{sym} (set earlier): {m}")))?;
                    }
                    self.data.params = p;
                    self.data.tire_file = x.to_string();
                }
                Binding::Config(ConfigField::RoadProfileFile) => {
                    if !x.is_empty() {
                        let path = self.resolve(x, "road_profile_file")?;
                        if !path.is_file() {
                            return Err(err(format!(
                                "road_profile_file \"{}\" does not exist",
                                path.display()
                            )));
                        }
                    }
                    self.data.road_profile_file = x.to_string();
                }
                _ => return Err(err(format!("{} is not a String parameter", v.name))),
            }
            self.data.dirty = true;
        }
        Ok(())
    }

    /// fmi2SetRealInputDerivatives: order 1 only, kept until fmi2SetReal of that input; the
    /// next steps use them as first-order holds (see [`Engine::step`]).
    pub fn set_real_input_derivatives(
        &mut self,
        vrs: &[u32],
        orders: &[i32],
        vals: &[f64],
    ) -> CallResult {
        for ((vr, &ord), &x) in vrs.iter().zip(orders.iter()).zip(vals.iter()) {
            let v = self.lookup(VarType::Real, *vr)?;
            if v.causality != Causality::Input {
                return Err(err(format!("{} is not an input", v.name)));
            }
            if ord != 1 {
                return Err(err(format!(
                    "{}: derivative order {ord} not supported (only 1)",
                    v.name
                )));
            }
            if !x.is_finite() {
                return Err(err(format!("{}: derivative {x} is not finite", v.name)));
            }
            if let Binding::Input(f) = v.binding {
                self.data.input_der[f as usize] = x;
            }
        }
        Ok(())
    }

    // ---- stepping ----

    pub fn do_step(&mut self, t: f64, h: f64) -> CallResult {
        let d = &mut self.data;
        if !t.is_finite() || !h.is_finite() || h <= 0.0 {
            return Err(err(format!(
                "communicationStepSize {h} must be finite and > 0 (currentCommunicationPoint {t})"
            )));
        }
        if (t - d.time).abs() > time_tol(d.time) {
            return Err(err(format!(
                "currentCommunicationPoint {t} does not continue the last one ({}; difference {:e} s)",
                d.time,
                t - d.time
            )));
        }
        let end = t + h;
        if let Some(stop) = d.stop_time
            && end > stop + time_tol(stop)
        {
            return Err(err(format!("step to {end} s passes stopTime {stop} s")));
        }
        let Some(engine) = d.engine.as_mut() else {
            return Err(err("no engine (fmi2ExitInitializationMode not completed)"));
        };
        let te = engine.time();
        match engine.step(&d.inputs, &d.input_der, te, end - te) {
            Ok(()) => {
                d.out.set_hub(&engine.hub_outputs());
                d.out_complete = false;
                d.time = end;
                d.last_successful_time = end;
                let inputs = d.inputs;
                self.implausible_inputs(&inputs)
            }
            Err(StepError::Rejected(m)) => {
                d.state = FmiState::StepFailed;
                d.wants_terminate = true;
                Err(discard(format!(
                    "the engine failed in the step from {t} s by {h} s: {m}; last successful time {} s",
                    d.last_successful_time
                )))
            }
            Err(StepError::Diverged(m)) => Err(err(format!(
                "{m}; the FMU keeps the state at {t} s (fmi2SetFMUstate or fmi2Reset to \
                 continue)"
            ))),
        }
    }

    /// After a completed step: fmi2Warning naming the input, its value and the limit when an
    /// input is finite but beyond what the tire is built for (the step has run; the results are
    /// the model's, outside its validity): a deflection (hub penetration into the road, output
    /// `deflection`) beyond the section height `h_sec`, or a hub or belt speed beyond the rated
    /// speed `v_rated`.
    fn implausible_inputs(&self, u: &Inputs) -> CallResult {
        let Some(lim) = E::input_limits(&self.data.params) else {
            return Ok(());
        };
        let o = &self.data.out;
        let mut why = Vec::new();
        if o.deflection_m > lim.section_height_m {
            why.push(format!(
                "deflection {} m (road height under the wheel centre minus hub_z) exceeds the section height h_sec = {} m",
                o.deflection_m, lim.section_height_m
            ));
        }
        let omega = u[InputField::WheelOmega as usize];
        let v_belt = (omega * lim.belt_radius_m).abs();
        if v_belt > lim.speed_rating_mps {
            why.push(format!(
                "wheel_omega {omega} rad/s: belt speed |wheel_omega|*R = {v_belt} m/s exceeds the rated speed v_rated = {} m/s",
                lim.speed_rating_mps
            ));
        }
        if o.hub_vx_mps.abs() > lim.speed_rating_mps {
            why.push(format!(
                "hub_vx {} m/s exceeds the rated speed v_rated = {} m/s",
                o.hub_vx_mps, lim.speed_rating_mps
            ));
        }
        if why.is_empty() {
            Ok(())
        } else {
            Err(CallError {
                status: Status::Warning,
                message: format!(
                    "step to {} s ran outside the tire's limits: {}",
                    self.data.time,
                    why.join("; ")
                ),
            })
        }
    }

    // ---- FMU state ----

    pub fn snapshot(&self) -> Data<E> {
        self.data.clone()
    }

    pub fn restore(&mut self, s: &Data<E>) {
        self.data = s.clone();
    }

    /// Versioned, checksummed byte image of `data`.
    pub fn serialize(data: &Data<E>) -> Vec<u8> {
        let mut w = Vec::with_capacity(4096);
        w.extend_from_slice(SER_MAGIC);
        put_u32(&mut w, SER_VERSION);
        put_str(&mut w, GUID);
        w.push(state_code(data.state));
        for x in [data.time, data.start_time, data.last_successful_time] {
            put_f64(&mut w, x);
        }
        w.push(data.stop_time.is_some() as u8);
        put_f64(&mut w, data.stop_time.unwrap_or(0.0));
        w.push(data.wants_terminate as u8);
        for x in data.inputs.iter().chain(data.input_der.iter()) {
            put_f64(&mut w, *x);
        }
        let s = &data.setup;
        put_u32(&mut w, s.harmonics as u32);
        put_u32(&mut w, s.hub_coupling as u32);
        put_u32(&mut w, s.contact_points as u32);
        w.push(s.contact_enabled as u8);
        w.push(s.damping_enabled as u8);
        for x in [
            s.internal_step_s,
            s.tread_stiffness_n_per_m2,
            s.tread_damping_ns_per_m2,
            s.friction_mu,
            s.slip_regularisation_mps,
            s.belt_load_angle_rad,
            s.window_half_angle_rad,
            s.belt_load_half_width_rad,
        ] {
            put_f64(&mut w, x);
        }
        for x in s.sensor_angles_rad {
            put_f64(&mut w, x);
        }
        put_str(&mut w, &data.tire_file);
        put_str(&mut w, &data.road_profile_file);
        put_u32(&mut w, data.overrides.len() as u32);
        for (sym, x) in &data.overrides {
            put_str(&mut w, sym);
            put_f64(&mut w, *x);
        }
        put_str(&mut w, &E::params_to_string(&data.params));
        match &data.engine {
            Some(e) if !data.dirty => {
                w.push(1);
                let mut blob = Vec::new();
                e.serialize(&mut blob);
                put_u32(&mut w, blob.len() as u32);
                w.extend_from_slice(&blob);
            }
            _ => w.push(0),
        }
        let c = fnv1a(&w);
        w.extend_from_slice(&c.to_le_bytes());
        w
    }

    /// Parse a byte image made by [`Self::serialize`]; rejects foreign, truncated, corrupted or
    /// other-GUID buffers.
    pub fn deserialize(&self, bytes: &[u8]) -> CallResult<Data<E>> {
        if bytes.len() < SER_MAGIC.len() + 12 || &bytes[..SER_MAGIC.len()] != SER_MAGIC {
            return Err(err(
                "serialized FMU state: not a RingTire state (bad magic)",
            ));
        }
        let (body, tail) = bytes.split_at(bytes.len() - 8);
        let mut c8 = [0u8; 8];
        c8.copy_from_slice(tail);
        if u64::from_le_bytes(c8) != fnv1a(body) {
            return Err(err(
                "serialized FMU state: checksum mismatch (truncated or corrupted)",
            ));
        }
        let mut r = Reader {
            b: body,
            p: SER_MAGIC.len(),
        };
        let ver = r.u32()?;
        if ver != SER_VERSION {
            return Err(err(format!(
                "serialized FMU state: version {ver}, this FMU reads version {SER_VERSION}"
            )));
        }
        let guid = r.str()?;
        if guid != GUID {
            return Err(err(format!(
                "serialized FMU state: from an FMU with GUID {guid}, this is {GUID}"
            )));
        }
        let state = state_from_code(r.u8()?)?;
        let time = r.f64()?;
        let start_time = r.f64()?;
        let last_successful_time = r.f64()?;
        let has_stop = r.u8()? != 0;
        let stop = r.f64()?;
        let wants_terminate = r.u8()? != 0;
        let mut inputs = [0.0; N_INPUTS];
        let mut input_der = [0.0; N_INPUTS];
        for x in inputs.iter_mut().chain(input_der.iter_mut()) {
            *x = r.f64()?;
        }
        let harmonics = r.u32()? as i32;
        let hub_coupling = r.u32()? as i32;
        let contact_points = r.u32()? as i32;
        let contact_enabled = r.u8()? != 0;
        let damping_enabled = r.u8()? != 0;
        let mut f = [0.0; 8];
        for x in f.iter_mut() {
            *x = r.f64()?;
        }
        let mut sensor_angles_rad = [0.0; N_SENSORS];
        for x in sensor_angles_rad.iter_mut() {
            *x = r.f64()?;
        }
        let tire_file = r.str()?.to_string();
        let road_profile_file = r.str()?.to_string();
        let n_over = r.u32()? as usize;
        if n_over > crate::variables::TIRE_PARAMS.len() {
            return Err(err("serialized FMU state: too many parameter overrides"));
        }
        let mut overrides = Vec::with_capacity(n_over);
        for _ in 0..n_over {
            let sym = r.str()?;
            let Some(&(s, ..)) = crate::variables::TIRE_PARAMS.iter().find(|p| p.0 == sym) else {
                return Err(err(format!(
                    "serialized FMU state: unknown parameter \"{sym}\""
                )));
            };
            overrides.push((s, r.f64()?));
        }
        let params = E::params_from_str(r.str()?)
            .map_err(|m| err(format!("serialized FMU state: parameters: {m}")))?;
        let has_engine = r.u8()? != 0;
        let blob = if has_engine {
            let n = r.u32()? as usize;
            Some(r.take(n)?)
        } else {
            None
        };
        if r.p != body.len() {
            return Err(err("serialized FMU state: trailing bytes"));
        }
        let setup = Setup {
            params: params.clone(),
            harmonics,
            internal_step_s: f[0],
            hub_coupling,
            contact_enabled,
            tread_stiffness_n_per_m2: f[1],
            tread_damping_ns_per_m2: f[2],
            friction_mu: f[3],
            slip_regularisation_mps: f[4],
            contact_points,
            road_file: None,
            sensor_angles_rad,
            belt_load_angle_rad: f[5],
            window_half_angle_rad: f[6],
            belt_load_half_width_rad: f[7],
            damping_enabled,
        };
        let mut data = Data {
            state,
            params,
            overrides,
            setup,
            tire_file,
            road_profile_file,
            inputs,
            input_der,
            engine: None,
            dirty: true,
            out: Outputs::default(),
            out_complete: true,
            time,
            start_time,
            stop_time: has_stop.then_some(stop),
            last_successful_time,
            wants_terminate,
        };
        if let Some(blob) = blob {
            let mut tmp = Instance::<E> {
                name: self.name.clone(),
                data,
                resources: self.resources.clone(),
                log_fn: Box::new(|_, _, _| {}),
                debug_logging: false,
                categories: Vec::new(),
            };
            tmp.ensure_engine()?;
            let e = tmp
                .data
                .engine
                .as_mut()
                .ok_or_else(|| err("engine missing"))?;
            e.deserialize(blob)
                .map_err(|m| err(format!("serialized FMU state: engine: {m}")))?;
            tmp.data.out = e.outputs();
            tmp.data.out_complete = true;
            data = tmp.data;
        }
        Ok(data)
    }

    // ---- directional derivatives ----

    /// dv_unknown = J · dv_known, J = ∂y/∂u at the current communication point: what
    /// fmi2GetReal of the outputs returns after fmi2SetReal of the inputs. The outputs belong to
    /// the state reached by the last step (the hub forces are that step's means) and change
    /// only with the next fmi2DoStep, so J = 0, as the ModelStructure declares (no output
    /// depends on an input). The inputs act through the step: its sensitivity is a
    /// get-state / step / set-state probe for the master.
    pub fn directional_derivative(
        &mut self,
        unknowns: &[u32],
        knowns: &[u32],
        dv_known: &[f64],
        dv_unknown: &mut [f64],
    ) -> CallResult {
        for vr in unknowns {
            let v = self.lookup(VarType::Real, *vr)?;
            if v.causality != Causality::Output {
                return Err(err(format!(
                    "unknown {} (vr {vr}) is not an output",
                    v.name
                )));
            }
        }
        for vr in knowns {
            let v = self.lookup(VarType::Real, *vr)?;
            if !matches!(v.binding, Binding::Input(_)) || v.causality != Causality::Input {
                return Err(err(format!("known {} (vr {vr}) is not an input", v.name)));
            }
        }
        for x in dv_known {
            if !x.is_finite() {
                return Err(err(format!("dvKnown value {x} is not finite")));
            }
        }
        dv_unknown.iter_mut().for_each(|x| *x = 0.0);
        Ok(())
    }

    /// fmi2GetRealStatus(fmi2LastSuccessfulTime).
    pub fn last_successful_time(&self) -> f64 {
        self.data.last_successful_time
    }

    /// fmi2GetBooleanStatus(fmi2Terminated).
    pub fn wants_terminate(&self) -> bool {
        self.data.wants_terminate
    }
}

fn unreachable_setter(v: &Var) -> CallResult {
    Err(err(format!("{} cannot be set", v.name)))
}

/// Default parameters: `resources/<DEFAULT_TIRE_FILE>` when a resource location was given,
/// else the engine's built-in GL073A set (the same values).
fn load_default_params<E: Engine>(res: Option<&ResourceDir>) -> CallResult<E::Params> {
    let Some(r) = res else {
        return Ok(E::default_params());
    };
    let path = r.path.join(crate::variables::DEFAULT_TIRE_FILE);
    E::load_params(&path).map_err(|m| err(format!("default tire file \"{}\": {m}", path.display())))
}

const SER_MAGIC: &[u8; 8] = b"RTFMUST\0";
const SER_VERSION: u32 = 1;

fn state_code(s: FmiState) -> u8 {
    match s {
        FmiState::Instantiated => 0,
        FmiState::InitializationMode => 1,
        FmiState::StepComplete => 2,
        FmiState::StepFailed => 3,
        FmiState::Terminated => 4,
        FmiState::Error => 5,
    }
}

fn state_from_code(c: u8) -> CallResult<FmiState> {
    Ok(match c {
        0 => FmiState::Instantiated,
        1 => FmiState::InitializationMode,
        2 => FmiState::StepComplete,
        3 => FmiState::StepFailed,
        4 => FmiState::Terminated,
        5 => FmiState::Error,
        _ => return Err(err(format!("serialized FMU state: bad state code {c}"))),
    })
}

fn put_u32(w: &mut Vec<u8>, x: u32) {
    w.extend_from_slice(&x.to_le_bytes());
}
fn put_f64(w: &mut Vec<u8>, x: f64) {
    w.extend_from_slice(&x.to_le_bytes());
}
fn put_str(w: &mut Vec<u8>, s: &str) {
    put_u32(w, s.len() as u32);
    w.extend_from_slice(s.as_bytes());
}

/// FNV-1a 64-bit: detects truncation and corruption (not a security measure).
pub fn fnv1a(b: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &x in b {
        h ^= x as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

struct Reader<'a> {
    b: &'a [u8],
    p: usize,
}

impl<'a> Reader<'a> {
    fn take(&mut self, n: usize) -> CallResult<&'a [u8]> {
        let end = self
            .p
            .checked_add(n)
            .filter(|e| *e <= self.b.len())
            .ok_or_else(|| {
                err(format!(
                    "serialized FMU state: truncated at byte {} (need {n} more)",
                    self.p
                ))
            })?;
        let s = &self.b[self.p..end];
        self.p = end;
        Ok(s)
    }
    fn u8(&mut self) -> CallResult<u8> {
        Ok(self.take(1)?[0])
    }
    fn u32(&mut self) -> CallResult<u32> {
        let mut a = [0u8; 4];
        a.copy_from_slice(self.take(4)?);
        Ok(u32::from_le_bytes(a))
    }
    fn f64(&mut self) -> CallResult<f64> {
        let mut a = [0u8; 8];
        a.copy_from_slice(self.take(8)?);
        Ok(f64::from_le_bytes(a))
    }
    fn str(&mut self) -> CallResult<&'a str> {
        let n = self.u32()? as usize;
        std::str::from_utf8(self.take(n)?)
            .map_err(|_| err("serialized FMU state: invalid UTF-8 string"))
    }
}
