//! The FMI 2.0 Co-Simulation C API: all 34 functions. Each checks its
//! pointers and the call order, never lets a panic unwind into the importer
//! (`catch_unwind`; a panic is reported as fmi2Fatal), and delegates to the
//! instance and its model.

use crate::instance::{Instance, st};
use crate::saved::{pack, split, unpack};
use crate::states::Kind;
use crate::types::*;
use crate::vars::Value;
use std::collections::BTreeSet;
use std::ffi::{CStr, CString, c_char, c_int, c_void};
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::PathBuf;
use std::sync::Mutex;

/// The instances this library made and has not freed. A component is
/// followed only once found here, so NULL, a freed instance or a foreign
/// pointer is refused with fmi2Error rather than dereferenced.
static INSTANCES: Mutex<BTreeSet<usize>> = Mutex::new(BTreeSet::new());

fn instances() -> std::sync::MutexGuard<'static, BTreeSet<usize>> {
    INSTANCES.lock().unwrap_or_else(|e| e.into_inner())
}

/// Run `f` on the instance behind `c`, turning a panic into fmi2Fatal.
///
/// # Safety
/// `c` is any pointer; if it is an instance of this library, no other
/// thread uses that instance during the call (FMI 2.0 section 2.1.5: calls
/// on one instance are not concurrent). Anything not made by
/// fmi2Instantiate, or already freed, is refused without being read.
unsafe fn with(
    c: Fmi2Component,
    call: &str,
    f: impl FnOnce(&mut Instance) -> Fmi2Status,
) -> Fmi2Status {
    if c.is_null() || !instances().contains(&(c as usize)) {
        return Fmi2Status::Error;
    }
    // SAFETY: a live instance of this library (the registry says so), used
    // by this thread alone (the contract above).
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
        if fmu_type != FMI2_CO_SIMULATION {
            say(&format!(
                "fmi2Instantiate: fmuType {fmu_type}: only Co-Simulation is supported (fmi2CoSimulation = {FMI2_CO_SIMULATION})"
            ));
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
        let c = Box::into_raw(Box::new(inst)) as Fmi2Component;
        instances().insert(c as usize);
        c
    });
    r.unwrap_or(std::ptr::null_mut())
}

/// fmi2FreeInstance: the instance and every state it made. NULL, a freed
/// instance (a double free) or a foreign pointer is ignored.
///
/// # Safety
/// `c` as for every call ([`with`]).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2FreeInstance(c: Fmi2Component) {
    if c.is_null() || !instances().remove(&(c as usize)) {
        return;
    }
    let _ = catch_unwind(|| {
        // SAFETY: the instance fmi2Instantiate boxed, just taken out of the
        // registry, so this is its only free.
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
    let f = |i: &mut Instance| {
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
    };
    // SAFETY: the caller's contract (see `with`).
    unsafe { with(c, "fmi2SetDebugLogging", f) }
}

/// fmi2SetupExperiment: records the start time (tolerance and stop time unused).
///
/// # Safety
/// `c` as for every call ([`with`]).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetupExperiment(
    c: Fmi2Component,
    _tolerance_defined: Fmi2Boolean,
    _tolerance: Fmi2Real,
    start_time: Fmi2Real,
    _stop_time_defined: Fmi2Boolean,
    _stop_time: Fmi2Real,
) -> Fmi2Status {
    let f = |i: &mut Instance| {
        if !start_time.is_finite() {
            return i.fail(
                "fmi2SetupExperiment",
                &format!("startTime {start_time} is not finite"),
            );
        }
        i.time = start_time;
        Fmi2Status::Ok
    };
    // SAFETY: the caller's contract (see `with`).
    unsafe { with(c, "fmi2SetupExperiment", f) }
}

/// fmi2EnterInitializationMode.
///
/// # Safety
/// `c` as for every call ([`with`]).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2EnterInitializationMode(c: Fmi2Component) -> Fmi2Status {
    let f = |i: &mut Instance| {
        i.state = st::INIT;
        Fmi2Status::Ok
    };
    // SAFETY: the caller's contract (see `with`).
    unsafe { with(c, "fmi2EnterInitializationMode", f) }
}

