//! The FMI 2.0 Co-Simulation C API: all 34 functions. Each checks its
//! pointers and the call order, never lets a panic unwind into the importer
//! (`catch_unwind`; a panic is reported as fmi2Fatal), and delegates to the
//! instance and its model.

use crate::instance::{Instance, st};
use crate::types::*;
use crate::vars::Value;
use std::ffi::{CStr, CString, c_char, c_int};
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::PathBuf;

/// Run `f` on the instance behind `c`, turning a panic into fmi2Fatal.
fn with(c: Fmi2Component, call: &str, f: impl FnOnce(&mut Instance) -> Fmi2Status) -> Fmi2Status {
    if c.is_null() {
        return Fmi2Status::Error;
    }
    // SAFETY: a non-null component is one that fmi2Instantiate returned and
    // fmi2FreeInstance has not freed (the importer's side of the contract).
    let inst = unsafe { &mut *(c as *mut Instance) };
    match catch_unwind(AssertUnwindSafe(|| {
        if inst.state == st::FATAL {
            return Fmi2Status::Fatal;
        }
        if let Err(s) = inst.check(call) {
            return s;
        }
        f(inst)
    })) {
        Ok(s) => s,
        Err(_) => {
            inst.state = st::FATAL;
            inst.log(
                Fmi2Status::Fatal,
                2,
                &format!("{call}: internal error (panic); the instance is unusable"),
            );
            Fmi2Status::Fatal
        }
    }
}

/// A slice from an importer's (pointer, length); None when a non-empty array is null.
unsafe fn slice<'a, T>(p: *const T, n: usize) -> Option<&'a [T]> {
    if n == 0 {
        Some(&[])
    } else if p.is_null() {
        None
    } else {
        // SAFETY: the importer passes n valid elements.
        Some(unsafe { std::slice::from_raw_parts(p, n) })
    }
}

unsafe fn slice_mut<'a, T>(p: *mut T, n: usize) -> Option<&'a mut [T]> {
    if n == 0 {
        Some(&mut [])
    } else if p.is_null() {
        None
    } else {
        // SAFETY: the importer passes room for n elements.
        Some(unsafe { std::slice::from_raw_parts_mut(p, n) })
    }
}

static PLATFORM: &[u8] = b"default\0";
static VERSION: &[u8] = b"2.0\0";

/// fmi2GetTypesPlatform: "default".
#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    PLATFORM.as_ptr() as *const c_char
}

/// fmi2GetVersion: "2.0".
#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetVersion() -> *const c_char {
    VERSION.as_ptr() as *const c_char
}

/// A `file:` URI (or a plain path) to a directory path; None for other schemes.
pub fn resource_dir(uri: &str) -> Option<PathBuf> {
    let path = if let Some(rest) = uri.strip_prefix("file://") {
        // file:///abs/path or file://localhost/abs/path
        let rest = rest.strip_prefix("localhost").unwrap_or(rest);
        rest.to_string()
    } else if let Some(rest) = uri.strip_prefix("file:") {
        rest.to_string()
    } else if uri.contains("://") {
        return None;
    } else {
        uri.to_string()
    };
    // Percent-decoding (spaces and other reserved characters in the path).
    let b = path.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        let hex = |c: u8| (c as char).to_digit(16);
        if b[i] == b'%'
            && i + 2 < b.len()
            && let (Some(h), Some(l)) = (hex(b[i + 1]), hex(b[i + 2]))
        {
            out.push((h * 16 + l) as u8);
            i += 3;
            continue;
        }
        out.push(b[i]);
        i += 1;
    }
    Some(PathBuf::from(String::from_utf8(out).ok()?))
}

