#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| operant_fuzzing::run("can_feedback", data));