/// fmi2ExitInitializationMode: the model builds itself from its parameters.
///
/// # Safety
/// `c` as for every call ([`with`]).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2ExitInitializationMode(c: Fmi2Component) -> Fmi2Status {
    let f = |i: &mut Instance| match i.model.initialize() {
        Ok(()) => {
            i.state = st::STEP_COMPLETE;
            i.event("fmi2ExitInitializationMode: ready");
            Fmi2Status::Ok
        }
        Err(e) => i.fail("fmi2ExitInitializationMode", &e),
    };
    // SAFETY: the caller's contract (see `with`).
    unsafe { with(c, "fmi2ExitInitializationMode", f) }
}

/// fmi2Terminate.
///
/// # Safety
/// `c` as for every call ([`with`]).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Terminate(c: Fmi2Component) -> Fmi2Status {
    let f = |i: &mut Instance| {
        i.state = st::TERMINATED;
        Fmi2Status::Ok
    };
    // SAFETY: the caller's contract (see `with`).
    unsafe { with(c, "fmi2Terminate", f) }
}

/// fmi2Reset: a fresh model with start values, back in the instantiated state
/// (also the way out of the error state).
///
/// # Safety
/// `c` as for every call ([`with`]).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Reset(c: Fmi2Component) -> Fmi2Status {
    let f = |i: &mut Instance| match (i.desc.make)(i.resources.as_deref()) {
        Ok(m) => {
            i.model = m;
            i.state = st::INSTANTIATED;
            i.time = 0.0;
            Fmi2Status::Ok
        }
        Err(e) => i.fail("fmi2Reset", &e),
    };
    // SAFETY: the caller's contract (see `with`).
    unsafe { with(c, "fmi2Reset", f) }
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
            let f = |i: &mut Instance| {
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
            };
            // SAFETY: the caller's contract (see `with`).
            unsafe { with(c, $call, f) }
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
    let f = |i: &mut Instance| {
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
    };
    // SAFETY: the caller's contract (see `with`).
    unsafe { with(c, "fmi2GetString", f) }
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
            let f = |i: &mut Instance| {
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
            };
            // SAFETY: the caller's contract (see `with`).
            unsafe { with(c, $call, f) }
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

/// An `fmi2FMUstate*` argument, resolved without following anything this
/// instance did not make.
enum ByAddress {
    /// NULL.
    Null,
    /// A live state passed where its address belongs (fmusim 0.0.39's slip).
    Itself(Fmi2FmuState),
    /// A freed state passed where its address belongs.
    FreedItself,
    /// The importer's slot, what it holds, and what that is.
    Slot(*mut Fmi2FmuState, Fmi2FmuState, Kind),
}

/// Resolve `state`, an `fmi2FMUstate*`: the state itself is recognised
/// before the pointer is read as the address of one.
///
/// # Safety
/// `state` is NULL, a state of `i`, or points to a readable and writable
/// `fmi2FMUstate` (the standard's contract).
unsafe fn by_address(i: &Instance, state: *mut Fmi2FmuState) -> ByAddress {
    match i.states.kind(state as *const c_void) {
        Kind::Null => ByAddress::Null,
        Kind::Live => ByAddress::Itself(state as Fmi2FmuState),
        Kind::Freed => ByAddress::FreedItself,
        Kind::Unknown => {
            // SAFETY: not one of this instance's states, so by the contract
            // the importer's slot (read unaligned: nothing is assumed of it).
            let held = unsafe { state.read_unaligned() };
            ByAddress::Slot(state, held, i.states.kind(held))
        }
    }
}

