//! What an FMU state's bytes hold (fmi2GetFMUstate, fmi2SerializeFMUstate):
//! the communication point, the instance's lifecycle stage, then the
//! model's bytes. The stage is restored with the rest, as the Reference
//! FMUs' states carry theirs, so a state saved in step mode resumes a
//! freshly instantiated instance in step mode (fmusim's
//! `--initial-fmu-state-file`: instantiate, set the state, step).

use crate::instance::{Instance, st};

/// The stage a state records, one byte after the communication point. The
/// codes are never `{` (the first byte of a model's JSON), so a state saved
/// before the stage was recorded is still read (its stage left as it is).
const STAGES: [(u8, u32); 4] = [
    (1, st::INSTANTIATED),
    (2, st::INIT),
    (3, st::STEP_COMPLETE),
    (4, st::TERMINATED),
];

/// The stage a state saved now resumes in: a failed, cancelled or refused
/// step resumes ready to step again (the saved model is the last good one).
fn stage_of(state: u32) -> u8 {
    match state {
        st::INSTANTIATED => 1,
        st::INIT => 2,
        st::TERMINATED => 4,
        _ => 3,
    }
}

/// A state's parts, checked.
pub struct Parts<'a> {
    /// The communication point.
    pub time: f64,
    /// The lifecycle stage (`st::*`), if the state records one.
    pub stage: Option<u32>,
    /// The model's bytes.
    pub model: &'a [u8],
}

/// The state of `i` as bytes.
pub fn pack(i: &Instance) -> Result<Vec<u8>, String> {
    let mut b = i.time.to_le_bytes().to_vec();
    b.push(stage_of(i.state));
    b.extend(i.model.save()?);
    Ok(b)
}

/// A state's parts, or why the bytes are not one.
pub fn split(b: &[u8]) -> Result<Parts<'_>, String> {
    let Some((t, rest)) = b.split_first_chunk::<8>() else {
        return Err(format!("a state is at least 8 bytes, not {}", b.len()));
    };
    let time = f64::from_le_bytes(*t);
    if !time.is_finite() {
        return Err(format!(
            "the state's communication point {time} is not finite"
        ));
    }
    let stage = rest
        .first()
        .and_then(|c| STAGES.iter().find(|(code, _)| code == c))
        .map(|&(_, s)| s);
    let model = if stage.is_some() { &rest[1..] } else { rest };
    Ok(Parts { time, stage, model })
}

/// Put the state `b` into `i`: the model, the communication point and the
/// stage (a state without one leaves the stage, and an error becomes step
/// complete). Nothing changes if the model refuses the bytes.
pub fn unpack(i: &mut Instance, b: &[u8]) -> Result<(), String> {
    let p = split(b)?;
    i.model.restore(p.model)?;
    i.time = p.time;
    i.state = match p.stage {
        Some(s) => s,
        None if i.state & (st::ERROR | st::STEP_FAILED | st::STEP_CANCELED) != 0 => {
            st::STEP_COMPLETE
        }
        None => i.state,
    };
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_stage_rides_after_the_time_and_old_states_still_read() {
        for (code, stage) in STAGES {
            assert_eq!(stage_of(stage), code);
            let mut b = 2.5f64.to_le_bytes().to_vec();
            b.push(code);
            b.extend(b"{}");
            let p = split(&b).unwrap();
            assert_eq!((p.time, p.stage, p.model), (2.5, Some(stage), &b"{}"[..]));
        }
        for failed in [st::STEP_FAILED, st::STEP_CANCELED, st::ERROR] {
            assert_eq!(stage_of(failed), 3, "resumes ready to step");
        }
        let mut old = 1.0f64.to_le_bytes().to_vec();
        old.extend(b"{\"a\":1}");
        let p = split(&old).unwrap();
        assert_eq!((p.stage, p.model), (None, &b"{\"a\":1}"[..]));
        assert!(split(&[0; 7]).is_err());
        assert!(split(&f64::NAN.to_le_bytes()).is_err());
    }
}
