//! One FMU instance in safe Rust over the engine `ringtire_sim::TireSlave`: its data, the
//! lifecycle calls and the communication step here; the rooms:
//! - `machine`: the FMI 2.0 Co-Simulation state machine (FMI 2.0.4 §4.2.4);
//! - `access`: value-reference dispatch through the variable table (get/set);
//! - `fmu_state`: FMU state snapshots and their versioned serialisation;
//! - `derivatives`: directional derivatives.
//!
//! `crate::ffi` turns C arguments into calls here; nothing here touches a raw pointer.

mod access;
mod derivatives;
mod fmu_state;
mod machine;

pub use crate::setup::start_setup;
pub use machine::{Call, FmiState};

use crate::resources::ResourceDir;
use crate::setup::{Setup, default_params, input, input_mut, slave_config, start_inputs};
use crate::variables::{Binding, Causality, InputField, Var, VarType};
use ringtire_sim::{HubRates, SimError, SlaveInputs, SlaveOutputs, TireSlave};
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
pub struct Data {
    pub state: FmiState,
    /// Tire parameters set explicitly by the master (re-applied when `tire_file` changes).
    overrides: Vec<(&'static str, f64)>,
    /// The fixed parameters, the tire parameters among them.
    pub setup: Setup,
    pub tire_file: String,
    pub road_profile_file: String,
    pub inputs: SlaveInputs,
    /// First input derivatives (fmi2SetRealInputDerivatives, per second), cleared by fmi2SetReal.
    pub input_der: SlaveInputs,
    pub engine: Option<TireSlave>,
    /// A fixed parameter changed since the engine was built.
    dirty: bool,
    pub out: SlaveOutputs,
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
pub struct Instance {
    pub name: String,
    pub data: Data,
    pub resources: Option<ResourceDir>,
    log_fn: LogFn,
    debug_logging: bool,
    categories: Vec<String>,
}

/// Relative tolerance for "the communication point continues the last one" and stop time.
pub fn time_tol(t: f64) -> f64 {
    1e-9 * t.abs().max(1.0)
}

impl Data {
    /// The data of a fresh instance with tire parameters `params` and every other start value
    /// of the table (fmi2Instantiate, fmi2Reset and the base of a deserialised state).
    pub fn fresh(params: ringtire::params::TireParams) -> Data {
        Data {
            state: FmiState::Instantiated,
            overrides: Vec::new(),
            setup: start_setup(params),
            tire_file: crate::variables::DEFAULT_TIRE_FILE.to_string(),
            road_profile_file: crate::variables::DEFAULT_ROAD_FILE.to_string(),
            inputs: start_inputs(),
            input_der: SlaveInputs::default(),
            engine: None,
            dirty: true,
            out: SlaveOutputs::default(),
            out_complete: true,
            time: 0.0,
            start_time: 0.0,
            stop_time: None,
            last_successful_time: 0.0,
            wants_terminate: false,
        }
    }
}

/// Why [`step_engine`] failed.
enum StepError {
    /// The step was not taken (an input or the step itself was rejected); the engine is
    /// unchanged: fmi2Discard.
    Rejected(String),
    /// The step ran away (a non-finite or unphysical state); the engine is back at the state
    /// of the step's start: fmi2Error.
    Diverged(String),
}

/// Advance `engine` from `t` by `h` from `inputs` at t with their rates `rates` (per second,
/// from fmi2SetRealInputDerivatives; 0 = not given) over the step: the hub motion follows them
/// (hub_z ramps with der(hub_z), else with hub_vz; hub_vz with der(hub_vz); hub_x with
/// der(hub_x), else with hub_vx), every other input is held at the mean of its ramp,
/// u + u'·h/2 (exact for the impulse of a load).
fn step_engine(
    engine: &mut TireSlave,
    inputs: &SlaveInputs,
    rates: &SlaveInputs,
    t: f64,
    h: f64,
) -> Result<(), StepError> {
    const RAMPED: [InputField; 3] = [InputField::HubX, InputField::HubZ, InputField::HubVz];
    let mut held = *inputs;
    for f in InputField::ALL {
        if !RAMPED.contains(&f) {
            *input_mut(&mut held, f) += input(rates, f) * 0.5 * h;
        }
    }
    let given = |r: f64| Some(r).filter(|r| *r != 0.0);
    engine.set_hub_rates(HubRates {
        hub_z_mps: given(rates.hub_z_m),
        hub_vz_mps2: rates.hub_vz_mps,
        hub_x_mps: given(rates.hub_x_m),
    });
    // a rejected step keeps the inputs of the state (a later FMU state save must not carry
    // the rejected ones)
    let prev = *engine.inputs();
    *engine.inputs_mut() = held;
    engine.do_step(t, h).map_err(|e| {
        *engine.inputs_mut() = prev;
        match e {
            SimError::Diverged { .. } => StepError::Diverged(e.to_string()),
            _ => StepError::Rejected(e.to_string()),
        }
    })
}

impl Instance {
    /// fmi2Instantiate after the C layer checked type, GUID and strings.
    pub fn new(
        name: &str,
        resources: Option<ResourceDir>,
        logging_on: bool,
        log_fn: LogFn,
    ) -> CallResult<Self> {
        let data = Data::fresh(default_params(resources.as_ref()).map_err(err)?);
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
        let p = self.data.inputs.inflation_pressure_pa;
        self.data
            .setup
            .params
            .check_pressure(p)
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
        self.data = Data::fresh(default_params(self.resources.as_ref()).map_err(err)?);
        Ok(())
    }

    /// Build (or rebuild after a fixed-parameter change) the engine.
    pub fn ensure_engine(&mut self) -> CallResult {
        if self.data.engine.is_some() && !self.data.dirty {
            return Ok(());
        }
        let mut setup = self.data.setup.clone();
        setup.road_file = if self.data.road_profile_file.is_empty() {
            None
        } else {
            Some(self.resolve(&self.data.road_profile_file, "road_profile_file")?)
        };
        let mut e = slave_config(&setup)
            .and_then(|cfg| TireSlave::new(cfg).map_err(|e| e.to_string()))
            .map_err(|m| err(format!("cannot build the tire engine: {m}")))?;
        self.data.out = *e.outputs();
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
        match step_engine(engine, &d.inputs, &d.input_der, te, end - te) {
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
    fn implausible_inputs(&self, u: &SlaveInputs) -> CallResult {
        let p = &self.data.setup.params;
        let (section_height_m, speed_rating_mps) =
            (p.limits.section_height_m, p.limits.speed_rating_mps);
        let o = &self.data.out;
        let mut why = Vec::new();
        if o.deflection_m > section_height_m {
            why.push(format!(
                "deflection {} m (road height under the wheel centre minus hub_z) exceeds the section height h_sec = {} m",
                o.deflection_m, section_height_m
            ));
        }
        let omega = u.wheel_omega_radps;
        let v_belt = (omega * p.geometry.belt_radius_m).abs();
        if v_belt > speed_rating_mps {
            why.push(format!(
                "wheel_omega {omega} rad/s: belt speed |wheel_omega|*R = {v_belt} m/s exceeds the rated speed v_rated = {} m/s",
                speed_rating_mps
            ));
        }
        if o.hub_vx_mps.abs() > speed_rating_mps {
            why.push(format!(
                "hub_vx {} m/s exceeds the rated speed v_rated = {} m/s",
                o.hub_vx_mps, speed_rating_mps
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

    /// fmi2GetRealStatus(fmi2LastSuccessfulTime).
    pub fn last_successful_time(&self) -> f64 {
        self.data.last_successful_time
    }

    /// fmi2GetBooleanStatus(fmi2Terminated).
    pub fn wants_terminate(&self) -> bool {
        self.data.wants_terminate
    }
}
