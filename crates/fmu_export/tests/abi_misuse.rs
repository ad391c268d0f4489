//! Importers' slips through the C ABI: the state passed where its address
//! belongs (as the Reference-FMUs' fmusim 0.0.39 does for saving and
//! restoring), a foreign pointer, a double free, a freed or foreign
//! component, an out-of-range fmi2StatusKind or fmi2Type. None crashes; each
//! gives fmi2Error or a warning, and the instance goes on stepping as if the
//! slip had not happened.

use operant_fmu::abi::*;
use operant_fmu::types::*;
use std::ffi::CString;
use std::sync::Mutex;

/// The tests here free instances and then call them: run them one at a
/// time, so a freed address is never another test's live instance.
static SERIAL: Mutex<()> = Mutex::new(());

const ID: &str = "OperantControllerKhepera";

fn guid(id: &str) -> CString {
    let (_, g) = operant_fmu::descriptions()
        .iter()
        .find(|(d, _)| d.header.model_identifier == id)
        .expect("a model of this library");
    CString::new(g.as_str()).unwrap()
}

fn vr(name: &str) -> u32 {
    let (d, _) = operant_fmu::descriptions()
        .iter()
        .find(|(d, _)| d.header.model_identifier == ID)
        .unwrap();
    d.vars.iter().position(|v| v.name == name).unwrap() as u32
}

/// An initialised instance of the Khepera controller.
fn instance() -> Fmi2Component {
    instance_of(ID)
}

/// An initialised instance of model `id`.
fn instance_of(id: &str) -> Fmi2Component {
    let g = guid(id);
    // SAFETY: valid strings; no callbacks.
    unsafe {
        let c = fmi2Instantiate(
            c"misuse".as_ptr(),
            FMI2_CO_SIMULATION,
            g.as_ptr(),
            std::ptr::null(),
            std::ptr::null(),
            0,
            0,
        );
        assert!(!c.is_null());
        assert_eq!(fmi2EnterInitializationMode(c), Fmi2Status::Ok);
        assert_eq!(fmi2ExitInitializationMode(c), Fmi2Status::Ok);
        c
    }
}

/// `n` steps with an obstacle closing on sensor 1 and a collision each 10th
/// step; the fear drive after each.
///
/// # Safety
/// `c` is a live instance of the controller.
unsafe fn steps(c: Fmi2Component, from: usize, n: usize) -> Vec<f64> {
    let (p1, col, fear) = (vr("proximity[1]"), vr("collision"), vr("fear"));
    (from..from + n)
        .map(|k| {
            let near = 1023.0 * (k % 10) as f64 / 10.0;
            let hit = i32::from(k % 10 == 9);
            let mut y = 0.0;
            // SAFETY: a live instance, one value each.
            unsafe {
                assert_eq!(fmi2SetReal(c, &p1, 1, &near), Fmi2Status::Ok);
                assert_eq!(fmi2SetBoolean(c, &col, 1, &hit), Fmi2Status::Ok);
                assert_eq!(fmi2DoStep(c, k as f64 * 0.1, 0.1, 1), Fmi2Status::Ok);
                assert_eq!(fmi2GetReal(c, &fear, 1, &mut y), Fmi2Status::Ok);
            }
            y
        })
        .collect()
}

#[test]
fn fmusim_saving_and_restoring_with_the_state_in_place_of_its_address_works() {
    let _one = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    // SAFETY: the calls under test are given pointers of every kind; the
    // contract (a readable fmi2FMUstate* or a state of the instance) holds.
    unsafe {
        let c = instance();
        let _ = steps(c, 0, 40);
        // fmusim --final-fmu-state-file: get, size, serialize, free(c, s).
        let mut s: Fmi2FmuState = std::ptr::null_mut();
        assert_eq!(fmi2GetFMUstate(c, &mut s), Fmi2Status::Ok);
        let mut size = 0usize;
        assert_eq!(fmi2SerializedFMUstateSize(c, s, &mut size), Fmi2Status::Ok);
        let mut bytes = vec![0 as Fmi2Byte; size];
        assert_eq!(
            fmi2SerializeFMUstate(c, s, bytes.as_mut_ptr(), size),
            Fmi2Status::Ok
        );
        let after_save = steps(c, 40, 30);
        assert_eq!(
            fmi2FreeFMUstate(c, s as *mut Fmi2FmuState),
            Fmi2Status::Ok,
            "the state itself is freed (the warning goes to the logger)"
        );
        assert_eq!(
            fmi2FreeFMUstate(c, s as *mut Fmi2FmuState),
            Fmi2Status::Error,
            "and a second free of it is refused"
        );
        assert_eq!(fmi2SetFMUstate(c, s), Fmi2Status::Error, "freed");
        // fmusim --initial-fmu-state-file: deserialize, set, free(c, s).
        let mut t: Fmi2FmuState = std::ptr::null_mut();
        assert_eq!(
            fmi2DeSerializeFMUstate(c, bytes.as_ptr(), size, &mut t),
            Fmi2Status::Ok
        );
        assert_eq!(fmi2SetFMUstate(c, t), Fmi2Status::Ok);
        assert_eq!(fmi2FreeFMUstate(c, t as *mut Fmi2FmuState), Fmi2Status::Ok);
        assert_eq!(
            steps(c, 40, 30),
            after_save,
            "restored from the bytes, the instance steps as it did after the save"
        );
        fmi2FreeInstance(c);
    }
}

