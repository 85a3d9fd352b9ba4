//! The FMI 2.0 co-simulation C interface (`fmi2Functions.h`): every `extern "C"` function of
//! the FMU, over the plant (Eq. 1, 3-6 with the actuator and the disturbance of Eq. 2) or the
//! sampled depth law (Eq. 13 or Eq. 56) of [`crate::Model`].
//!
//! Every function null-checks its pointers, runs its body under `catch_unwind` (no panic
//! crosses the C boundary), reports errors through the environment's logger callback and
//! returns `fmi2Error`. Model exchange, FMU state get/set, directional derivatives and input
//! derivatives are not provided: they return `fmi2Error` with a log line saying so (the model
//! description declares none of them).
#![allow(non_camel_case_types, non_snake_case, non_upper_case_globals)]
// The C interface takes raw pointers; every one is checked before use.
#![allow(clippy::missing_safety_doc)]

use crate::resources::{self, Role};
use crate::Model;
use std::ffi::{c_char, c_int, c_void, CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};

/// `fmi2Component`: an instance.
pub type fmi2Component = *mut c_void;
/// `fmi2ComponentEnvironment`: the importer's pointer, handed back to the logger.
pub type fmi2ComponentEnvironment = *mut c_void;
/// `fmi2FMUstate` (not supported).
pub type fmi2FMUstate = *mut c_void;
/// `fmi2ValueReference`.
pub type fmi2ValueReference = u32;
/// `fmi2Real`.
pub type fmi2Real = f64;
/// `fmi2Integer`.
pub type fmi2Integer = c_int;
/// `fmi2Boolean`.
pub type fmi2Boolean = c_int;
/// `fmi2String`.
pub type fmi2String = *const c_char;
/// `fmi2Byte`.
pub type fmi2Byte = c_char;
/// `fmi2Status`.
pub type fmi2Status = c_int;
/// `fmi2OK`.
pub const fmi2OK: fmi2Status = 0;
/// `fmi2Warning`.
pub const fmi2Warning: fmi2Status = 1;
/// `fmi2Discard`.
pub const fmi2Discard: fmi2Status = 2;
/// `fmi2Error`.
pub const fmi2Error: fmi2Status = 3;
/// `fmi2Fatal`.
pub const fmi2Fatal: fmi2Status = 4;
/// `fmi2Type`: `fmi2ModelExchange` = 0, `fmi2CoSimulation` = 1.
pub type fmi2Type = c_int;
/// `fmi2CoSimulation`.
pub const fmi2CoSimulation: fmi2Type = 1;
/// `fmi2StatusKind`.
pub type fmi2StatusKind = c_int;

/// `fmi2CallbackLogger`: `(env, instanceName, status, category, message, ...)`, printf-style.
pub type fmi2CallbackLogger =
    unsafe extern "C" fn(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String, fmi2String, ...);

/// `fmi2CallbackFunctions`.
#[repr(C)]
pub struct fmi2CallbackFunctions {
    /// The logger.
    pub logger: Option<fmi2CallbackLogger>,
    /// `allocateMemory` (unused: the FMU allocates with Rust's allocator).
    pub allocateMemory: Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>,
    /// `freeMemory` (unused).
    pub freeMemory: Option<unsafe extern "C" fn(*mut c_void)>,
    /// `stepFinished` (unused: steps are synchronous).
    pub stepFinished: Option<unsafe extern "C" fn(fmi2ComponentEnvironment, fmi2Status)>,
    /// The importer's pointer.
    pub componentEnvironment: fmi2ComponentEnvironment,
}

/// Where an instance is in the FMI 2.0 state machine.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Phase {
    Instantiated,
    Initialization,
    Stepping,
    Terminated,
    Failed,
}

/// One instance.
pub struct Instance {
    name: CString,
    logger: Option<fmi2CallbackLogger>,
    env: fmi2ComponentEnvironment,
    logging: bool,
    role: Role,
    model: Model,
    /// The model as instantiated, for `fmi2Reset`.
    initial: Model,
    phase: Phase,
}

const TYPES_PLATFORM: &CStr = c"default";
const VERSION: &CStr = c"2.0";

fn log_to(
    logger: Option<fmi2CallbackLogger>,
    env: fmi2ComponentEnvironment,
    name: &CStr,
    status: fmi2Status,
    message: &str,
) {
    let Some(logger) = logger else { return };
    let category: &CStr = match status {
        fmi2OK => c"logAll",
        fmi2Warning => c"logStatusWarning",
        _ => c"logStatusError",
    };
    // The message goes through "%s", so a '%' in it is never read as a format.
    let text = CString::new(message.replace('\0', " ")).unwrap_or_default();
    unsafe { logger(env, name.as_ptr(), status, category.as_ptr(), c"%s".as_ptr(), text.as_ptr()) };
}