/// fmi2Instantiate: the GUID picks the model; a wrong GUID is logged and gives NULL.
///
/// # Safety
/// Pointers as the FMI 2.0 standard defines them.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Instantiate(
    instance_name: Fmi2String,
    fmu_type: Fmi2Type,
    fmu_guid: Fmi2String,
    resource_location: Fmi2String,
    functions: *const Fmi2CallbackFunctions,
    _visible: Fmi2Boolean,
    logging_on: Fmi2Boolean,
) -> Fmi2Component {
    let r = catch_unwind(|| {
        // SAFETY: the importer passes a valid callbacks struct or NULL.
        let (logger, env) = match unsafe { functions.as_ref() } {
            Some(f) => (f.logger, f.component_environment),
            None => (None, std::ptr::null_mut()),
        };
        let cstr = |p: Fmi2String| {
            if p.is_null() {
                None
            } else {
                // SAFETY: a NUL-terminated string from the importer.
                Some(unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned())
            }
        };
        let name = cstr(instance_name).unwrap_or_default();
        let cname = CString::new(name.clone()).unwrap_or_default();
        let say = |msg: &str| {
            if let Some(l) = logger {
                let text = CString::new(msg.replace('%', "%%")).unwrap_or_default();
                // SAFETY: the importer's logger with NUL-terminated strings.
                unsafe {
                    l(
                        env,
                        cname.as_ptr(),
                        Fmi2Status::Error,
                        c"logStatusError".as_ptr(),
                        text.as_ptr(),
                    )
                };
            }
        };
        if instance_name.is_null() || name.is_empty() {
            say("fmi2Instantiate: instanceName is NULL or empty");
            return std::ptr::null_mut();
        }
        if fmu_type != Fmi2Type::CoSimulation {
            say(
                "fmi2Instantiate: only Co-Simulation is supported (fmuType must be fmi2CoSimulation)",
            );
            return std::ptr::null_mut();
        }
        let Some(guid) = cstr(fmu_guid) else {
            say("fmi2Instantiate: fmuGUID is NULL");
            return std::ptr::null_mut();
        };
        let Some((desc, _)) = crate::descriptions().iter().find(|(_, g)| *g == guid) else {
            say(&format!(
                "fmi2Instantiate: fmuGUID {guid} matches none of this binary's models ({})",
                crate::descriptions()
                    .iter()
                    .map(|(d, g)| format!("{} {g}", d.header.model_identifier))
                    .collect::<Vec<_>>()
                    .join(", ")
            ));
            return std::ptr::null_mut();
        };
        let resources = cstr(resource_location).and_then(|u| resource_dir(&u));
        let model = match (desc.make)(resources.as_deref()) {
            Ok(m) => m,
            Err(e) => {
                say(&format!("fmi2Instantiate: {e}"));
                return std::ptr::null_mut();
            }
        };
        let inst = Instance::new(
            cname.clone(),
            desc,
            model,
            resources,
            logger,
            env,
            logging_on != 0,
        );
        inst.event(&format!(
            "fmi2Instantiate: {} ({})",
            desc.header.model_identifier, guid
        ));
        Box::into_raw(Box::new(inst)) as Fmi2Component
    });
    r.unwrap_or(std::ptr::null_mut())
}

/// fmi2FreeInstance.
///
/// # Safety
/// `c` from fmi2Instantiate, not yet freed.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2FreeInstance(c: Fmi2Component) {
    if c.is_null() {
        return;
    }
    let _ = catch_unwind(|| {
        // SAFETY: the instance fmi2Instantiate boxed.
        drop(unsafe { Box::from_raw(c as *mut Instance) });
    });
}

