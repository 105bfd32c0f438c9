//! The C ABI: every FMI 2.0 Co-Simulation function, and ALL of the crate's `unsafe`.
//!
//! Types match `fmi2TypesPlatform.h` / `fmi2FunctionTypes.h` (FMI 2.0.4) exactly: fmi2Boolean is a
//! C int, enums are C ints, the logger is variadic and nullable. Each export:
//! catch_unwind → NULL checks (count 0 with NULL arrays is fine) → state-machine check →
//! delegate to [`Instance`] → status, with one log line through the host's logger (format
//! `"%s"`, interior NULs replaced) naming the instance.
#![allow(
    unsafe_code,
    non_camel_case_types,
    non_snake_case,
    non_upper_case_globals,
    clippy::missing_safety_doc
)]

use crate::instance::{Call, CallError, CallResult, Data, FmiState, GUID, Instance, Status};
use crate::resources::parse_resource_location;
use std::ffi::{CStr, CString, c_char, c_int, c_uint, c_void};
use std::panic::{AssertUnwindSafe, catch_unwind};

pub type fmi2Component = *mut c_void;
pub type fmi2ComponentEnvironment = *mut c_void;
pub type fmi2FMUstate = *mut c_void;
pub type fmi2ValueReference = c_uint;
pub type fmi2Real = f64;
pub type fmi2Integer = c_int;
pub type fmi2Boolean = c_int;
pub type fmi2Char = c_char;
pub type fmi2String = *const fmi2Char;
pub type fmi2Byte = c_char;
/// `typedef enum { fmi2OK, fmi2Warning, fmi2Discard, fmi2Error, fmi2Fatal, fmi2Pending } fmi2Status;`
pub type fmi2Status = c_int;
/// `typedef enum { fmi2ModelExchange, fmi2CoSimulation } fmi2Type;`
pub type fmi2Type = c_int;
/// `typedef enum { fmi2DoStepStatus, fmi2PendingStatus, fmi2LastSuccessfulTime, fmi2Terminated } fmi2StatusKind;`
pub type fmi2StatusKind = c_int;

pub const fmi2True: fmi2Boolean = 1;
pub const fmi2False: fmi2Boolean = 0;
pub const fmi2OK: fmi2Status = 0;
pub const fmi2Warning: fmi2Status = 1;
pub const fmi2Discard: fmi2Status = 2;
pub const fmi2Error: fmi2Status = 3;
pub const fmi2Fatal: fmi2Status = 4;
pub const fmi2Pending: fmi2Status = 5;
pub const fmi2ModelExchange: fmi2Type = 0;
pub const fmi2CoSimulation: fmi2Type = 1;
pub const fmi2DoStepStatus: fmi2StatusKind = 0;
pub const fmi2PendingStatus: fmi2StatusKind = 1;
pub const fmi2LastSuccessfulTime: fmi2StatusKind = 2;
pub const fmi2Terminated: fmi2StatusKind = 3;

/// `void (*)(fmi2ComponentEnvironment, fmi2String instanceName, fmi2Status, fmi2String category, fmi2String message, ...)`
pub type fmi2CallbackLogger = Option<
    unsafe extern "C" fn(
        fmi2ComponentEnvironment,
        fmi2String,
        fmi2Status,
        fmi2String,
        fmi2String,
        ...
    ),
>;
pub type fmi2CallbackAllocateMemory = Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>;
pub type fmi2CallbackFreeMemory = Option<unsafe extern "C" fn(*mut c_void)>;
pub type fmi2StepFinished = Option<unsafe extern "C" fn(fmi2ComponentEnvironment, fmi2Status)>;

/// `fmi2CallbackFunctions` (field order and types as in fmi2FunctionTypes.h).
#[repr(C)]
#[derive(Clone, Copy)]
pub struct fmi2CallbackFunctions {
    pub logger: fmi2CallbackLogger,
    pub allocateMemory: fmi2CallbackAllocateMemory,
    pub freeMemory: fmi2CallbackFreeMemory,
    pub stepFinished: fmi2StepFinished,
    pub componentEnvironment: fmi2ComponentEnvironment,
}

/// The host's logger with its environment and our instance name.
struct HostLogger {
    logger: fmi2CallbackLogger,
    env: fmi2ComponentEnvironment,
    name: CString,
}