/// Refuse `state` unless it is a live state of this instance.
fn live(i: &Instance, call: &str, state: Fmi2FmuState) -> Result<(), Fmi2Status> {
    match i.states.kind(state) {
        Kind::Live => Ok(()),
        Kind::Null => Err(i.refuse(call, "FMUstate is NULL")),
        Kind::Freed => Err(i.refuse(call, "FMUstate was freed (fmi2FreeFMUstate)")),
        Kind::Unknown => Err(i.refuse(call, "FMUstate is not a state of this instance")),
    }
}

/// Put new state bytes where `state` (an `fmi2FMUstate*`) says: a new state
/// into an empty slot, over the state a slot holds, or over the state
/// itself when that was passed (with a warning).
///
/// # Safety
/// As [`by_address`].
unsafe fn store(i: &mut Instance, call: &str, state: *mut Fmi2FmuState, b: Vec<u8>) -> Fmi2Status {
    // SAFETY: the caller's contract.
    match unsafe { by_address(i, state) } {
        ByAddress::Null => i.refuse(call, "FMUstate is NULL"),
        ByAddress::Itself(s) => {
            i.states.replace(s, b);
            i.warn(
                call,
                "given an FMUstate where its address belongs (an fmi2FMUstate*); that state was overwritten",
            )
        }
        ByAddress::FreedItself => i.refuse(
            call,
            "given a freed FMUstate where its address belongs (an fmi2FMUstate*)",
        ),
        ByAddress::Slot(_, s, Kind::Live) => {
            i.states.replace(s, b);
            Fmi2Status::Ok
        }
        ByAddress::Slot(slot, _, k @ (Kind::Null | Kind::Freed)) => {
            let s = i.states.make(b);
            // SAFETY: the importer's slot (by_address's contract).
            unsafe { slot.write_unaligned(s) };
            if k == Kind::Freed {
                i.warn(call, "*FMUstate was a freed state; a new one was made")
            } else {
                Fmi2Status::Ok
            }
        }
        ByAddress::Slot(_, _, Kind::Unknown) => i.refuse(
            call,
            "*FMUstate is neither NULL nor a state of this instance",
        ),
    }
}

/// fmi2GetFMUstate: a copy of everything the instance would need to continue.
///
/// # Safety
/// `c` as for every call ([`with`]); `state` is NULL, a state of `c`, or
/// points to an `fmi2FMUstate` that is NULL or any pointer (only one this
/// instance made is overwritten; others are refused).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetFMUstate(c: Fmi2Component, state: *mut Fmi2FmuState) -> Fmi2Status {
    const CALL: &str = "fmi2GetFMUstate";
    let f = |i: &mut Instance| match pack(i) {
        // SAFETY: the caller's contract on `state`.
        Ok(b) => unsafe { store(i, CALL, state, b) },
        Err(e) => i.fail(CALL, &e),
    };
    // SAFETY: the caller's contract.
    unsafe { with(c, CALL, f) }
}

/// fmi2SetFMUstate: a state of this instance, not freed; anything else is
/// refused (fmi2Error, the instance unchanged).
///
/// # Safety
/// `c` as for every call ([`with`]); `state` may be any pointer (it is only
/// followed once found among this instance's states).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetFMUstate(c: Fmi2Component, state: Fmi2FmuState) -> Fmi2Status {
    const CALL: &str = "fmi2SetFMUstate";
    let f = |i: &mut Instance| {
        if let Err(s) = live(i, CALL, state) {
            return s;
        }
        let bytes = i.states.bytes(state).unwrap_or_default().to_vec();
        match unpack(i, &bytes) {
            Ok(()) => Fmi2Status::Ok,
            Err(e) => i.fail(CALL, &e),
        }
    };
    // SAFETY: the caller's contract.
    unsafe { with(c, CALL, f) }
}