/// fmi2SetDebugLogging.
///
/// # Safety
/// Pointers as the standard defines them.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetDebugLogging(
    c: Fmi2Component,
    logging_on: Fmi2Boolean,
    n: usize,
    categories: *const Fmi2String,
) -> Fmi2Status {
    with(c, "fmi2SetDebugLogging", |i| {
        // SAFETY: n category strings.
        let Some(cats) = (unsafe { slice(categories, n) }) else {
            return i.fail("fmi2SetDebugLogging", "categories is NULL");
        };
        let mut names = Vec::with_capacity(n);
        for &p in cats {
            if p.is_null() {
                return i.fail("fmi2SetDebugLogging", "a category is NULL");
            }
            // SAFETY: NUL-terminated.
            names.push(unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned());
        }
        match i.set_logging(logging_on != 0, &names) {
            Ok(()) => Fmi2Status::Ok,
            Err(e) => {
                i.log(Fmi2Status::Error, 2, &format!("fmi2SetDebugLogging: {e}"));
                Fmi2Status::Error
            }
        }
    })
}

/// fmi2SetupExperiment: records the start time (tolerance and stop time unused).
#[unsafe(no_mangle)]
pub extern "C" fn fmi2SetupExperiment(
    c: Fmi2Component,
    _tolerance_defined: Fmi2Boolean,
    _tolerance: Fmi2Real,
    start_time: Fmi2Real,
    _stop_time_defined: Fmi2Boolean,
    _stop_time: Fmi2Real,
) -> Fmi2Status {
    with(c, "fmi2SetupExperiment", |i| {
        if !start_time.is_finite() {
            return i.fail(
                "fmi2SetupExperiment",
                &format!("startTime {start_time} is not finite"),
            );
        }
        i.time = start_time;
        Fmi2Status::Ok
    })
}

/// fmi2EnterInitializationMode.
#[unsafe(no_mangle)]
pub extern "C" fn fmi2EnterInitializationMode(c: Fmi2Component) -> Fmi2Status {
    with(c, "fmi2EnterInitializationMode", |i| {
        i.state = st::INIT;
        Fmi2Status::Ok
    })
}

/// fmi2ExitInitializationMode: the model builds itself from its parameters.
#[unsafe(no_mangle)]
pub extern "C" fn fmi2ExitInitializationMode(c: Fmi2Component) -> Fmi2Status {
    with(c, "fmi2ExitInitializationMode", |i| {
        match i.model.initialize() {
            Ok(()) => {
                i.state = st::STEP_COMPLETE;
                i.event("fmi2ExitInitializationMode: ready");
                Fmi2Status::Ok
            }
            Err(e) => i.fail("fmi2ExitInitializationMode", &e),
        }
    })
}

/// fmi2Terminate.
#[unsafe(no_mangle)]
pub extern "C" fn fmi2Terminate(c: Fmi2Component) -> Fmi2Status {
    with(c, "fmi2Terminate", |i| {
        i.state = st::TERMINATED;
        Fmi2Status::Ok
    })
}

/// fmi2Reset: a fresh model with start values, back in the instantiated state
/// (also the way out of the error state).
#[unsafe(no_mangle)]
pub extern "C" fn fmi2Reset(c: Fmi2Component) -> Fmi2Status {
    with(c, "fmi2Reset", |i| {
        match (i.desc.make)(i.resources.as_deref()) {
            Ok(m) => {
                i.model = m;
                i.state = st::INSTANTIATED;
                i.time = 0.0;
                Fmi2Status::Ok
            }
            Err(e) => i.fail("fmi2Reset", &e),
        }
    })
}

macro_rules! getter {
    ($fn:ident, $call:literal, $cty:ty, $ty:literal, $pat:pat => $out:expr) => {
        /// Read variables of this type.
        ///
        /// # Safety
        /// Arrays of `n` elements as the standard defines them.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $fn(
            c: Fmi2Component,
            vr: *const Fmi2ValueReference,
            n: usize,
            value: *mut $cty,
        ) -> Fmi2Status {
            with(c, $call, |i| {
                // SAFETY: n value references and n values.
                let (Some(vr), Some(out)) =
                    (unsafe { slice(vr, n) }, unsafe { slice_mut(value, n) })
                else {
                    return i.fail($call, "vr or value is NULL");
                };
                for (k, &r) in vr.iter().enumerate() {
                    match i.readable(r, $ty) {
                        Ok(idx) => match i.model.get(idx) {
                            $pat => out[k] = $out,
                            _ => return i.fail($call, "internal type mismatch"),
                        },
                        Err(e) => return i.fail($call, &e),
                    }
                }
                Fmi2Status::Ok
            })
        }
    };
}

