//! Every committed corpus entry (`fuzz/corpus/<target>/`) and every seed,
//! replayed through the fuzz targets' entry points on stable Rust: a crash
//! the fuzzer found and we fixed stays fixed, without nightly.

use std::path::Path;

#[test]
fn every_target_has_a_corpus_and_a_fuzz_binary() {
    let fuzz = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fuzz");
    for (name, _) in operant_fuzzing::TARGETS {
        let corpus = fuzz.join("corpus").join(name);
        let n = std::fs::read_dir(&corpus)
            .unwrap_or_else(|e| panic!("{}: {e}", corpus.display()))
            .count();
        assert!(n > 0, "{} is empty", corpus.display());
        let bin = fuzz.join("fuzz_targets").join(format!("{name}.rs"));
        let text =
            std::fs::read_to_string(&bin).unwrap_or_else(|e| panic!("{}: {e}", bin.display()));
        assert!(
            text.contains(&format!("operant_fuzzing::run(\"{name}\", data)")),
            "{} does not run its target",
            bin.display()
        );
    }
}

#[test]
fn every_corpus_entry_and_seed_replays_without_a_crash() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fuzz/corpus");
    let mut total = 0;
    for (name, run) in operant_fuzzing::TARGETS {
        for s in operant_fuzzing::seeds::seeds(name) {
            run(&s);
        }
        let Ok(dir) = std::fs::read_dir(root.join(name)) else {
            continue;
        };
        let mut files: Vec<_> = dir.map(|e| e.expect("entry").path()).collect();
        files.sort();
        for f in files {
            let data = std::fs::read(&f).expect("corpus file");
            run(&data);
            total += 1;
        }
    }
    assert!(total > 0, "no corpus entries replayed");
}
