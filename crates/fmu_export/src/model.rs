//! The small trait a model implements; the FMI layer does everything else.

use crate::vars::{Header, Value, Var};
use std::path::Path;

/// A co-simulation model behind the generic FMI layer. Value references are
/// indices into `variables()`; the layer checks types, ranges and call order
/// before it calls these.
pub trait Model: Send {
    /// Get variable `vr` (any causality).
    fn get(&self, vr: usize) -> Value;
    /// Set variable `vr` (a parameter or input, already type- and range-checked).
    fn set(&mut self, vr: usize, v: Value) -> Result<(), String>;
    /// Leave initialisation mode: build what the parameters describe.
    fn initialize(&mut self) -> Result<(), String>;
    /// Advance from `t` by `h`.
    fn do_step(&mut self, t: f64, h: f64) -> Result<(), String>;
    /// Everything needed to continue bit for bit, as bytes.
    fn save(&self) -> Result<Vec<u8>, String>;
    /// Continue from `save`'s bytes.
    fn restore(&mut self, bytes: &[u8]) -> Result<(), String>;
}

/// Makes a fresh instance with start values from the FMU's resources directory.
pub type Make = fn(resources: Option<&Path>) -> Result<Box<dyn Model>, String>;

/// One FMU: its header, its variables, and how to make an instance.
pub struct Description {
    /// modelDescription.xml's header.
    pub header: Header,
    /// The variables (value reference = index).
    pub vars: Vec<Var>,
    /// A fresh instance with start values; `resources` is the FMU's
    /// resources directory when the importer gave one.
    pub make: Make,
}

impl Description {
    /// modelDescription.xml, GUID included.
    pub fn xml(&self) -> String {
        let body = crate::vars::model_description(&self.header, &self.vars, "GUID");
        crate::vars::model_description(&self.header, &self.vars, &crate::vars::guid_of(&body))
    }

    /// The GUID in `xml()`.
    pub fn guid(&self) -> String {
        crate::vars::guid_of(&crate::vars::model_description(
            &self.header,
            &self.vars,
            "GUID",
        ))
    }
}