getter!(fmi2GetReal, "fmi2GetReal", Fmi2Real, "Real", Value::Real(x) => x);
getter!(fmi2GetInteger, "fmi2GetInteger", Fmi2Integer, "Integer", Value::Integer(x) => x);
getter!(fmi2GetBoolean, "fmi2GetBoolean", Fmi2Boolean, "Boolean", Value::Boolean(x) => c_int::from(x));

/// fmi2GetString: the strings stay valid until the next call on this instance.
///
/// # Safety
/// Arrays of `n` elements as the standard defines them.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetString(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    n: usize,
    value: *mut Fmi2String,
) -> Fmi2Status {
    with(c, "fmi2GetString", |i| {
        // SAFETY: n value references and n values.
        let (Some(vr), Some(out)) = (unsafe { slice(vr, n) }, unsafe { slice_mut(value, n) })
        else {
            return i.fail("fmi2GetString", "vr or value is NULL");
        };
        let mut held = Vec::with_capacity(n);
        for &r in vr {
            match i.readable(r, "String") {
                Ok(idx) => match i.model.get(idx) {
                    Value::String(s) => {
                        held.push(CString::new(s.replace('\0', " ")).unwrap_or_default())
                    }
                    _ => return i.fail("fmi2GetString", "internal type mismatch"),
                },
                Err(e) => return i.fail("fmi2GetString", &e),
            }
        }
        for (k, s) in held.iter().enumerate() {
            out[k] = s.as_ptr();
        }
        i.strings = held;
        Fmi2Status::Ok
    })
}

macro_rules! setter {
    ($fn:ident, $call:literal, $cty:ty, $conv:expr) => {
        /// Write variables of this type (parameters and inputs; checked against
        /// type, causality, variability and the declared range).
        ///
        /// # Safety
        /// Arrays of `n` elements as the standard defines them.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $fn(
            c: Fmi2Component,
            vr: *const Fmi2ValueReference,
            n: usize,
            value: *const $cty,
        ) -> Fmi2Status {
            with(c, $call, |i| {
                // SAFETY: n value references and n values.
                let (Some(vr), Some(vals)) = (unsafe { slice(vr, n) }, unsafe { slice(value, n) })
                else {
                    return i.fail($call, "vr or value is NULL");
                };
                for (&r, &x) in vr.iter().zip(vals) {
                    #[allow(clippy::redundant_closure_call)]
                    let v: Result<Value, String> = ($conv)(x);
                    if let Err(e) = v.and_then(|v| i.write(r, v)) {
                        return i.fail($call, &e);
                    }
                }
                Fmi2Status::Ok
            })
        }
    };
}

setter!(fmi2SetReal, "fmi2SetReal", Fmi2Real, |x: f64| Ok(
    Value::Real(x)
));
setter!(
    fmi2SetInteger,
    "fmi2SetInteger",
    Fmi2Integer,
    |x: c_int| Ok(Value::Integer(x))
);
setter!(
    fmi2SetBoolean,
    "fmi2SetBoolean",
    Fmi2Boolean,
    |x: c_int| Ok(Value::Boolean(x != 0))
);
setter!(
    fmi2SetString,
    "fmi2SetString",
    Fmi2String,
    |p: Fmi2String| {
        if p.is_null() {
            Err("a string value is NULL".to_string())
        } else {
            // SAFETY: NUL-terminated.
            unsafe { CStr::from_ptr(p) }
                .to_str()
                .map(|s| Value::String(s.to_string()))
                .map_err(|_| "a string value is not UTF-8".to_string())
        }
    }
);

/// A saved state: the communication point and the model's bytes.
struct Saved(Vec<u8>);