// SAFETY: FMI 2.0 lets the FMU call the logger from whatever thread the master calls it on; the
// environment pointer is opaque to us and only passed back.
unsafe impl Send for HostLogger {}

impl HostLogger {
    fn log(&self, status: Status, category: &str, msg: &str) {
        let Some(f) = self.logger else { return };
        let c_msg = to_cstring(msg);
        let c_cat = to_cstring(category);
        // SAFETY: the host promised a valid logger; "%s" + one C string is a valid printf call.
        unsafe {
            f(
                self.env,
                self.name.as_ptr(),
                status as fmi2Status,
                c_cat.as_ptr(),
                c"%s".as_ptr(),
                c_msg.as_ptr(),
            )
        };
    }
}

fn to_cstring(s: &str) -> CString {
    CString::new(s.replace('\0', " ")).unwrap_or_default()
}

/// What an `fmi2Component` points to.
struct Component {
    inst: Instance,
    /// Keeps the strings returned by fmi2GetString alive until the next call.
    strings: Vec<CString>,
    string_scratch: Vec<String>,
    bool_scratch: Vec<bool>,
}

/// Log an error with no instance (fmi2Instantiate failures).
fn log_raw(f: &fmi2CallbackFunctions, name: &str, msg: &str) {
    let l = HostLogger {
        logger: f.logger,
        env: f.componentEnvironment,
        name: to_cstring(name),
    };
    l.log(Status::Error, "logStatusError", msg);
}

unsafe fn cstr<'a>(p: fmi2String) -> Option<&'a str> {
    if p.is_null() {
        None
    } else {
        // SAFETY: caller passes a NUL-terminated string per the FMI standard.
        unsafe { CStr::from_ptr(p) }.to_str().ok()
    }
}

/// A slice from (ptr, n): n == 0 → empty regardless of ptr; NULL with n > 0 → None.
unsafe fn slice<'a, T>(p: *const T, n: usize) -> Option<&'a [T]> {
    if n == 0 {
        Some(&[])
    } else if p.is_null() {
        None
    } else {
        // SAFETY: the FMI caller guarantees `n` valid elements.
        Some(unsafe { std::slice::from_raw_parts(p, n) })
    }
}

unsafe fn slice_mut<'a, T>(p: *mut T, n: usize) -> Option<&'a mut [T]> {
    if n == 0 {
        Some(&mut [])
    } else if p.is_null() {
        None
    } else {
        // SAFETY: as above, writable.
        Some(unsafe { std::slice::from_raw_parts_mut(p, n) })
    }
}

fn null_arg(what: &str) -> CallError {
    CallError {
        status: Status::Error,
        message: format!("argument {what} is NULL"),
    }
}

/// The common wrapper: panic guard, NULL instance check, state check, status + log.
unsafe fn guarded(
    c: fmi2Component,
    call: Call,
    body: impl FnOnce(&mut Component) -> CallResult,
) -> fmi2Status {
    if c.is_null() {
        return fmi2Error;
    }
    // SAFETY: non-null fmi2Component values are only ever produced by fmi2Instantiate.
    let comp = unsafe { &mut *(c as *mut Component) };
    let r = catch_unwind(AssertUnwindSafe(|| {
        comp.inst.check_state(call)?;
        body(comp)
    }));
    match r {
        Ok(Ok(())) => fmi2OK,
        Ok(Err(e)) => comp.inst.fail(call, &e) as fmi2Status,
        Err(p) => {
            let what = p
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| p.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown panic".into());
            let e = CallError {
                status: Status::Error,
                message: format!("internal error (caught panic): {what}"),
            };
            // The logger itself might panic; never let that cross the boundary.
            let _ = catch_unwind(AssertUnwindSafe(|| comp.inst.fail(call, &e)));
            fmi2Error
        }
    }
}

/// [`guarded`] for an array getter `(vr, nvr, value)`: NULL `vr` or `value` with `nvr > 0` is an
/// error naming the argument, then `body` with both as slices.
unsafe fn get_array<T>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut T,
    body: impl FnOnce(&mut Component, &[fmi2ValueReference], &mut [T]) -> CallResult,
) -> fmi2Status {
    unsafe {
        guarded(c, Call::Get, |comp| {
            let vr = slice(vr, nvr).ok_or_else(|| null_arg("vr"))?;
            let out = slice_mut(value, nvr).ok_or_else(|| null_arg("value"))?;
            body(comp, vr, out)
        })
    }
}

