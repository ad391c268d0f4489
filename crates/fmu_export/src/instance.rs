//! The standard's state machine (FMI 2.0, section 4.2.4) as data, the logger
//! with its categories, and the checks every entry point makes before it
//! calls the model.

use crate::model::{Description, Model};
use crate::states::States;
use crate::types::{Fmi2CallbackLogger, Fmi2ComponentEnvironment, Fmi2Status};
use crate::vars::{Causality, Value, Variability};
use std::ffi::CString;
use std::path::PathBuf;

/// The instance's state. One bit each, so that a call's allowed states are a mask.
pub mod st {
    /// Instantiated, before fmi2EnterInitializationMode.
    pub const INSTANTIATED: u32 = 1 << 1;
    /// Between fmi2EnterInitializationMode and fmi2ExitInitializationMode.
    pub const INIT: u32 = 1 << 2;
    /// Ready for fmi2DoStep.
    pub const STEP_COMPLETE: u32 = 1 << 3;
    /// (asynchronous steps; never entered)
    pub const STEP_IN_PROGRESS: u32 = 1 << 4;
    /// A step failed.
    pub const STEP_FAILED: u32 = 1 << 5;
    /// A step was cancelled.
    pub const STEP_CANCELED: u32 = 1 << 6;
    /// After fmi2Terminate.
    pub const TERMINATED: u32 = 1 << 7;
    /// After fmi2Error: only gets, fmi2Reset and fmi2FreeInstance.
    pub const ERROR: u32 = 1 << 8;
    /// After fmi2Fatal: only fmi2FreeInstance.
    pub const FATAL: u32 = 1 << 9;
    /// Every state but fatal.
    pub const ANY: u32 = INSTANTIATED
        | INIT
        | STEP_COMPLETE
        | STEP_IN_PROGRESS
        | STEP_FAILED
        | STEP_CANCELED
        | TERMINATED
        | ERROR;
}

/// Which states allow each call (Reference-FMUs' masks for Co-Simulation).
pub fn allowed(call: &str) -> u32 {
    use st::*;
    let free =
        INSTANTIATED | INIT | STEP_COMPLETE | STEP_FAILED | STEP_CANCELED | TERMINATED | ERROR;
    let get = INIT | STEP_COMPLETE | STEP_FAILED | STEP_CANCELED | TERMINATED | ERROR;
    match call {
        "fmi2SetDebugLogging" => ANY,
        "fmi2FreeInstance"
        | "fmi2Reset"
        | "fmi2GetFMUstate"
        | "fmi2SetFMUstate"
        | "fmi2FreeFMUstate"
        | "fmi2SerializedFMUstateSize"
        | "fmi2SerializeFMUstate"
        | "fmi2DeSerializeFMUstate" => free,
        "fmi2SetupExperiment" | "fmi2EnterInitializationMode" => INSTANTIATED,
        "fmi2ExitInitializationMode" => INIT,
        "fmi2Terminate" => STEP_COMPLETE | STEP_FAILED,
        "fmi2GetReal"
        | "fmi2GetInteger"
        | "fmi2GetBoolean"
        | "fmi2GetString"
        | "fmi2GetDirectionalDerivative" => get,
        "fmi2SetReal"
        | "fmi2SetInteger"
        | "fmi2SetBoolean"
        | "fmi2SetString"
        | "fmi2SetRealInputDerivatives" => INSTANTIATED | INIT | STEP_COMPLETE,
        "fmi2GetRealOutputDerivatives" => {
            STEP_COMPLETE | STEP_FAILED | STEP_CANCELED | TERMINATED | ERROR
        }
        "fmi2DoStep" => STEP_COMPLETE,
        "fmi2CancelStep" => STEP_IN_PROGRESS,
        "fmi2GetStatus"
        | "fmi2GetRealStatus"
        | "fmi2GetIntegerStatus"
        | "fmi2GetBooleanStatus"
        | "fmi2GetStringStatus" => STEP_COMPLETE | STEP_IN_PROGRESS | STEP_FAILED | TERMINATED,
        _ => 0,
    }
}

/// The log categories of modelDescription.xml and fmi2SetDebugLogging.
pub const CATEGORIES: [(&str, &str); 4] = [
    ("logEvents", "calls into the FMU and what they did"),
    ("logStatusWarning", "calls that returned fmi2Warning"),
    (
        "logStatusError",
        "calls that returned fmi2Error or fmi2Fatal",
    ),
    ("logAll", "everything"),
];

/// One FMU instance.
pub struct Instance {
    /// The importer's instance name (for the logger).
    pub name: CString,
    /// The FMU it is an instance of.
    pub desc: &'static Description,
    /// The model.
    pub model: Box<dyn Model>,
    /// One of `st::*`.
    pub state: u32,
    /// Current communication point.
    pub time: f64,
    /// The resources directory, if the importer gave one.
    pub resources: Option<PathBuf>,
    /// Strings handed out by the last fmi2GetString, kept alive until the next.
    pub strings: Vec<CString>,
    /// The FMU states this instance made.
    pub states: States,
    logger: Fmi2CallbackLogger,
    env: Fmi2ComponentEnvironment,
    logging_on: bool,
    enabled: [bool; 4],
}

impl Instance {
    /// A new instance in the instantiated state.
    pub fn new(
        name: CString,
        desc: &'static Description,
        model: Box<dyn Model>,
        resources: Option<PathBuf>,
        logger: Fmi2CallbackLogger,
        env: Fmi2ComponentEnvironment,
        logging_on: bool,
    ) -> Self {
        Self {
            name,
            desc,
            model,
            state: st::INSTANTIATED,
            time: 0.0,
            resources,
            strings: Vec::new(),
            states: States::default(),
            logger,
            env,
            logging_on,
            enabled: [true; 4],
        }
    }

