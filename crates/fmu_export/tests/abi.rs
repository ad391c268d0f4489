//! The C ABI called as an importer calls it: the controller FMU gives the
//! same outputs as operant-core's `Controller` on the same inputs, instances
//! stepped on different threads at once are independent, and bad calls are
//! refused with fmi2Error without harming other instances.

use operant_core::{Controller, Params, SensorFrame};
use operant_fmu::abi::*;
use operant_fmu::types::{
    FMI2_CO_SIMULATION, FMI2_MODEL_EXCHANGE, Fmi2CallbackFunctions, Fmi2Status,
};
use std::ffi::CString;

fn guid(id: &str) -> CString {
    let (_, g) = operant_fmu::descriptions()
        .iter()
        .find(|(d, _)| d.header.model_identifier == id)
        .expect("known model");
    CString::new(g.as_str()).unwrap()
}

fn vr(id: &str, name: &str) -> u32 {
    let (d, _) = operant_fmu::descriptions()
        .iter()
        .find(|(d, _)| d.header.model_identifier == id)
        .unwrap();
    d.vars.iter().position(|v| v.name == name).unwrap() as u32
}

const ID: &str = "OperantControllerKhepera";

fn frame(k: usize) -> SensorFrame {
    let near = (k % 25) as f64 / 25.0;
    SensorFrame {
        proximity: (0..8)
            .map(|i| {
                if i == (k / 25) % 8 {
                    1023.0 * near
                } else {
                    0.0
                }
            })
            .collect(),
        light: (0..8)
            .map(|i| 450.0 - 40.0 * ((k + i) as f64 / 11.0).sin())
            .collect(),
        collision: k % 25 == 24,
        target_angle: 0.3 * ((k as f64) / 50.0).sin(),
    }
}

/// Run `steps` steps through the C ABI and return (omega, winner, fear) per step.
fn run_fmu(steps: usize) -> Vec<(f64, i32, f64)> {
    let name = CString::new("t").unwrap();
    let cb = Fmi2CallbackFunctions {
        logger: None,
        allocate_memory: None,
        free_memory: None,
        step_finished: None,
        component_environment: std::ptr::null_mut(),
    };
    let g = guid(ID);
    // SAFETY: valid strings and callbacks.
    let c = unsafe {
        fmi2Instantiate(
            name.as_ptr(),
            FMI2_CO_SIMULATION,
            g.as_ptr(),
            std::ptr::null(),
            &cb,
            0,
            0,
        )
    };
    assert!(!c.is_null());
    // SAFETY: the instance just made.
    unsafe {
        assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), Fmi2Status::Ok);
        assert_eq!(fmi2EnterInitializationMode(c), Fmi2Status::Ok);
        assert_eq!(fmi2ExitInitializationMode(c), Fmi2Status::Ok);
    }
    let inputs: Vec<u32> = (1..=8)
        .map(|i| vr(ID, &format!("proximity[{i}]")))
        .chain((1..=8).map(|i| vr(ID, &format!("light[{i}]"))))
        .chain([vr(ID, "target_angle")])
        .collect();
    let (col, omega, winner, fear) = (
        vr(ID, "collision"),
        vr(ID, "omega"),
        vr(ID, "winner"),
        vr(ID, "fear"),
    );
    let mut out = Vec::with_capacity(steps);
    for k in 0..steps {
        let f = frame(k);
        let vals: Vec<f64> = f
            .proximity
            .iter()
            .chain(&f.light)
            .copied()
            .chain([f.target_angle])
            .collect();
        // SAFETY: arrays of the given lengths.
        unsafe {
            assert_eq!(
                fmi2SetReal(c, inputs.as_ptr(), inputs.len(), vals.as_ptr()),
                Fmi2Status::Ok
            );
            assert_eq!(
                fmi2SetBoolean(c, &col, 1, &(f.collision as i32)),
                Fmi2Status::Ok
            );
        }
        let (mut o, mut w, mut y) = (0.0, 0, 0.0);
        // SAFETY: the instance; one value each.
        unsafe {
            assert_eq!(fmi2DoStep(c, k as f64 * 0.1, 0.1, 1), Fmi2Status::Ok);
            fmi2GetReal(c, &omega, 1, &mut o);
            fmi2GetInteger(c, &winner, 1, &mut w);
            fmi2GetReal(c, &fear, 1, &mut y);
        }
        out.push((o, w, y));
    }
    // SAFETY: the instance from fmi2Instantiate.
    unsafe { fmi2FreeInstance(c) };
    out
}