impl Instance {
    fn error(&mut self, message: &str) -> fmi2Status {
        log_to(self.logger, self.env, &self.name, fmi2Error, message);
        fmi2Error
    }
}

/// Runs `body` on the instance `c`, catching panics; an `Err` is logged and is `fmi2Error`.
unsafe fn with_instance(
    c: fmi2Component,
    what: &str,
    body: impl FnOnce(&mut Instance) -> Result<fmi2Status, String>,
) -> fmi2Status {
    if c.is_null() {
        return fmi2Error;
    }
    let inst = unsafe { &mut *(c as *mut Instance) };
    let (logger, env, name) = (inst.logger, inst.env, inst.name.clone());
    match catch_unwind(AssertUnwindSafe(|| body(inst))) {
        Ok(Ok(status)) => status,
        Ok(Err(message)) => {
            log_to(logger, env, &name, fmi2Error, &format!("{what}: {message}"));
            fmi2Error
        }
        Err(_) => {
            log_to(logger, env, &name, fmi2Error, &format!("{what}: internal error (a panic was caught)"));
            inst.phase = Phase::Failed;
            fmi2Error
        }
    }
}

/// `fmi2GetTypesPlatform`.
#[no_mangle]
pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    TYPES_PLATFORM.as_ptr()
}

/// `fmi2GetVersion`.
#[no_mangle]
pub extern "C" fn fmi2GetVersion() -> *const c_char {
    VERSION.as_ptr()
}

/// `fmi2SetDebugLogging`: on or off for the instance (categories are not filtered).
#[no_mangle]
pub unsafe extern "C" fn fmi2SetDebugLogging(
    c: fmi2Component,
    loggingOn: fmi2Boolean,
    _nCategories: usize,
    _categories: *const fmi2String,
) -> fmi2Status {
    unsafe {
        with_instance(c, "fmi2SetDebugLogging", |i| {
            i.logging = loggingOn != 0;
            Ok(fmi2OK)
        })
    }
}

/// `fmi2Instantiate`: reads the scenario from `fmuResourceLocation` (a `file:` URI), checks
/// the GUID against the resources' content and builds the model. Null on any failure, with
/// the reason logged.
#[no_mangle]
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
    let (logger, env) = unsafe { ((*functions).logger, (*functions).componentEnvironment) };
    let name =
        if instanceName.is_null() { CString::default() } else { unsafe { CStr::from_ptr(instanceName) }.to_owned() };
    let build = || -> Result<Instance, String> {
        if instanceName.is_null() {
            return Err("instanceName is null".into());
        }
        if fmuType != fmi2CoSimulation {
            return Err(format!("fmuType {fmuType}: this FMU is for co-simulation only (fmi2CoSimulation = 1)"));
        }
        let text = |p: fmi2String, what: &str| -> Result<String, String> {
            if p.is_null() {
                return Err(format!("{what} is null"));
            }
            unsafe { CStr::from_ptr(p) }.to_str().map(str::to_owned).map_err(|_| format!("{what} is not UTF-8"))
        };
        let guid = text(fmuGUID, "fmuGUID")?;
        let location = text(fmuResourceLocation, "fmuResourceLocation")?;
        let dir = resources::path_from_uri(&location)?;
        let (role, scenario) = resources::load(&dir, &guid)?;
        let model =
            Model::build(role, &scenario).map_err(|e| format!("{}: {e}", dir.join(resources::SCENARIO).display()))?;
        Ok(Instance {
            name: name.clone(),
            logger,
            env,
            logging: loggingOn != 0,
            role,
            initial: model.clone(),
            model,
            phase: Phase::Instantiated,
        })
    };
    match catch_unwind(AssertUnwindSafe(build)) {
        Ok(Ok(inst)) => {
            if inst.logging {
                let what = format!("instantiated the {} FMU", inst.role.as_str());
                log_to(logger, env, &name, fmi2OK, &what);
            }
            Box::into_raw(Box::new(inst)) as fmi2Component
        }
        Ok(Err(message)) => {
            log_to(logger, env, &name, fmi2Error, &format!("fmi2Instantiate: {message}"));
            std::ptr::null_mut()
        }
        Err(_) => {
            log_to(logger, env, &name, fmi2Error, "fmi2Instantiate: internal error (a panic was caught)");
            std::ptr::null_mut()
        }
    }
}

/// `fmi2FreeInstance`.
#[no_mangle]
pub unsafe extern "C" fn fmi2FreeInstance(c: fmi2Component) {
    if c.is_null() {
        return;
    }
    let _ = catch_unwind(AssertUnwindSafe(|| drop(unsafe { Box::from_raw(c as *mut Instance) })));
}