#[test]
fn foreign_pointers_double_frees_and_bad_enums_are_refused_and_cost_nothing() {
    let _one = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    // SAFETY: as above; foreign pointers point to readable local memory.
    unsafe {
        let c = instance();
        let _ = steps(c, 0, 20);
        let mut s: Fmi2FmuState = std::ptr::null_mut();
        assert_eq!(fmi2GetFMUstate(c, &mut s), Fmi2Status::Ok);
        let reference = steps(c, 20, 20);
        assert_eq!(fmi2SetFMUstate(c, s), Fmi2Status::Ok);

        // A foreign state: a local array, as itself and behind a slot.
        let mut junk = [0xA5u64; 8];
        let foreign = junk.as_mut_ptr() as Fmi2FmuState;
        assert_eq!(fmi2SetFMUstate(c, foreign), Fmi2Status::Error);
        let mut size = 0usize;
        assert_eq!(
            fmi2SerializedFMUstateSize(c, foreign, &mut size),
            Fmi2Status::Error
        );
        let mut slot = foreign;
        assert_eq!(fmi2FreeFMUstate(c, &mut slot), Fmi2Status::Error);
        assert_eq!(slot, foreign, "a refused free leaves the slot alone");
        assert_eq!(
            fmi2GetFMUstate(c, &mut slot),
            Fmi2Status::Error,
            "a foreign *FMUstate is not overwritten"
        );
        assert_eq!(junk, [0xA5u64; 8], "nothing foreign was written");

        // Another instance's state is foreign too.
        let d = instance();
        let mut other: Fmi2FmuState = std::ptr::null_mut();
        assert_eq!(fmi2GetFMUstate(d, &mut other), Fmi2Status::Ok);
        assert_eq!(fmi2SetFMUstate(c, other), Fmi2Status::Error);
        assert_eq!(
            fmi2FreeFMUstate(c, other as *mut Fmi2FmuState),
            Fmi2Status::Error
        );
        assert_eq!(fmi2FreeFMUstate(d, &mut other), Fmi2Status::Ok);
        assert!(other.is_null(), "a standard free clears the slot");

        // A double free through a copied slot.
        let mut s2: Fmi2FmuState = std::ptr::null_mut();
        assert_eq!(fmi2GetFMUstate(c, &mut s2), Fmi2Status::Ok);
        let mut copy = s2;
        assert_eq!(fmi2FreeFMUstate(c, &mut s2), Fmi2Status::Ok);
        assert_eq!(fmi2FreeFMUstate(c, &mut copy), Fmi2Status::Error);
        assert_eq!(
            fmi2GetFMUstate(c, &mut copy),
            Fmi2Status::Warning,
            "a freed *FMUstate gets a new state, with a warning"
        );
        assert_eq!(fmi2FreeFMUstate(c, &mut copy), Fmi2Status::Ok);

        // Status kinds out of range; in range but not reported.
        let mut t = -1.0;
        for bad in [-1, 4, 7, i32::MAX, i32::MIN] {
            assert_eq!(fmi2GetRealStatus(c, bad, &mut t), Fmi2Status::Error);
            let mut b = 5;
            assert_eq!(fmi2GetBooleanStatus(c, bad, &mut b), Fmi2Status::Error);
            assert_eq!(b, 5);
            assert_eq!(
                fmi2GetIntegerStatus(c, bad, std::ptr::null_mut()),
                Fmi2Status::Error
            );
            assert_eq!(
                fmi2GetStatus(c, bad, std::ptr::null_mut()),
                Fmi2Status::Error
            );
            assert_eq!(
                fmi2GetStringStatus(c, bad, std::ptr::null_mut()),
                Fmi2Status::Error
            );
        }
        assert_eq!(t, -1.0, "nothing written for a bad kind");
        assert_eq!(
            fmi2GetRealStatus(c, FMI2_LAST_SUCCESSFUL_TIME, &mut t),
            Fmi2Status::Ok
        );
        assert_eq!(
            fmi2GetRealStatus(c, FMI2_DO_STEP_STATUS, &mut t),
            Fmi2Status::Discard
        );

        // After all of it the instance steps on exactly as before.
        assert_eq!(steps(c, 20, 20), reference);
        assert_eq!(
            fmi2FreeFMUstate(c, &mut s),
            Fmi2Status::Ok,
            "the real state is still there"
        );
        fmi2FreeInstance(d);
        fmi2FreeInstance(c);
    }
}