fn pack(i: &Instance) -> Result<Vec<u8>, String> {
    let mut b = i.time.to_le_bytes().to_vec();
    b.extend(i.model.save()?);
    Ok(b)
}

fn unpack(i: &mut Instance, b: &[u8]) -> Result<(), String> {
    if b.len() < 8 {
        return Err("saved state too short".into());
    }
    let mut t = [0u8; 8];
    t.copy_from_slice(&b[..8]);
    i.model.restore(&b[8..])?;
    i.time = f64::from_le_bytes(t);
    Ok(())
}

/// fmi2GetFMUstate: a copy of everything the instance would need to continue.
///
/// # Safety
/// `state` points to a state pointer (NULL for a new one).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetFMUstate(c: Fmi2Component, state: *mut Fmi2FmuState) -> Fmi2Status {
    with(c, "fmi2GetFMUstate", |i| {
        if state.is_null() {
            return i.fail("fmi2GetFMUstate", "FMUstate is NULL");
        }
        match pack(i) {
            Ok(b) => {
                // SAFETY: state is a valid pointer to a state pointer.
                let slot = unsafe { &mut *state };
                if slot.is_null() {
                    *slot = Box::into_raw(Box::new(Saved(b))) as Fmi2FmuState;
                } else {
                    // SAFETY: a state this library made.
                    unsafe { (*(*slot as *mut Saved)).0 = b };
                }
                Fmi2Status::Ok
            }
            Err(e) => i.fail("fmi2GetFMUstate", &e),
        }
    })
}

/// fmi2SetFMUstate.
///
/// # Safety
/// `state` from fmi2GetFMUstate or fmi2DeSerializeFMUstate.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetFMUstate(c: Fmi2Component, state: Fmi2FmuState) -> Fmi2Status {
    with(c, "fmi2SetFMUstate", |i| {
        if state.is_null() {
            return i.fail("fmi2SetFMUstate", "FMUstate is NULL");
        }
        // SAFETY: a state this library made.
        let bytes = unsafe { &(*(state as *const Saved)).0 };
        match unpack(i, bytes) {
            Ok(()) => {
                if i.state & (st::ERROR | st::STEP_FAILED | st::STEP_CANCELED) != 0 {
                    i.state = st::STEP_COMPLETE;
                }
                Fmi2Status::Ok
            }
            Err(e) => i.fail("fmi2SetFMUstate", &e),
        }
    })
}

/// fmi2FreeFMUstate.
///
/// # Safety
/// `state` points to a state pointer this library made (or NULL).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2FreeFMUstate(
    c: Fmi2Component,
    state: *mut Fmi2FmuState,
) -> Fmi2Status {
    with(c, "fmi2FreeFMUstate", |_| {
        if !state.is_null() {
            // SAFETY: a valid pointer to a state pointer.
            let slot = unsafe { &mut *state };
            if !slot.is_null() {
                // SAFETY: boxed by fmi2GetFMUstate or fmi2DeSerializeFMUstate.
                drop(unsafe { Box::from_raw(*slot as *mut Saved) });
                *slot = std::ptr::null_mut();
            }
        }
        Fmi2Status::Ok
    })
}

/// fmi2SerializedFMUstateSize.
///
/// # Safety
/// `state` made by this library; `size` valid.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
    c: Fmi2Component,
    state: Fmi2FmuState,
    size: *mut usize,
) -> Fmi2Status {
    with(c, "fmi2SerializedFMUstateSize", |i| {
        if state.is_null() || size.is_null() {
            return i.fail("fmi2SerializedFMUstateSize", "FMUstate or size is NULL");
        }
        // SAFETY: valid pointers.
        unsafe { *size = (*(state as *const Saved)).0.len() };
        Fmi2Status::Ok
    })
}