    /// Log `msg` through the importer's logger. Errors always go out (when
    /// there is a logger); other messages when logging is on and their
    /// category is enabled.
    pub fn log(&self, status: Fmi2Status, category: usize, msg: &str) {
        let Some(logger) = self.logger else { return };
        let is_error = status >= Fmi2Status::Error;
        let wanted = self.logging_on && (self.enabled[category] || self.enabled[3]);
        if !is_error && !wanted {
            return;
        }
        // The logger formats with printf: no '%' may reach it unescaped, and
        // a NUL would cut the message.
        let text = msg.replace('%', "%%").replace('\0', " ");
        let (Ok(cat), Ok(text)) = (CString::new(CATEGORIES[category].0), CString::new(text)) else {
            return;
        };
        // SAFETY: the importer's logger, called with NUL-terminated strings
        // that live for the call and no variadic arguments.
        unsafe {
            logger(
                self.env,
                self.name.as_ptr(),
                status,
                cat.as_ptr(),
                text.as_ptr(),
            )
        };
    }

    /// A call was refused: log it, enter the error state, return fmi2Error.
    pub fn fail(&mut self, call: &str, msg: &str) -> Fmi2Status {
        self.log(Fmi2Status::Error, 2, &format!("{call}: {msg}"));
        self.state = st::ERROR;
        Fmi2Status::Error
    }

    /// A call's argument was refused and nothing was changed: log it and
    /// return fmi2Error, leaving the instance in its state (so that an
    /// importer's slip with a state pointer or a status kind costs it
    /// nothing it had).
    pub fn refuse(&self, call: &str, msg: &str) -> Fmi2Status {
        self.log(Fmi2Status::Error, 2, &format!("{call}: {msg}"));
        Fmi2Status::Error
    }

    /// A call did what was asked but something was off: log a warning and
    /// return fmi2Warning.
    pub fn warn(&self, call: &str, msg: &str) -> Fmi2Status {
        self.log(Fmi2Status::Warning, 1, &format!("{call}: {msg}"));
        Fmi2Status::Warning
    }

    /// A call did what its caller meant despite a slip: log the slip as a
    /// warning and return fmi2OK (an importer that stops at any warning, as
    /// fmusim does, goes on).
    pub fn forgive(&self, call: &str, msg: &str) -> Fmi2Status {
        self.log(Fmi2Status::Warning, 1, &format!("{call}: {msg}"));
        Fmi2Status::Ok
    }

    /// Log a call at the events category.
    pub fn event(&self, msg: &str) {
        self.log(Fmi2Status::Ok, 0, msg);
    }

    /// Refuse the call unless the current state allows it.
    pub fn check(&mut self, call: &str) -> Result<(), Fmi2Status> {
        if self.state & allowed(call) != 0 {
            Ok(())
        } else {
            let s = state_name(self.state);
            Err(self.fail(call, &format!("not allowed in state {s}")))
        }
    }

    /// fmi2SetDebugLogging.
    pub fn set_logging(&mut self, on: bool, categories: &[String]) -> Result<(), String> {
        self.logging_on = on;
        if categories.is_empty() {
            self.enabled = [true; 4];
            return Ok(());
        }
        let mut enabled = [false; 4];
        for c in categories {
            let i = CATEGORIES
                .iter()
                .position(|(n, _)| n == c)
                .ok_or_else(|| format!("unknown log category {c:?}"))?;
            enabled[i] = true;
        }
        self.enabled = enabled;
        Ok(())
    }

    /// Check that `vr` names a variable of type `ty` that may be read now.
    pub fn readable(&self, vr: u32, ty: &str) -> Result<usize, String> {
        let v = self
            .desc
            .vars
            .get(vr as usize)
            .ok_or_else(|| format!("unknown value reference {vr}"))?;
        if v.start.type_name() != ty {
            return Err(format!(
                "{} (value reference {vr}) is a {}, not a {ty}",
                v.name,
                v.start.type_name()
            ));
        }
        Ok(vr as usize)
    }

    /// Check that `value` may be written to `vr` now (type, causality,
    /// variability, range) and write it.
    pub fn write(&mut self, vr: u32, value: Value) -> Result<(), String> {
        let i = self.readable(vr, value.type_name())?;
        let v = &self.desc.vars[i];
        let running = self.state & (st::INSTANTIATED | st::INIT) == 0;
        let ok = match v.causality {
            Causality::Input => true,
            Causality::Parameter => !running || v.variability == Variability::Tunable,
            Causality::Output => false,
        };
        if !ok {
            return Err(format!(
                "{} cannot be set {}",
                v.name,
                if v.causality == Causality::Output {
                    "(an output)".to_string()
                } else {
                    "after initialisation (a fixed parameter)".to_string()
                }
            ));
        }
        v.admits(&value)?;
        self.model.set(i, value)
    }
}

/// A state's name for messages.
pub fn state_name(s: u32) -> &'static str {
    match s {
        st::INSTANTIATED => "instantiated",
        st::INIT => "initialization mode",
        st::STEP_COMPLETE => "step complete",
        st::STEP_IN_PROGRESS => "step in progress",
        st::STEP_FAILED => "step failed",
        st::STEP_CANCELED => "step canceled",
        st::TERMINATED => "terminated",
        st::ERROR => "error",
        st::FATAL => "fatal",
        _ => "unknown",
    }
}
