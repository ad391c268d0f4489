//! The FMI 2.0 C ABI as an importer, careless or hostile, drives it: state
//! bytes from anywhere, and any sequence of the 34 calls with any arguments
//! on one instance. The FMU must never crash and never return fmi2Fatal
//! (which it does only when it caught a panic of its own).

use crate::bytes::Bytes;
use operant_fmu::abi::*;
use operant_fmu::types::*;
use std::ffi::{CString, c_char};
use std::ptr::{null, null_mut};

/// The models of this library, by GUID.
fn guids() -> &'static [(String, usize)] {
    static G: std::sync::OnceLock<Vec<(String, usize)>> = std::sync::OnceLock::new();
    G.get_or_init(|| {
        operant_fmu::descriptions()
            .iter()
            .map(|(d, g)| (g.clone(), d.vars.len()))
            .collect()
    })
}

/// An instance of model `k` (mod the number of models), initialised or not.
fn instance(k: u8, init: bool) -> Fmi2Component {
    let (g, _) = &guids()[k as usize % guids().len()];
    let g = CString::new(g.as_str()).expect("a GUID has no NUL");
    // SAFETY: valid strings, no callbacks.
    unsafe {
        let c = fmi2Instantiate(
            c"fuzz".as_ptr(),
            FMI2_CO_SIMULATION,
            g.as_ptr(),
            null(),
            null(),
            0,
            0,
        );
        assert!(!c.is_null(), "every model instantiates");
        if init {
            ok(fmi2EnterInitializationMode(c));
            ok(fmi2ExitInitializationMode(c));
        }
        c
    }
}

/// Any status but fmi2Fatal (and fmi2Pending, never returned).
fn ok(s: Fmi2Status) -> Fmi2Status {
    assert!(
        s != Fmi2Status::Fatal && s != Fmi2Status::Pending,
        "the FMU returned {s:?}"
    );
    s
}

/// fmi2DeSerializeFMUstate on arbitrary bytes (the first picks the model):
/// what is accepted must restore and step.
pub fn deserialize(data: &[u8]) {
    let Some((&k, bytes)) = data.split_first() else {
        return;
    };
    let c = ready(k);
    let mut s: Fmi2FmuState = null_mut();
    // SAFETY: a live instance; `bytes` and a NULL slot.
    unsafe {
        let r = ok(fmi2DeSerializeFMUstate(
            c,
            bytes.as_ptr() as *const Fmi2Byte,
            bytes.len(),
            &mut s,
        ));
        if r == Fmi2Status::Ok {
            assert!(!s.is_null());
            ok(fmi2SetFMUstate(c, s));
            ok(fmi2DoStep(c, 0.0, 0.1, 1));
            let mut size = 0;
            ok(fmi2SerializedFMUstateSize(c, s, &mut size));
            assert_eq!(size, bytes.len(), "a state keeps its bytes");
            ok(fmi2FreeFMUstate(c, &mut s));
        } else {
            assert!(s.is_null(), "a refused state leaves the slot alone");
        }
    }
}

/// An initialised instance of model `k`, made once per thread and reused:
/// what a run leaves in it is replaced by the next accepted state (time
/// included), and a refused one changes nothing.
fn ready(k: u8) -> Fmi2Component {
    thread_local! {
        static READY: std::cell::RefCell<Vec<Option<usize>>> = const { std::cell::RefCell::new(Vec::new()) };
    }
    let k = k as usize % guids().len();
    READY.with(|r| {
        let mut r = r.borrow_mut();
        r.resize(guids().len(), None);
        *r[k].get_or_insert_with(|| instance(k as u8, true) as usize) as Fmi2Component
    })
}

/// Room for what one call hands over.
struct Scratch {
    slots: [Fmi2FmuState; 3],
    junk: [u64; 4],
    serial: Vec<u8>,
    strings: Vec<CString>,
}