/// fmi2SerializeFMUstate.
///
/// # Safety
/// `state` made by this library; `bytes` has room for `size` bytes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SerializeFMUstate(
    c: Fmi2Component,
    state: Fmi2FmuState,
    bytes: *mut Fmi2Byte,
    size: usize,
) -> Fmi2Status {
    with(c, "fmi2SerializeFMUstate", |i| {
        if state.is_null() || bytes.is_null() {
            return i.fail("fmi2SerializeFMUstate", "FMUstate or bytes is NULL");
        }
        // SAFETY: a state this library made.
        let b = unsafe { &(*(state as *const Saved)).0 };
        if size < b.len() {
            return i.fail(
                "fmi2SerializeFMUstate",
                &format!("size {size} is less than the {} bytes needed", b.len()),
            );
        }
        // SAFETY: bytes has room for size >= b.len() bytes.
        unsafe { std::ptr::copy_nonoverlapping(b.as_ptr(), bytes as *mut u8, b.len()) };
        Fmi2Status::Ok
    })
}

/// fmi2DeSerializeFMUstate: the bytes are checked by restoring them into a
/// scratch model, so garbage is refused here and not at fmi2SetFMUstate.
///
/// # Safety
/// `bytes` holds `size` bytes; `state` points to a state pointer.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
    c: Fmi2Component,
    bytes: *const Fmi2Byte,
    size: usize,
    state: *mut Fmi2FmuState,
) -> Fmi2Status {
    with(c, "fmi2DeSerializeFMUstate", |i| {
        if state.is_null() {
            return i.fail("fmi2DeSerializeFMUstate", "FMUstate is NULL");
        }
        // SAFETY: size bytes.
        let Some(b) = (unsafe { slice(bytes as *const u8, size) }) else {
            return i.fail("fmi2DeSerializeFMUstate", "bytes is NULL");
        };
        let check = (i.desc.make)(i.resources.as_deref()).and_then(|mut m| {
            if b.len() < 8 {
                return Err("serialized state too short".into());
            }
            m.restore(&b[8..])
        });
        if let Err(e) = check {
            return i.fail("fmi2DeSerializeFMUstate", &e);
        }
        // SAFETY: a valid pointer to a state pointer.
        let slot = unsafe { &mut *state };
        if !slot.is_null() {
            // SAFETY: a state this library made.
            drop(unsafe { Box::from_raw(*slot as *mut Saved) });
        }
        *slot = Box::into_raw(Box::new(Saved(b.to_vec()))) as Fmi2FmuState;
        Fmi2Status::Ok
    })
}

fn unsupported(c: Fmi2Component, call: &str, what: &str) -> Fmi2Status {
    with(c, call, |i| {
        i.log(
            Fmi2Status::Error,
            2,
            &format!("{call}: {what} not supported"),
        );
        Fmi2Status::Error
    })
}

/// fmi2GetDirectionalDerivative: not supported (fmi2Error, logged).
#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetDirectionalDerivative(
    c: Fmi2Component,
    _unknown: *const Fmi2ValueReference,
    _n_unknown: usize,
    _known: *const Fmi2ValueReference,
    _n_known: usize,
    _dv_known: *const Fmi2Real,
    _dv_unknown: *mut Fmi2Real,
) -> Fmi2Status {
    unsupported(
        c,
        "fmi2GetDirectionalDerivative",
        "directional derivatives are",
    )
}

/// fmi2SetRealInputDerivatives: not supported (fmi2Error, logged).
#[unsafe(no_mangle)]
pub extern "C" fn fmi2SetRealInputDerivatives(
    c: Fmi2Component,
    _vr: *const Fmi2ValueReference,
    _n: usize,
    _order: *const Fmi2Integer,
    _value: *const Fmi2Real,
) -> Fmi2Status {
    unsupported(c, "fmi2SetRealInputDerivatives", "input derivatives are")
}