/// [`guarded`] for an array setter `(vr, nvr, value)`, as [`get_array`].
unsafe fn set_array<T>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const T,
    body: impl FnOnce(&mut Component, &[fmi2ValueReference], &[T]) -> CallResult,
) -> fmi2Status {
    unsafe {
        guarded(c, Call::Set, |comp| {
            let vr = slice(vr, nvr).ok_or_else(|| null_arg("vr"))?;
            let v = slice(value, nvr).ok_or_else(|| null_arg("value"))?;
            body(comp, vr, v)
        })
    }
}

/// [`guarded`] for a status getter `(s, value)`: NULL `value` is an error, then `body` with it.
unsafe fn get_status<T>(
    c: fmi2Component,
    value: *mut T,
    body: impl FnOnce(&mut Component, &mut T) -> CallResult,
) -> fmi2Status {
    unsafe {
        guarded(c, Call::GetStatus, |comp| {
            if value.is_null() {
                return Err(null_arg("value"));
            }
            // SAFETY: non-null; the FMI caller passes a writable fmi2 value.
            body(comp, &mut *value)
        })
    }
}

// ---------------------------------------------------------------- inquiry

#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    c"default".as_ptr()
}

#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetVersion() -> *const c_char {
    c"2.0".as_ptr()
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetDebugLogging(
    c: fmi2Component,
    loggingOn: fmi2Boolean,
    nCategories: usize,
    categories: *const fmi2String,
) -> fmi2Status {
    unsafe {
        guarded(c, Call::SetDebugLogging, |comp| {
            let cats = slice(categories, nCategories).ok_or_else(|| null_arg("categories"))?;
            let mut v = Vec::with_capacity(cats.len());
            for &p in cats {
                v.push(
                    cstr(p)
                        .ok_or_else(|| null_arg("categories[i]"))?
                        .to_string(),
                );
            }
            comp.inst.set_debug_logging(loggingOn != fmi2False, v)
        })
    }
}

