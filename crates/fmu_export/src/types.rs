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

/// fmi2Type, read as the C `int` it is: a Rust enum given an out-of-range
/// value by an importer would be undefined behaviour before any check ran.
pub type Fmi2Type = c_int;
/// fmi2ModelExchange.
pub const FMI2_MODEL_EXCHANGE: Fmi2Type = 0;
/// fmi2CoSimulation.
pub const FMI2_CO_SIMULATION: Fmi2Type = 1;

/// fmi2StatusKind, read as a C `int` for the same reason.
pub type Fmi2StatusKind = c_int;
/// fmi2DoStepStatus.
pub const FMI2_DO_STEP_STATUS: Fmi2StatusKind = 0;
/// fmi2PendingStatus.
pub const FMI2_PENDING_STATUS: Fmi2StatusKind = 1;
/// fmi2LastSuccessfulTime.
pub const FMI2_LAST_SUCCESSFUL_TIME: Fmi2StatusKind = 2;
/// fmi2Terminated.
pub const FMI2_TERMINATED: Fmi2StatusKind = 3;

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