/// `fmi2SetupExperiment`: the scenario starts at rest at t = 0 and ends at its duration.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetupExperiment(
    c: fmi2Component,
    _toleranceDefined: fmi2Boolean,
    _tolerance: fmi2Real,
    startTime: fmi2Real,
    stopTimeDefined: fmi2Boolean,
    stopTime: fmi2Real,
) -> fmi2Status {
    unsafe {
        with_instance(c, "fmi2SetupExperiment", |i| {
            if i.phase != Phase::Instantiated {
                return Err("called after initialization".into());
            }
            if startTime != 0.0 {
                return Err(format!("startTime {startTime} s: the scenario starts at t = 0"));
            }
            let stop = i.model.stop_time();
            if stopTimeDefined != 0 && !(stopTime <= stop * (1.0 + 1e-12)) {
                return Err(format!(
                    "stopTime {stopTime} s is past simulation.duration_s = {stop} s, the time the FMU's scenario is \
                     built for (export a scenario with a longer duration)"
                ));
            }
            Ok(fmi2OK)
        })
    }
}

/// `fmi2EnterInitializationMode`.
#[no_mangle]
pub unsafe extern "C" fn fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status {
    unsafe {
        with_instance(c, "fmi2EnterInitializationMode", |i| {
            if i.phase != Phase::Instantiated {
                return Err("called twice or after initialization".into());
            }
            i.phase = Phase::Initialization;
            Ok(fmi2OK)
        })
    }
}

/// `fmi2ExitInitializationMode`.
#[no_mangle]
pub unsafe extern "C" fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status {
    unsafe {
        with_instance(c, "fmi2ExitInitializationMode", |i| {
            if i.phase != Phase::Initialization {
                return Err("not in initialization mode".into());
            }
            i.phase = Phase::Stepping;
            Ok(fmi2OK)
        })
    }
}

/// `fmi2Terminate`.
#[no_mangle]
pub unsafe extern "C" fn fmi2Terminate(c: fmi2Component) -> fmi2Status {
    unsafe {
        with_instance(c, "fmi2Terminate", |i| {
            i.phase = Phase::Terminated;
            Ok(fmi2OK)
        })
    }
}

/// `fmi2Reset`: back to the instantiated model.
#[no_mangle]
pub unsafe extern "C" fn fmi2Reset(c: fmi2Component) -> fmi2Status {
    unsafe {
        with_instance(c, "fmi2Reset", |i| {
            i.model = i.initial.clone();
            i.phase = Phase::Instantiated;
            Ok(fmi2OK)
        })
    }
}

/// The `n` value references at `vr` (empty for `n = 0`), or why not.
unsafe fn refs<'a>(vr: *const fmi2ValueReference, n: usize) -> Result<&'a [u32], String> {
    if n == 0 {
        return Ok(&[]);
    }
    if vr.is_null() {
        return Err("vr is null".into());
    }
    Ok(unsafe { std::slice::from_raw_parts(vr, n) })
}

/// `fmi2GetReal`.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Real,
) -> fmi2Status {
    unsafe {
        with_instance(c, "fmi2GetReal", |i| {
            let refs = refs(vr, nvr)?;
            if nvr > 0 && value.is_null() {
                return Err("value is null".into());
            }
            if i.phase == Phase::Failed {
                return Err("the instance failed earlier".into());
            }
            for (k, &r) in refs.iter().enumerate() {
                let v = i.model.get(r)?;
                *value.add(k) = v;
            }
            Ok(fmi2OK)
        })
    }
}

/// `fmi2SetReal`: inputs only.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Real,
) -> fmi2Status {
    unsafe {
        with_instance(c, "fmi2SetReal", |i| {
            let refs = refs(vr, nvr)?;
            if nvr > 0 && value.is_null() {
                return Err("value is null".into());
            }
            for (k, &r) in refs.iter().enumerate() {
                i.model.set(r, *value.add(k))?;
            }
            Ok(fmi2OK)
        })
    }
}

/// `fmi2GetInteger`: the FMUs have no Integer variables.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetInteger(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    _value: *mut fmi2Integer,
) -> fmi2Status {
    unsafe { no_such_variables(c, "fmi2GetInteger", vr, nvr) }
}

/// `fmi2GetBoolean`: the FMUs have no Boolean variables.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetBoolean(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    _value: *mut fmi2Boolean,
) -> fmi2Status {
    unsafe { no_such_variables(c, "fmi2GetBoolean", vr, nvr) }
}

/// `fmi2GetString`: the FMUs have no String variables.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    _value: *mut fmi2String,
) -> fmi2Status {
    unsafe { no_such_variables(c, "fmi2GetString", vr, nvr) }
}

/// `fmi2SetInteger`: the FMUs have no Integer variables.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetInteger(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    _value: *const fmi2Integer,
) -> fmi2Status {
    unsafe { no_such_variables(c, "fmi2SetInteger", vr, nvr) }
}