/// fmi2FreeFMUstate: frees `*state` and sets it to NULL. Given the state
/// itself instead of its address, frees it once with a warning; a double
/// free or a foreign state is refused.
///
/// # Safety
/// `c` as for every call ([`with`]); `state` is NULL, a state of `c`, or
/// points to a readable and writable `fmi2FMUstate`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2FreeFMUstate(
    c: Fmi2Component,
    state: *mut Fmi2FmuState,
) -> Fmi2Status {
    const CALL: &str = "fmi2FreeFMUstate";
    // SAFETY: the caller's contract on `state`.
    let f = |i: &mut Instance| match unsafe { by_address(i, state) } {
        ByAddress::Null | ByAddress::Slot(_, _, Kind::Null) => Fmi2Status::Ok,
        ByAddress::Itself(s) => {
            i.states.free(s);
            i.forgive(
                CALL,
                "given the FMUstate itself where its address belongs (an fmi2FMUstate*); it was freed",
            )
        }
        ByAddress::Slot(slot, s, Kind::Live) => {
            i.states.free(s);
            // SAFETY: the importer's slot.
            unsafe { slot.write_unaligned(std::ptr::null_mut()) };
            Fmi2Status::Ok
        }
        ByAddress::FreedItself | ByAddress::Slot(_, _, Kind::Freed) => {
            i.refuse(CALL, "this FMUstate was already freed (a double free)")
        }
        ByAddress::Slot(_, _, Kind::Unknown) => {
            i.refuse(CALL, "*FMUstate is not a state of this instance")
        }
    };
    // SAFETY: the caller's contract.
    unsafe { with(c, CALL, f) }
}

/// fmi2SerializedFMUstateSize.
///
/// # Safety
/// `c` as for every call ([`with`]); `state` any pointer (checked as in
/// fmi2SetFMUstate); `size` NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
    c: Fmi2Component,
    state: Fmi2FmuState,
    size: *mut usize,
) -> Fmi2Status {
    const CALL: &str = "fmi2SerializedFMUstateSize";
    let f = |i: &mut Instance| {
        if let Err(s) = live(i, CALL, state) {
            return s;
        }
        if size.is_null() {
            return i.refuse(CALL, "size is NULL");
        }
        // SAFETY: a non-null size is writable (the caller's contract).
        unsafe { size.write_unaligned(i.states.bytes(state).map_or(0, <[u8]>::len)) };
        Fmi2Status::Ok
    };
    // SAFETY: the caller's contract.
    unsafe { with(c, CALL, f) }
}

/// fmi2SerializeFMUstate.
///
/// # Safety
/// `c` as for every call ([`with`]); `state` any pointer (checked as in
/// fmi2SetFMUstate); `bytes` NULL or has room for `size` bytes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SerializeFMUstate(
    c: Fmi2Component,
    state: Fmi2FmuState,
    bytes: *mut Fmi2Byte,
    size: usize,
) -> Fmi2Status {
    const CALL: &str = "fmi2SerializeFMUstate";
    let f = |i: &mut Instance| {
        if let Err(s) = live(i, CALL, state) {
            return s;
        }
        if bytes.is_null() {
            return i.refuse(CALL, "serializedState is NULL");
        }
        let b = i.states.bytes(state).unwrap_or_default();
        if size < b.len() {
            return i.refuse(
                CALL,
                &format!("size {size} is less than the {} bytes needed", b.len()),
            );
        }
        // SAFETY: bytes has room for size >= b.len() bytes.
        unsafe { std::ptr::copy_nonoverlapping(b.as_ptr(), bytes as *mut u8, b.len()) };
        Fmi2Status::Ok
    };
    // SAFETY: the caller's contract.
    unsafe { with(c, CALL, f) }
}