// ---------------------------------------------------------------- lifecycle

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Instantiate(
    instanceName: fmi2String,
    fmuType: fmi2Type,
    fmuGUID: fmi2String,
    fmuResourceLocation: fmi2String,
    functions: *const fmi2CallbackFunctions,
    _visible: fmi2Boolean,
    loggingOn: fmi2Boolean,
) -> fmi2Component {
    if functions.is_null() {
        return std::ptr::null_mut();
    }
    let r = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: non-null, points to the host's callback struct.
        let f = unsafe { *functions };
        let Some(name) = (unsafe { cstr(instanceName) }) else {
            log_raw(
                &f,
                "?",
                "fmi2Instantiate: instanceName is NULL or not UTF-8",
            );
            return std::ptr::null_mut();
        };
        if fmuType != fmi2CoSimulation {
            log_raw(
                &f,
                name,
                &format!(
                    "fmi2Instantiate: fmuType {fmuType} not supported; RingTire is Co-Simulation only (fmi2CoSimulation = 1)"
                ),
            );
            return std::ptr::null_mut();
        }
        let guid = unsafe { cstr(fmuGUID) }.unwrap_or("<NULL>");
        if guid != GUID {
            log_raw(
                &f,
                name,
                &format!(
                    "fmi2Instantiate: GUID \"{guid}\" does not match this binary's \"{GUID}\" (modelDescription.xml from another build?)"
                ),
            );
            return std::ptr::null_mut();
        }
        let logger = HostLogger {
            logger: f.logger,
            env: f.componentEnvironment,
            name: to_cstring(name),
        };
        let res = match unsafe { cstr(fmuResourceLocation) } {
            None => None,
            Some(uri) => match parse_resource_location(uri) {
                Ok(r) => Some(r),
                Err(m) => {
                    log_raw(&f, name, &format!("fmi2Instantiate: {m}"));
                    return std::ptr::null_mut();
                }
            },
        };
        let log_fn = Box::new(move |s: Status, cat: &str, msg: &str| logger.log(s, cat, msg));
        match Instance::new(name, res, loggingOn != fmi2False, log_fn) {
            Ok(inst) => {
                inst.log(Status::Ok, "logAll", "fmi2Instantiate: ok");
                Box::into_raw(Box::new(Component {
                    inst,
                    strings: Vec::new(),
                    string_scratch: Vec::new(),
                    bool_scratch: Vec::new(),
                })) as fmi2Component
            }
            Err(e) => {
                log_raw(&f, name, &format!("fmi2Instantiate: {}", e.message));
                std::ptr::null_mut()
            }
        }
    }));
    r.unwrap_or(std::ptr::null_mut())
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2FreeInstance(c: fmi2Component) {
    if c.is_null() {
        return;
    }
    let _ = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: produced by Box::into_raw in fmi2Instantiate; the master frees it once.
        drop(unsafe { Box::from_raw(c as *mut Component) });
    }));
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetupExperiment(
    c: fmi2Component,
    _toleranceDefined: fmi2Boolean,
    _tolerance: fmi2Real,
    startTime: fmi2Real,
    stopTimeDefined: fmi2Boolean,
    stopTime: fmi2Real,
) -> fmi2Status {
    unsafe {
        guarded(c, Call::SetupExperiment, |comp| {
            let stop = (stopTimeDefined != fmi2False).then_some(stopTime);
            comp.inst.setup_experiment(startTime, stop)
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status {
    unsafe {
        guarded(c, Call::EnterInitializationMode, |comp| {
            comp.inst.enter_initialization_mode()
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status {
    unsafe {
        guarded(c, Call::ExitInitializationMode, |comp| {
            comp.inst.exit_initialization_mode()
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Terminate(c: fmi2Component) -> fmi2Status {
    unsafe { guarded(c, Call::Terminate, |comp| comp.inst.terminate()) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Reset(c: fmi2Component) -> fmi2Status {
    unsafe { guarded(c, Call::Reset, |comp| comp.inst.reset()) }
}

// ---------------------------------------------------------------- get / set

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Real,
) -> fmi2Status {
    unsafe {
        get_array(c, vr, nvr, value, |comp, vr, out| {
            comp.inst.get_real(vr, out)
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetInteger(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Integer,
) -> fmi2Status {
    unsafe {
        get_array(c, vr, nvr, value, |comp, vr, out| {
            comp.inst.get_integer(vr, out)
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetBoolean(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    unsafe {
        get_array(c, vr, nvr, value, |comp, vr, out| {
            comp.bool_scratch.clear();
            comp.bool_scratch.resize(nvr, false);
            comp.inst.get_boolean(vr, &mut comp.bool_scratch)?;
            for (o, b) in out.iter_mut().zip(comp.bool_scratch.iter()) {
                *o = if *b { fmi2True } else { fmi2False };
            }
            Ok(())
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2String,
) -> fmi2Status {
    unsafe {
        get_array(c, vr, nvr, value, |comp, vr, out| {
            comp.inst.get_string(vr, &mut comp.string_scratch)?;
            comp.strings = comp.string_scratch.iter().map(|s| to_cstring(s)).collect();
            for (o, s) in out.iter_mut().zip(comp.strings.iter()) {
                *o = s.as_ptr();
            }
            Ok(())
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Real,
) -> fmi2Status {
    unsafe { set_array(c, vr, nvr, value, |comp, vr, v| comp.inst.set_real(vr, v)) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetInteger(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Integer,
) -> fmi2Status {
    unsafe {
        set_array(c, vr, nvr, value, |comp, vr, v| {
            comp.inst.set_integer(vr, v)
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetBoolean(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Boolean,
) -> fmi2Status {
    unsafe {
        set_array(c, vr, nvr, value, |comp, vr, v| {
            comp.bool_scratch.clear();
            comp.bool_scratch.extend(v.iter().map(|b| *b != fmi2False));
            let b = std::mem::take(&mut comp.bool_scratch);
            let r = comp.inst.set_boolean(vr, &b);
            comp.bool_scratch = b;
            r
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2String,
) -> fmi2Status {
    unsafe {
        set_array(c, vr, nvr, value, |comp, vr, v| {
            let mut s = Vec::with_capacity(nvr);
            for &p in v {
                s.push(cstr(p).ok_or_else(|| null_arg("value[i] (or not UTF-8)"))?);
            }
            comp.inst.set_string(vr, &s)
        })
    }
}

// ---------------------------------------------------------------- FMU state

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetFMUstate(
    c: fmi2Component,
    FMUstate: *mut fmi2FMUstate,
) -> fmi2Status {
    unsafe {
        guarded(c, Call::GetFMUstate, |comp| {
            if FMUstate.is_null() {
                return Err(null_arg("FMUstate"));
            }
            let snap = comp.inst.snapshot();
            if (*FMUstate).is_null() {
                *FMUstate = Box::into_raw(Box::new(snap)) as fmi2FMUstate;
            } else {
                // Reuse a state this instance returned earlier (FMI 2.0.4 §2.1.8).
                *(*FMUstate as *mut Data) = snap;
            }
            Ok(())
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetFMUstate(c: fmi2Component, FMUstate: fmi2FMUstate) -> fmi2Status {
    unsafe {
        guarded(c, Call::SetFMUstate, |comp| {
            if FMUstate.is_null() {
                return Err(null_arg("FMUstate"));
            }
            let s = &*(FMUstate as *const Data);
            comp.inst.restore(s);
            Ok(())
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2FreeFMUstate(
    c: fmi2Component,
    FMUstate: *mut fmi2FMUstate,
) -> fmi2Status {
    unsafe {
        guarded(c, Call::FreeFMUstate, |_| {
            if FMUstate.is_null() || (*FMUstate).is_null() {
                return Ok(()); // nothing to free
            }
            drop(Box::from_raw(*FMUstate as *mut Data));
            *FMUstate = std::ptr::null_mut();
            Ok(())
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
    c: fmi2Component,
    FMUstate: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    unsafe {
        guarded(c, Call::Serialize, |_| {
            if FMUstate.is_null() {
                return Err(null_arg("FMUstate"));
            }
            if size.is_null() {
                return Err(null_arg("size"));
            }
            let s = &*(FMUstate as *const Data);
            *size = Instance::serialize(s)?.len();
            Ok(())
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SerializeFMUstate(
    c: fmi2Component,
    FMUstate: fmi2FMUstate,
    serializedState: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    unsafe {
        guarded(c, Call::Serialize, |_| {
            if FMUstate.is_null() {
                return Err(null_arg("FMUstate"));
            }
            let s = &*(FMUstate as *const Data);
            let bytes = Instance::serialize(s)?;
            if size < bytes.len() {
                return Err(CallError {
                    status: Status::Error,
                    message: format!(
                        "buffer of {size} bytes is smaller than the serialized state ({} bytes, see fmi2SerializedFMUstateSize)",
                        bytes.len()
                    ),
                });
            }
            let out = slice_mut(serializedState as *mut u8, bytes.len())
                .ok_or_else(|| null_arg("serializedState"))?;
            out.copy_from_slice(&bytes);
            Ok(())
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
    c: fmi2Component,
    serializedState: *const fmi2Byte,
    size: usize,
    FMUstate: *mut fmi2FMUstate,
) -> fmi2Status {
    unsafe {
        guarded(c, Call::DeSerialize, |comp| {
            if FMUstate.is_null() {
                return Err(null_arg("FMUstate"));
            }
            let bytes = slice(serializedState as *const u8, size)
                .ok_or_else(|| null_arg("serializedState"))?;
            let data = comp.inst.deserialize(bytes)?;
            if (*FMUstate).is_null() {
                *FMUstate = Box::into_raw(Box::new(data)) as fmi2FMUstate;
            } else {
                *(*FMUstate as *mut Data) = data;
            }
            Ok(())
        })
    }
}

// ---------------------------------------------------------------- derivatives

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
    c: fmi2Component,
    vUnknown_ref: *const fmi2ValueReference,
    nUnknown: usize,
    vKnown_ref: *const fmi2ValueReference,
    nKnown: usize,
    dvKnown: *const fmi2Real,
    dvUnknown: *mut fmi2Real,
) -> fmi2Status {
    unsafe {
        guarded(c, Call::GetDirectionalDerivative, |comp| {
            let u = slice(vUnknown_ref, nUnknown).ok_or_else(|| null_arg("vUnknown_ref"))?;
            let k = slice(vKnown_ref, nKnown).ok_or_else(|| null_arg("vKnown_ref"))?;
            let dk = slice(dvKnown, nKnown).ok_or_else(|| null_arg("dvKnown"))?;
            let du = slice_mut(dvUnknown, nUnknown).ok_or_else(|| null_arg("dvUnknown"))?;
            comp.inst.directional_derivative(u, k, dk, du)
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    order: *const fmi2Integer,
    value: *const fmi2Real,
) -> fmi2Status {
    unsafe {
        guarded(c, Call::SetRealInputDerivatives, |comp| {
            let vr = slice(vr, nvr).ok_or_else(|| null_arg("vr"))?;
            let o = slice(order, nvr).ok_or_else(|| null_arg("order"))?;
            let v = slice(value, nvr).ok_or_else(|| null_arg("value"))?;
            comp.inst.set_real_input_derivatives(vr, o, v)
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    order: *const fmi2Integer,
    value: *mut fmi2Real,
) -> fmi2Status {
    unsafe {
        guarded(c, Call::GetRealOutputDerivatives, |_| {
            if nvr == 0 {
                return Ok(());
            }
            let _ = (vr, order, value);
            Err(CallError {
                status: Status::Error,
                message: "output derivatives are not provided (maxOutputDerivativeOrder = 0)"
                    .into(),
            })
        })
    }
}

// ---------------------------------------------------------------- stepping

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2DoStep(
    c: fmi2Component,
    currentCommunicationPoint: fmi2Real,
    communicationStepSize: fmi2Real,
    _noSetFMUStatePriorToCurrentPoint: fmi2Boolean,
) -> fmi2Status {
    unsafe {
        guarded(c, Call::DoStep, |comp| {
            comp.inst
                .do_step(currentCommunicationPoint, communicationStepSize)
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2CancelStep(c: fmi2Component) -> fmi2Status {
    // Steps are synchronous: there is never a pending step to cancel (check_state reports it).
    unsafe { guarded(c, Call::CancelStep, |_| Ok(())) }
}

fn no_status(kind: fmi2StatusKind, what: &str) -> CallError {
    CallError {
        status: Status::Discard,
        message: format!(
            "status kind {kind} is not available from {what}: no asynchronous step is pending"
        ),
    }
}

fn bad_kind(kind: fmi2StatusKind, what: &str) -> CallError {
    CallError {
        status: Status::Error,
        message: format!("status kind {kind} is not a valid kind for {what}"),
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Status,
) -> fmi2Status {
    unsafe {
        get_status(c, value, |_, _| match s {
            fmi2DoStepStatus => Err(no_status(s, "fmi2GetStatus")),
            _ => Err(bad_kind(s, "fmi2GetStatus (only fmi2DoStepStatus)")),
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetRealStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Real,
) -> fmi2Status {
    unsafe {
        get_status(c, value, |comp, value| match s {
            fmi2LastSuccessfulTime => {
                *value = comp.inst.last_successful_time();
                Ok(())
            }
            _ => Err(bad_kind(
                s,
                "fmi2GetRealStatus (only fmi2LastSuccessfulTime)",
            )),
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetIntegerStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Integer,
) -> fmi2Status {
    unsafe {
        get_status(c, value, |_, _| {
            // FMI 2.0 defines no integer status kind.
            Err(bad_kind(s, "fmi2GetIntegerStatus (FMI 2.0 defines none)"))
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetBooleanStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    unsafe {
        get_status(c, value, |comp, value| match s {
            fmi2Terminated => {
                *value = if comp.inst.wants_terminate() {
                    fmi2True
                } else {
                    fmi2False
                };
                Ok(())
            }
            _ => Err(bad_kind(s, "fmi2GetBooleanStatus (only fmi2Terminated)")),
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetStringStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2String,
) -> fmi2Status {
    unsafe {
        get_status(c, value, |_, _| match s {
            fmi2PendingStatus => Err(no_status(s, "fmi2GetStringStatus")),
            _ => Err(bad_kind(s, "fmi2GetStringStatus (only fmi2PendingStatus)")),
        })
    }
}

/// The instance's FMI state (for tests through the rlib); None for NULL.
pub unsafe fn component_state(c: fmi2Component) -> Option<FmiState> {
    if c.is_null() {
        None
    } else {
        // SAFETY: produced by fmi2Instantiate.
        Some(unsafe { &*(c as *const Component) }.inst.data.state)
    }
}