/// `fmi2SetBoolean`: the FMUs have no Boolean variables.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetBoolean(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    _value: *const fmi2Boolean,
) -> fmi2Status {
    unsafe { no_such_variables(c, "fmi2SetBoolean", vr, nvr) }
}

/// `fmi2SetString`: the FMUs have no String variables.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    _value: *const fmi2String,
) -> fmi2Status {
    unsafe { no_such_variables(c, "fmi2SetString", vr, nvr) }
}

/// OK for an empty request, an error naming the function otherwise.
unsafe fn no_such_variables(c: fmi2Component, what: &str, vr: *const fmi2ValueReference, nvr: usize) -> fmi2Status {
    unsafe {
        with_instance(c, what, |_| {
            let refs = refs(vr, nvr)?;
            match refs.first() {
                None => Ok(fmi2OK),
                Some(r) => Err(format!("no variable of this type (valueReference {r}); every variable is a Real")),
            }
        })
    }
}

mod unsupported;
pub use unsupported::*;

/// An error for a function the FMU does not provide.
unsafe fn unsupported(c: fmi2Component, what: &str) -> fmi2Status {
    unsafe { with_instance(c, what, |_| Err("not supported by this FMU (see its modelDescription.xml)".into())) }
}

/// `fmi2DoStep`: advances from `currentCommunicationPoint` (the FMU's time) by
/// `communicationStepSize`, the inputs held.
#[no_mangle]
pub unsafe extern "C" fn fmi2DoStep(
    c: fmi2Component,
    currentCommunicationPoint: fmi2Real,
    communicationStepSize: fmi2Real,
    _noSetFMUStatePriorToCurrentPoint: fmi2Boolean,
) -> fmi2Status {
    unsafe {
        with_instance(c, "fmi2DoStep", |i| {
            match i.phase {
                Phase::Stepping => {}
                Phase::Failed => return Err("the instance failed earlier".into()),
                _ => return Err("not initialized (call fmi2ExitInitializationMode first)".into()),
            }
            // A refused step changes nothing; a plant that diverged refuses every later step.
            if let Err(e) = i.model.do_step(currentCommunicationPoint, communicationStepSize) {
                return Ok(i.error(&format!("fmi2DoStep: {e}")));
            }
            Ok(fmi2OK)
        })
    }
}

/// `fmi2CancelStep` (steps are synchronous: nothing to cancel).
#[no_mangle]
pub unsafe extern "C" fn fmi2CancelStep(c: fmi2Component) -> fmi2Status {
    unsafe { unsupported(c, "fmi2CancelStep") }
}

/// `fmi2GetStatus` (steps are synchronous: there is no pending status).
#[no_mangle]
pub unsafe extern "C" fn fmi2GetStatus(c: fmi2Component, _s: fmi2StatusKind, _value: *mut fmi2Status) -> fmi2Status {
    unsafe { unsupported(c, "fmi2GetStatus") }
}

/// `fmi2GetRealStatus`: `fmi2LastSuccessfulTime` (kind 2) is the FMU's time.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealStatus(c: fmi2Component, s: fmi2StatusKind, value: *mut fmi2Real) -> fmi2Status {
    unsafe {
        with_instance(c, "fmi2GetRealStatus", |i| {
            if value.is_null() {
                return Err("value is null".into());
            }
            if s != 2 {
                return Err(format!("status kind {s}: only fmi2LastSuccessfulTime (2) is a Real status"));
            }
            *value = i.model.time();
            Ok(fmi2OK)
        })
    }
}

/// `fmi2GetIntegerStatus` (none).
#[no_mangle]
pub unsafe extern "C" fn fmi2GetIntegerStatus(
    c: fmi2Component,
    _s: fmi2StatusKind,
    _value: *mut fmi2Integer,
) -> fmi2Status {
    unsafe { unsupported(c, "fmi2GetIntegerStatus") }
}

/// `fmi2GetBooleanStatus`: `fmi2Terminated` (kind 3) is false; the FMU never ends a run itself.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetBooleanStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    unsafe {
        with_instance(c, "fmi2GetBooleanStatus", |_| {
            if value.is_null() {
                return Err("value is null".into());
            }
            if s != 3 {
                return Err(format!("status kind {s}: only fmi2Terminated (3) is a Boolean status"));
            }
            *value = 0;
            Ok(fmi2OK)
        })
    }
}

/// `fmi2GetStringStatus` (none).
#[no_mangle]
pub unsafe extern "C" fn fmi2GetStringStatus(
    c: fmi2Component,
    _s: fmi2StatusKind,
    _value: *mut fmi2String,
) -> fmi2Status {
    unsafe { unsupported(c, "fmi2GetStringStatus") }
}