/// fmi2DeSerializeFMUstate: the bytes are checked by restoring them into a
/// scratch model, so garbage is refused here and not at fmi2SetFMUstate;
/// where the state goes is as in fmi2GetFMUstate.
///
/// # Safety
/// `c` as for every call ([`with`]); `bytes` NULL or holds `size` bytes;
/// `state` as in fmi2GetFMUstate.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
    c: Fmi2Component,
    bytes: *const Fmi2Byte,
    size: usize,
    state: *mut Fmi2FmuState,
) -> Fmi2Status {
    const CALL: &str = "fmi2DeSerializeFMUstate";
    let f = |i: &mut Instance| {
        // SAFETY: size bytes (the caller's contract).
        let Some(b) = (unsafe { slice(bytes as *const u8, size) }) else {
            return i.refuse(CALL, "serializedState is NULL");
        };
        let check = split(b).and_then(|p| {
            (i.desc.make)(i.resources.as_deref()).and_then(|mut m| m.restore(p.model))
        });
        if let Err(e) = check {
            return i.refuse(CALL, &format!("not a state of this model: {e}"));
        }
        // SAFETY: the caller's contract on `state`.
        unsafe { store(i, CALL, state, b.to_vec()) }
    };
    // SAFETY: the caller's contract.
    unsafe { with(c, CALL, f) }
}

/// # Safety
/// As [`with`].
unsafe fn unsupported(c: Fmi2Component, call: &str, what: &str) -> Fmi2Status {
    let f = |i: &mut Instance| {
        i.log(
            Fmi2Status::Error,
            2,
            &format!("{call}: {what} not supported"),
        );
        Fmi2Status::Error
    };
    // SAFETY: the caller's contract (see `with`).
    unsafe { with(c, call, f) }
}

/// fmi2GetDirectionalDerivative: not supported (fmi2Error, logged).
///
/// # Safety
/// `c` as for every call ([`with`]).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
    c: Fmi2Component,
    _unknown: *const Fmi2ValueReference,
    _n_unknown: usize,
    _known: *const Fmi2ValueReference,
    _n_known: usize,
    _dv_known: *const Fmi2Real,
    _dv_unknown: *mut Fmi2Real,
) -> Fmi2Status {
    // SAFETY: the caller's contract (see `with`).
    unsafe {
        unsupported(
            c,
            "fmi2GetDirectionalDerivative",
            "directional derivatives are",
        )
    }
}

/// fmi2SetRealInputDerivatives: not supported (fmi2Error, logged).
///
/// # Safety
/// `c` as for every call ([`with`]).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
    c: Fmi2Component,
    _vr: *const Fmi2ValueReference,
    _n: usize,
    _order: *const Fmi2Integer,
    _value: *const Fmi2Real,
) -> Fmi2Status {
    // SAFETY: the caller's contract (see `with`).
    unsafe { unsupported(c, "fmi2SetRealInputDerivatives", "input derivatives are") }
}

/// fmi2GetRealOutputDerivatives: not supported (fmi2Error, logged).
///
/// # Safety
/// `c` as for every call ([`with`]).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
    c: Fmi2Component,
    _vr: *const Fmi2ValueReference,
    _n: usize,
    _order: *const Fmi2Integer,
    _value: *mut Fmi2Real,
) -> Fmi2Status {
    // SAFETY: the caller's contract (see `with`).
    unsafe { unsupported(c, "fmi2GetRealOutputDerivatives", "output derivatives are") }
}

/// fmi2DoStep: one step from `t` by `h` (synchronous).
///
/// # Safety
/// `c` as for every call ([`with`]).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2DoStep(
    c: Fmi2Component,
    t: Fmi2Real,
    h: Fmi2Real,
    _no_set_prior: Fmi2Boolean,
) -> Fmi2Status {
    let f = |i: &mut Instance| {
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
    };
    // SAFETY: the caller's contract (see `with`).
    unsafe { with(c, "fmi2DoStep", f) }
}

/// fmi2CancelStep: steps are synchronous, so there is never one to cancel.
///
/// # Safety
/// `c` as for every call ([`with`]).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2CancelStep(c: Fmi2Component) -> Fmi2Status {
    // SAFETY: the caller's contract (see `with`).
    unsafe { with(c, "fmi2CancelStep", |_| Fmi2Status::Error) }
}

/// Refuse an `fmi2StatusKind` outside the standard's four.
fn status_kind(i: &Instance, call: &str, s: Fmi2StatusKind) -> Result<(), Fmi2Status> {
    if (FMI2_DO_STEP_STATUS..=FMI2_TERMINATED).contains(&s) {
        Ok(())
    } else {
        Err(i.refuse(
            call,
            &format!("fmi2StatusKind {s} is none of fmi2DoStepStatus (0) to fmi2Terminated (3)"),
        ))
    }
}