#[test]
fn controller_fmu_equals_the_core_controller_and_threads_are_independent() {
    let steps = 3000;
    let handles: Vec<_> = (0..4)
        .map(|_| std::thread::spawn(move || run_fmu(steps)))
        .collect();
    let results: Vec<_> = handles.into_iter().map(|h| h.join().unwrap()).collect();
    let body = operant_fmu::controller::body("khepera");
    let (layout, wheels) = body.layout();
    let mut ctl = Controller::new(Params::default(), layout, wheels).unwrap();
    let reference: Vec<(f64, i32, f64)> = (0..steps)
        .map(|k| {
            let c = ctl.step(&frame(k)).unwrap();
            (c.omega, c.winner as i32, c.fear)
        })
        .collect();
    for r in &results {
        assert_eq!(r, &reference);
    }
    assert!(
        reference.iter().any(|r| r.2 > 0.0),
        "the fear drive fired: learning happened"
    );
}

#[test]
fn wrong_guid_null_pointers_and_bad_order_are_refused() {
    let name = CString::new("x").unwrap();
    let bad = CString::new("{not-a-guid}").unwrap();
    // SAFETY: valid strings, no callbacks.
    let c = unsafe {
        fmi2Instantiate(
            name.as_ptr(),
            FMI2_CO_SIMULATION,
            bad.as_ptr(),
            std::ptr::null(),
            std::ptr::null(),
            0,
            0,
        )
    };
    assert!(c.is_null());
    let g = guid(ID);
    // SAFETY: as above; Model Exchange is refused.
    let me = unsafe {
        fmi2Instantiate(
            name.as_ptr(),
            FMI2_MODEL_EXCHANGE,
            g.as_ptr(),
            std::ptr::null(),
            std::ptr::null(),
            0,
            0,
        )
    };
    assert!(me.is_null());
    // SAFETY: NULL, foreign and valid components and arrays of the given
    // lengths; the calls refuse what is not theirs.
    unsafe {
        assert_eq!(
            fmi2DoStep(std::ptr::null_mut(), 0.0, 0.1, 0),
            Fmi2Status::Error
        );
        let c = {
            fmi2Instantiate(
                name.as_ptr(),
                FMI2_CO_SIMULATION,
                g.as_ptr(),
                c"file:///nonexistent%20dir/resources".as_ptr(),
                std::ptr::null(),
                0,
                0,
            )
        };
        assert!(!c.is_null());
        assert_eq!(
            fmi2DoStep(c, 0.0, 0.1, 0),
            Fmi2Status::Error,
            "doStep before initialisation"
        );
        assert_eq!(fmi2Reset(c), Fmi2Status::Ok);
        assert_eq!(fmi2EnterInitializationMode(c), Fmi2Status::Ok);
        assert_eq!(fmi2ExitInitializationMode(c), Fmi2Status::Ok);
        let v = vr(ID, "proximity[1]");
        // A null value array with n = 1 is refused, not read.
        assert_eq!(fmi2SetReal(c, &v, 1, std::ptr::null()), Fmi2Status::Error);
        assert_eq!(fmi2Reset(c), Fmi2Status::Ok);
        assert_eq!(fmi2EnterInitializationMode(c), Fmi2Status::Ok);
        assert_eq!(fmi2ExitInitializationMode(c), Fmi2Status::Ok);
        assert_eq!(
            fmi2DoStep(c, 0.0, -1.0, 0),
            Fmi2Status::Error,
            "negative step"
        );
        assert_eq!(fmi2Reset(c), Fmi2Status::Ok);
        fmi2FreeInstance(c);
    }
    assert_eq!(
        resource_dir("file:///a%20b/resources").unwrap(),
        std::path::PathBuf::from("/a b/resources")
    );
    assert!(resource_dir("http://example.com/r").is_none());
}
