//! The C types of the FMI 2.0 API (fmi2TypesPlatform.h, fmi2FunctionTypes.h).

use std::ffi::{c_char, c_int, c_uint, c_void};

/// fmi2Component: the instance handle the importer passes back.
pub type Fmi2Component = *mut c_void;
/// fmi2ComponentEnvironment: the importer's pointer, passed to its logger.
pub type Fmi2ComponentEnvironment = *mut c_void;
/// fmi2FMUstate: an opaque saved state.
pub type Fmi2FmuState = *mut c_void;
/// fmi2ValueReference.
pub type Fmi2ValueReference = c_uint;
/// fmi2Real.
pub type Fmi2Real = f64;
/// fmi2Integer.
pub type Fmi2Integer = c_int;
/// fmi2Boolean (fmi2True = 1, fmi2False = 0).
pub type Fmi2Boolean = c_int;
/// fmi2String.
pub type Fmi2String = *const c_char;
/// fmi2Byte.
pub type Fmi2Byte = c_char;

/// fmi2Status.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Fmi2Status {
    /// All well.
    Ok = 0,
    /// Something to know, the result is usable.
    Warning = 1,
    /// The call was refused; the instance may continue.
    Discard = 2,
    /// The call failed; the instance is in the error state (reset or free it).
    Error = 3,
    /// The instance is unusable.
    Fatal = 4,
    /// (asynchronous steps; never returned here)
    Pending = 5,
}

/// fmi2Type.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Fmi2Type {
    /// Model Exchange.
    ModelExchange = 0,
    /// Co-Simulation.
    CoSimulation = 1,
}

/// fmi2StatusKind.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Fmi2StatusKind {
    /// fmi2DoStepStatus.
    DoStepStatus = 0,
    /// fmi2PendingStatus.
    PendingStatus = 1,
    /// fmi2LastSuccessfulTime.
    LastSuccessfulTime = 2,
    /// fmi2Terminated.
    Terminated = 3,
}

/// The importer's variadic logger: (env, instanceName, status, category, message, ...).
/// Messages are passed fully formatted, with `%` written as `%%`.
pub type Fmi2CallbackLogger = Option<
    unsafe extern "C" fn(
        Fmi2ComponentEnvironment,
        Fmi2String,
        Fmi2Status,
        Fmi2String,
        Fmi2String,
        ...
    ),
>;

/// fmi2CallbackFunctions.
#[repr(C)]
pub struct Fmi2CallbackFunctions {
    /// The logger (may be null).
    pub logger: Fmi2CallbackLogger,
    /// calloc-like allocator (unused: canNotUseMemoryManagementFunctions).
    pub allocate_memory: Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>,
    /// free-like deallocator (unused).
    pub free_memory: Option<unsafe extern "C" fn(*mut c_void)>,
    /// For asynchronous steps (unused).
    pub step_finished: Option<unsafe extern "C" fn(Fmi2ComponentEnvironment, Fmi2Status)>,
    /// Passed back to the logger.
    pub component_environment: Fmi2ComponentEnvironment,
}