/// Any sequence of FMI calls with any arguments on one instance (the first
/// byte picks the model), which may be freed and made again on the way.
pub fn calls(data: &[u8]) {
    let mut b = Bytes(data);
    let model = b.u8();
    let nvars = guids()[model as usize % guids().len()].1 as u16;
    let mut c = instance(model, b.u8().is_multiple_of(2));
    let mut sc = Scratch {
        slots: [null_mut(); 3],
        junk: [0xA5A5_A5A5_A5A5_A5A5; 4],
        serial: Vec::new(),
        strings: Vec::new(),
    };
    let mut ops = 0;
    while !b.is_empty() && ops < 48 {
        ops += 1;
        let op = b.u8() % 34;
        // SAFETY: every pointer handed over is NULL, one of this instance's
        // states, or points to memory of the right size that lives through
        // the call (the contracts of the calls).
        unsafe { call(&mut b, &mut c, model, nvars, op, &mut sc) };
    }
    // SAFETY: the instance (or a freed one: ignored).
    unsafe { fmi2FreeInstance(c) };
}

/// One call. `c` is replaced when the op frees and re-makes the instance.
///
/// # Safety
/// As the calls' contracts.
unsafe fn call(
    b: &mut Bytes,
    c: &mut Fmi2Component,
    model: u8,
    nvars: u16,
    op: u8,
    sc: &mut Scratch,
) {
    let cc = if b.u8() == 0xFF {
        sc.junk.as_mut_ptr().cast()
    } else {
        *c
    };
    let n = (b.u8() % 4) as usize;
    let vrs: Vec<u32> = (0..n).map(|_| u32::from(b.u16() % (nvars + 4))).collect();
    let vr = if b.u8() == 0xFE { null() } else { vrs.as_ptr() };
    // The state argument, by address: NULL, a slot, a state itself (the
    // fmusim slip), or a junk slot.
    let by_addr = |b: &mut Bytes, sc: &mut Scratch| -> *mut Fmi2FmuState {
        match b.u8() % 8 {
            0 => null_mut(),
            1..=3 => &mut sc.slots[(b.u8() % 3) as usize],
            4..=6 => sc.slots[(b.u8() % 3) as usize].cast(),
            _ => sc.junk.as_mut_ptr().cast(),
        }
    };
    let by_value = |b: &mut Bytes, sc: &mut Scratch| -> Fmi2FmuState {
        match b.u8() % 6 {
            0 => null_mut(),
            1..=4 => sc.slots[(b.u8() % 3) as usize],
            _ => sc.junk.as_mut_ptr().cast(),
        }
    };
    // SAFETY: the caller's contract; each arm passes arrays of n elements.
    unsafe {
        match op {
            0 => {
                let names = [
                    c"logEvents",
                    c"logStatusWarning",
                    c"logStatusError",
                    c"logAll",
                    c"nonsense",
                ];
                let cats: Vec<*const c_char> = (0..n)
                    .map(|_| names[(b.u8() % 5) as usize].as_ptr())
                    .collect();
                let p = if b.u8() == 0 { null() } else { cats.as_ptr() };
                ok(fmi2SetDebugLogging(cc, i32::from(b.u8() % 2), n, p));
            }
            1 => {
                ok(fmi2SetupExperiment(
                    cc,
                    1,
                    b.f64(),
                    b.f64(),
                    i32::from(b.u8() % 2),
                    b.f64(),
                ));
            }
            2 => {
                ok(fmi2EnterInitializationMode(cc));
            }
            3 => {
                ok(fmi2ExitInitializationMode(cc));
            }
            4 => {
                ok(fmi2Terminate(cc));
            }
            5 => {
                ok(fmi2Reset(cc));
            }
            6 => {
                let mut v = vec![0.0; n];
                ok(fmi2GetReal(cc, vr, n, v.as_mut_ptr()));
            }
            7 => {
                let mut v = vec![0; n];
                ok(fmi2GetInteger(cc, vr, n, v.as_mut_ptr()));
            }
            8 => {
                let mut v = vec![0; n];
                ok(fmi2GetBoolean(cc, vr, n, v.as_mut_ptr()));
            }
            9 => {
                let mut v = vec![null(); n];
                ok(fmi2GetString(cc, vr, n, v.as_mut_ptr()));
            }
            10 => {
                let v: Vec<f64> = (0..n).map(|_| b.f64()).collect();
                ok(fmi2SetReal(cc, vr, n, v.as_ptr()));
            }
            11 => {
                let v: Vec<i32> = (0..n).map(|_| b.i32()).collect();
                ok(fmi2SetInteger(cc, vr, n, v.as_ptr()));
            }
            12 => {
                let v: Vec<i32> = (0..n).map(|_| i32::from(b.u8()) - 1).collect();
                ok(fmi2SetBoolean(cc, vr, n, v.as_ptr()));
            }
            13 => {
                sc.strings = (0..n)
                    .map(|_| {
                        let t: Vec<u8> = b.chunk().iter().map(|&x| x.max(1)).collect();
                        CString::new(t).unwrap_or_default()
                    })
                    .collect();
                let v: Vec<Fmi2String> = sc
                    .strings
                    .iter()
                    .map(|s| if s.is_empty() { null() } else { s.as_ptr() })
                    .collect();
                ok(fmi2SetString(cc, vr, n, v.as_ptr()));
            }
            14 => {
                let p = by_addr(b, sc);
                ok(fmi2GetFMUstate(cc, p));
            }
            15 => {
                let p = by_value(b, sc);
                ok(fmi2SetFMUstate(cc, p));
            }
            16 => {
                let p = by_addr(b, sc);
                ok(fmi2FreeFMUstate(cc, p));
            }
            17 => {
                let p = by_value(b, sc);
                let mut size = 0usize;
                let out = if b.u8() == 0 {
                    null_mut()
                } else {
                    &mut size as *mut usize
                };
                ok(fmi2SerializedFMUstateSize(cc, p, out));
            }
            18 => {
                let p = by_value(b, sc);
                let mut size = 0usize;
                let _ = fmi2SerializedFMUstateSize(cc, p, &mut size);
                let room = if b.u8().is_multiple_of(4) {
                    size / 2
                } else {
                    size
                };
                sc.serial = vec![0; room];
                ok(fmi2SerializeFMUstate(
                    cc,
                    p,
                    sc.serial.as_mut_ptr() as *mut Fmi2Byte,
                    room,
                ));
            }
            19 => {
                // The last serialized bytes, perhaps with one byte changed.
                let mut bytes = sc.serial.clone();
                if !bytes.is_empty() && b.u8().is_multiple_of(2) {
                    let i = b.u16() as usize % bytes.len();
                    bytes[i] ^= b.u8();
                }
                let p = by_addr(b, sc);
                ok(fmi2DeSerializeFMUstate(
                    cc,
                    bytes.as_ptr() as *const Fmi2Byte,
                    bytes.len(),
                    p,
                ));
            }
            20 => {
                let mut out = vec![0.0; n];
                let dv = vec![1.0; n];
                ok(fmi2GetDirectionalDerivative(
                    cc,
                    vr,
                    n,
                    vr,
                    n,
                    dv.as_ptr(),
                    out.as_mut_ptr(),
                ));
            }
            21 => {
                let order = vec![1; n];
                let v = vec![0.0; n];
                ok(fmi2SetRealInputDerivatives(
                    cc,
                    vr,
                    n,
                    order.as_ptr(),
                    v.as_ptr(),
                ));
            }
            22 => {
                let order = vec![1; n];
                let mut v = vec![0.0; n];
                ok(fmi2GetRealOutputDerivatives(
                    cc,
                    vr,
                    n,
                    order.as_ptr(),
                    v.as_mut_ptr(),
                ));
            }
            23..=26 => {
                let (t, h) = if b.u8().is_multiple_of(4) {
                    (b.f64(), b.f64())
                } else {
                    (0.0, 0.1)
                };
                ok(fmi2DoStep(cc, t, h, i32::from(b.u8() % 2)));
            }
            27 => {
                ok(fmi2CancelStep(cc));
            }
            28 => {
                let mut s = Fmi2Status::Ok;
                ok(fmi2GetStatus(cc, b.i32() % 6, &mut s));
            }
            29 => {
                let mut v = 0.0;
                ok(fmi2GetRealStatus(cc, b.i32() % 6, &mut v));
            }
            30 => {
                let mut v = 0;
                ok(fmi2GetIntegerStatus(cc, b.i32() % 6, &mut v));
            }
            31 => {
                let mut v = 0;
                ok(fmi2GetBooleanStatus(cc, b.i32() % 6, &mut v));
            }
            32 => {
                let mut v = null();
                ok(fmi2GetStringStatus(cc, b.i32() % 6, &mut v));
            }
            _ => {
                // Free the instance (its states go with it), call it once
                // freed, and make a new one.
                fmi2FreeInstance(*c);
                ok(fmi2DoStep(*c, 0.0, 0.1, 1));
                sc.slots = [null_mut(); 3];
                *c = instance(model, b.u8().is_multiple_of(2));
            }
        }
    }
}