/// fmi2GetRealOutputDerivatives: not supported (fmi2Error, logged).
#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetRealOutputDerivatives(
    c: Fmi2Component,
    _vr: *const Fmi2ValueReference,
    _n: usize,
    _order: *const Fmi2Integer,
    _value: *mut Fmi2Real,
) -> Fmi2Status {
    unsupported(c, "fmi2GetRealOutputDerivatives", "output derivatives are")
}

/// fmi2DoStep: one step from `t` by `h` (synchronous).
#[unsafe(no_mangle)]
pub extern "C" fn fmi2DoStep(
    c: Fmi2Component,
    t: Fmi2Real,
    h: Fmi2Real,
    _no_set_prior: Fmi2Boolean,
) -> Fmi2Status {
    with(c, "fmi2DoStep", |i| {
        if !(t.is_finite() && h.is_finite() && h > 0.0) {
            return i.fail("fmi2DoStep", &format!("currentCommunicationPoint {t} and communicationStepSize {h} must be finite, the step positive"));
        }
        match i.model.do_step(t, h) {
            Ok(()) => {
                i.time = t + h;
                Fmi2Status::Ok
            }
            Err(e) => i.fail("fmi2DoStep", &e),
        }
    })
}

/// fmi2CancelStep: steps are synchronous, so there is never one to cancel.
#[unsafe(no_mangle)]
pub extern "C" fn fmi2CancelStep(c: Fmi2Component) -> Fmi2Status {
    with(c, "fmi2CancelStep", |_| Fmi2Status::Error)
}

/// fmi2GetStatus: only for asynchronous steps; fmi2Discard.
#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetStatus(
    c: Fmi2Component,
    _s: Fmi2StatusKind,
    _v: *mut Fmi2Status,
) -> Fmi2Status {
    with(c, "fmi2GetStatus", |i| {
        i.log(
            Fmi2Status::Discard,
            0,
            "fmi2GetStatus: steps are synchronous",
        );
        Fmi2Status::Discard
    })
}

/// fmi2GetRealStatus: fmi2LastSuccessfulTime.
///
/// # Safety
/// `value` valid.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetRealStatus(
    c: Fmi2Component,
    s: Fmi2StatusKind,
    value: *mut Fmi2Real,
) -> Fmi2Status {
    with(c, "fmi2GetRealStatus", |i| {
        if value.is_null() {
            return i.fail("fmi2GetRealStatus", "value is NULL");
        }
        if s as i32 == Fmi2StatusKind::LastSuccessfulTime as i32 {
            // SAFETY: valid pointer.
            unsafe { *value = i.time };
            Fmi2Status::Ok
        } else {
            Fmi2Status::Discard
        }
    })
}

/// fmi2GetIntegerStatus: nothing to report; fmi2Discard.
#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetIntegerStatus(
    c: Fmi2Component,
    _s: Fmi2StatusKind,
    _v: *mut Fmi2Integer,
) -> Fmi2Status {
    with(c, "fmi2GetIntegerStatus", |_| Fmi2Status::Discard)
}

/// fmi2GetBooleanStatus: fmi2Terminated is always false.
///
/// # Safety
/// `value` valid.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetBooleanStatus(
    c: Fmi2Component,
    s: Fmi2StatusKind,
    value: *mut Fmi2Boolean,
) -> Fmi2Status {
    with(c, "fmi2GetBooleanStatus", |i| {
        if value.is_null() {
            return i.fail("fmi2GetBooleanStatus", "value is NULL");
        }
        if s as i32 == Fmi2StatusKind::Terminated as i32 {
            // SAFETY: valid pointer.
            unsafe { *value = 0 };
            Fmi2Status::Ok
        } else {
            Fmi2Status::Discard
        }
    })
}

/// fmi2GetStringStatus: nothing to report; fmi2Discard.
#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetStringStatus(
    c: Fmi2Component,
    _s: Fmi2StatusKind,
    _v: *mut Fmi2String,
) -> Fmi2Status {
    with(c, "fmi2GetStringStatus", |_| Fmi2Status::Discard)
}