/// fmi2GetStatus: only for asynchronous steps; fmi2Discard.
///
/// # Safety
/// `c` as for every call ([`with`]); `value` is never written.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetStatus(
    c: Fmi2Component,
    s: Fmi2StatusKind,
    _v: *mut Fmi2Status,
) -> Fmi2Status {
    const CALL: &str = "fmi2GetStatus";
    let f = |i: &mut Instance| {
        if let Err(e) = status_kind(i, CALL, s) {
            return e;
        }
        i.log(
            Fmi2Status::Discard,
            0,
            "fmi2GetStatus: steps are synchronous",
        );
        Fmi2Status::Discard
    };
    // SAFETY: the caller's contract.
    unsafe { with(c, CALL, f) }
}

/// fmi2GetRealStatus: fmi2LastSuccessfulTime.
///
/// # Safety
/// `c` as for every call ([`with`]); `value` NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetRealStatus(
    c: Fmi2Component,
    s: Fmi2StatusKind,
    value: *mut Fmi2Real,
) -> Fmi2Status {
    const CALL: &str = "fmi2GetRealStatus";
    let f = |i: &mut Instance| {
        if let Err(e) = status_kind(i, CALL, s) {
            return e;
        }
        if value.is_null() {
            return i.refuse(CALL, "value is NULL");
        }
        if s == FMI2_LAST_SUCCESSFUL_TIME {
            // SAFETY: non-null, so writable (the caller's contract).
            unsafe { value.write_unaligned(i.time) };
            Fmi2Status::Ok
        } else {
            Fmi2Status::Discard
        }
    };
    // SAFETY: the caller's contract.
    unsafe { with(c, CALL, f) }
}

/// fmi2GetIntegerStatus: nothing to report; fmi2Discard.
///
/// # Safety
/// `c` as for every call ([`with`]); `value` is never written.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetIntegerStatus(
    c: Fmi2Component,
    s: Fmi2StatusKind,
    _v: *mut Fmi2Integer,
) -> Fmi2Status {
    const CALL: &str = "fmi2GetIntegerStatus";
    let f = |i: &mut Instance| status_kind(i, CALL, s).err().unwrap_or(Fmi2Status::Discard);
    // SAFETY: the caller's contract.
    unsafe { with(c, CALL, f) }
}

/// fmi2GetBooleanStatus: fmi2Terminated is always false.
///
/// # Safety
/// `c` as for every call ([`with`]); `value` NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetBooleanStatus(
    c: Fmi2Component,
    s: Fmi2StatusKind,
    value: *mut Fmi2Boolean,
) -> Fmi2Status {
    const CALL: &str = "fmi2GetBooleanStatus";
    let f = |i: &mut Instance| {
        if let Err(e) = status_kind(i, CALL, s) {
            return e;
        }
        if value.is_null() {
            return i.refuse(CALL, "value is NULL");
        }
        if s == FMI2_TERMINATED {
            // SAFETY: non-null, so writable (the caller's contract).
            unsafe { value.write_unaligned(0) };
            Fmi2Status::Ok
        } else {
            Fmi2Status::Discard
        }
    };
    // SAFETY: the caller's contract.
    unsafe { with(c, CALL, f) }
}

/// fmi2GetStringStatus: nothing to report; fmi2Discard.
///
/// # Safety
/// `c` as for every call ([`with`]); `value` is never written.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetStringStatus(
    c: Fmi2Component,
    s: Fmi2StatusKind,
    _v: *mut Fmi2String,
) -> Fmi2Status {
    const CALL: &str = "fmi2GetStringStatus";
    let f = |i: &mut Instance| status_kind(i, CALL, s).err().unwrap_or(Fmi2Status::Discard);
    // SAFETY: the caller's contract.
    unsafe { with(c, CALL, f) }
}