#[test]
fn freed_and_foreign_components_and_a_bad_fmu_type_are_refused() {
    let _one = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    // SAFETY: as above.
    unsafe {
        let c = instance();
        fmi2FreeInstance(c);
        assert_eq!(fmi2DoStep(c, 0.0, 0.1, 1), Fmi2Status::Error, "freed");
        let mut t = 0.0;
        assert_eq!(
            fmi2GetRealStatus(c, FMI2_LAST_SUCCESSFUL_TIME, &mut t),
            Fmi2Status::Error
        );
        fmi2FreeInstance(c); // a double free is ignored
        let mut junk = [0u8; 256];
        let foreign = junk.as_mut_ptr() as Fmi2Component;
        assert_eq!(fmi2Reset(foreign), Fmi2Status::Error);
        fmi2FreeInstance(foreign);
        assert_eq!(junk, [0u8; 256]);
        let g = guid(ID);
        for bad in [FMI2_MODEL_EXCHANGE, 2, -1, i32::MAX] {
            let c = fmi2Instantiate(
                c"x".as_ptr(),
                bad,
                g.as_ptr(),
                std::ptr::null(),
                std::ptr::null(),
                0,
                0,
            );
            assert!(c.is_null(), "fmuType {bad}");
        }
        let ok = instance();
        assert_eq!(steps(ok, 0, 3).len(), 3, "a new instance works");
        fmi2FreeInstance(ok);
    }
}

#[test]
fn a_step_that_would_run_for_hours_is_refused_at_once() {
    let _one = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let c = instance_of("OperantArenaKhepera");
    // SAFETY: the instance just made.
    unsafe {
        let t0 = std::time::Instant::now();
        // Found by the fmi_calls fuzz target: 10^9 s was 10^11 physics steps.
        assert_eq!(fmi2DoStep(c, 0.0, 1e9, 1), Fmi2Status::Error);
        assert!(t0.elapsed().as_secs_f64() < 0.5, "refused, not run");
        assert_eq!(fmi2Reset(c), Fmi2Status::Ok);
        assert_eq!(fmi2EnterInitializationMode(c), Fmi2Status::Ok);
        assert_eq!(fmi2ExitInitializationMode(c), Fmi2Status::Ok);
        assert_eq!(fmi2DoStep(c, 0.0, 0.1, 1), Fmi2Status::Ok);
        fmi2FreeInstance(c);
    }
}

#[test]
fn a_damaged_arena_state_is_refused_or_repaired_never_a_panic_mid_step() {
    let _one = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let c = instance_of("OperantArenaKhepera");
    // SAFETY: the instance just made; buffers of the sizes given.
    unsafe {
        let mut s: Fmi2FmuState = std::ptr::null_mut();
        assert_eq!(fmi2GetFMUstate(c, &mut s), Fmi2Status::Ok);
        let mut n = 0usize;
        assert_eq!(fmi2SerializedFMUstateSize(c, s, &mut n), Fmi2Status::Ok);
        let mut bytes = vec![0u8; n];
        assert_eq!(
            fmi2SerializeFMUstate(c, s, bytes.as_mut_ptr() as *mut Fmi2Byte, n),
            Fmi2Status::Ok
        );
        // The communication point and the stage, then the model's JSON.
        let (time, model) = bytes.split_at(9);
        let edit = |f: &dyn Fn(&mut serde_json::Value)| -> Vec<u8> {
            let mut v: serde_json::Value = serde_json::from_slice(model).unwrap();
            f(&mut v);
            let mut b = time.to_vec();
            b.extend(serde_json::to_vec(&v).unwrap());
            b
        };
        // Found by the fmi_deserialize fuzz target: one sensor axis too few
        // was accepted, and the next doStep indexed past it (a panic, so
        // fmi2Fatal). The axes are now derived again from the body.
        let short = edit(&|v| {
            v["world"]["prox_axes"].as_array_mut().unwrap().pop();
        });
        let mut t: Fmi2FmuState = std::ptr::null_mut();
        assert_eq!(
            fmi2DeSerializeFMUstate(c, short.as_ptr() as *const Fmi2Byte, short.len(), &mut t),
            Fmi2Status::Ok
        );
        assert_eq!(fmi2SetFMUstate(c, t), Fmi2Status::Ok);
        assert_eq!(fmi2DoStep(c, 0.0, 0.1, 1), Fmi2Status::Ok);
        // A body that cannot be (a negative time step) is refused.
        let bad = edit(&|v| v["world"]["body"]["dt"] = serde_json::json!(-0.01));
        let mut u: Fmi2FmuState = std::ptr::null_mut();
        assert_eq!(
            fmi2DeSerializeFMUstate(c, bad.as_ptr() as *const Fmi2Byte, bad.len(), &mut u),
            Fmi2Status::Error
        );
        assert!(u.is_null());
        assert_eq!(fmi2DoStep(c, 0.1, 0.1, 1), Fmi2Status::Ok, "still stepping");
        fmi2FreeInstance(c);
    }
}
