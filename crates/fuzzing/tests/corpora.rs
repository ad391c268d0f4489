//! Every committed corpus entry (`fuzz/corpus/<target>/`), every input that
//! once crashed a target (`fuzz/regressions/<target>/`, kept apart so that
//! minimising a corpus never drops one) and every seed, replayed through the
//! fuzz targets' entry points on stable Rust: a crash the fuzzer found and
//! we fixed stays fixed, without nightly.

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
    let fuzz = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fuzz");
    let (mut total, mut regressions) = (0, 0);
    for (name, run) in operant_fuzzing::TARGETS {
        for s in operant_fuzzing::seeds::seeds(name) {
            run(&s);
        }
        for kind in ["corpus", "regressions"] {
            let Ok(dir) = std::fs::read_dir(fuzz.join(kind).join(name)) else {
                continue;
            };
            let mut files: Vec<_> = dir.map(|e| e.expect("entry").path()).collect();
            files.sort();
            for f in files {
                let data = std::fs::read(&f).unwrap_or_else(|e| panic!("{}: {e}", f.display()));
                run(&data);
                total += 1;
                regressions += usize::from(kind == "regressions");
            }
        }
    }
    assert!(total > 1000, "corpus entries replayed: {total}");
    assert!(
        regressions >= 4,
        "the crashes found so far are kept: {regressions}"
    );
}
