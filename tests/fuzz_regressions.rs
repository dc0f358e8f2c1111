//! The fuzz harness's quick check on stable (docs/FUZZ.md): every committed seed of
//! `fuzz/corpus/` and every input in `fuzz/regressions/` goes through the fuzz targets' own
//! checks (`fuzz/src/checks.rs`), so a crash the fuzzer found stays fixed.

#[path = "../fuzz/src/checks.rs"]
mod checks;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use ascent::{Config, Weights};

/// Inputs of `fuzz/regressions/` whose bug is not fixed yet, replayed only by the ignored
/// `known_open_regressions` test. Remove a name when its fix lands.
const KNOWN_OPEN: &[&str] = &[];

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn files(dir: &Path, prefix: &str) -> Vec<PathBuf> {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return Vec::new();
    };
    let mut v: Vec<PathBuf> = entries
        .map(|e| e.unwrap().path())
        .filter(|p| {
            p.is_file()
                && p.file_name()
                    .and_then(|n| n.to_str())
                    .is_some_and(|n| n.starts_with(prefix))
        })
        .collect();
    v.sort();
    v
}

/// Runs `data` through the check of `target` (a fuzz target's name), with every check on.
fn replay(target: &str, data: &[u8]) {
    match target {
        "scene_file" => checks::scene_file(data),
        "geodetic_csv" => checks::geodetic_csv(data),
        "sbs" => checks::sbs(data),
        "feed" => drop(checks::feed(data)),
        "weights" => checks::weights(data),
        // The JSON half of the target; its `arbitrary` half needs the fuzz crate.
        "config" => checks::config_json(data),
        other => panic!("no fuzz target `{other}`"),
    }
}

const TARGETS: [&str; 6] = [
    "scene_file",
    "geodetic_csv",
    "sbs",
    "feed",
    "weights",
    "config",
];

/// The target a regression file belongs to: `fuzz/regressions/TARGET-NAME`.
fn target_of(path: &Path) -> &'static str {
    let name = path.file_name().unwrap().to_str().unwrap();
    TARGETS
        .into_iter()
        .find(|t| name.starts_with(&format!("{t}-")))
        .unwrap_or_else(|| panic!("{name}: not named TARGET-NAME"))
}

fn is_known_open(path: &Path) -> bool {
    let name = path.file_name().unwrap().to_str().unwrap();
    KNOWN_OPEN.contains(&name)
}

#[test]
fn seed_corpora_pass_the_fuzz_checks() {
    let mut n = 0;
    for t in TARGETS {
        for f in files(&root().join("fuzz/corpus").join(t), "seed-") {
            replay(t, &std::fs::read(&f).unwrap());
            n += 1;
        }
    }
    assert!(n >= 8, "only {n} seeds under fuzz/corpus");
}

#[test]
fn fuzz_regressions_stay_fixed() {
    for f in files(&root().join("fuzz/regressions"), "") {
        if !is_known_open(&f) {
            replay(target_of(&f), &std::fs::read(&f).unwrap());
        }
    }
}

#[test]
#[ignore = "inputs of bugs not fixed yet (KNOWN_OPEN); run with --ignored"]
fn known_open_regressions() {
    for f in files(&root().join("fuzz/regressions"), "") {
        if is_known_open(&f) {
            replay(target_of(&f), &std::fs::read(&f).unwrap());
        }
    }
}

/// The weights seeds: the smallest networks the library writes, so that mutations reach the
/// config and tensor checks. `ASCENT_WRITE_FUZZ_SEEDS=1` rewrites them (after a format change).
fn tiny_weights() -> [(&'static str, Config); 2] {
    let tiny = Config {
        d_model: 2,
        n_layers: 1,
        n_heads: 1,
        ffn_dim: 1,
        head_hidden: 1,
        hist_len: 2,
        fut_len: 1,
        modes: 1,
        ..Config::default()
    };
    let two_heads = Config {
        d_model: 4,
        n_heads: 2,
        ffn_dim: 2,
        head_hidden: 2,
        hist_len: 3,
        fut_len: 2,
        modes: 2,
        ..tiny.clone()
    };
    [
        ("seed-tiny.safetensors", tiny),
        ("seed-tiny-two-heads.safetensors", two_heads),
    ]
}

#[test]
fn weights_seeds_load() {
    let dir = root().join("fuzz/corpus/weights");
    for (name, config) in tiny_weights() {
        let path = dir.join(name);
        if std::env::var_os("ASCENT_WRITE_FUZZ_SEEDS").is_some() {
            let w = Weights::random(&config, 1).unwrap();
            let note = BTreeMap::from([("ascent.note".to_string(), "fuzz seed".to_string())]);
            std::fs::write(&path, w.to_bytes(&note).unwrap()).unwrap();
        }
        let bytes = std::fs::read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let w = Weights::from_bytes(&bytes, name).unwrap();
        assert_eq!(
            w.config, config,
            "{name}: rewrite it with ASCENT_WRITE_FUZZ_SEEDS=1"
        );
    }
}

#[test]
fn feed_seeds_reach_every_part_of_the_update_loop() {
    let mut all = BTreeMap::new();
    for f in files(&root().join("fuzz/corpus/feed"), "seed-") {
        let r = checks::feed(&std::fs::read(&f).unwrap());
        all.insert(f.file_name().unwrap().to_string_lossy().into_owned(), r);
    }
    let get = |n: &str| all.get(n).unwrap_or_else(|| panic!("no seed {n}: {all:?}"));
    let converging = get("seed-replay-converging");
    assert!(
        converging.predicted == 2 && converging.candidate_pairs > 0,
        "{converging:?}"
    );
    assert!(get("seed-live-converging").predicted == 2, "{all:?}");
    assert_eq!(get("seed-replay-jump-2199").jumps, 1, "{all:?}");
    assert_eq!(get("seed-replay-jump-back").jumps, 1, "{all:?}");
    assert!(get("seed-live-clock-ahead").clock_refused > 0, "{all:?}");
    assert!(get("seed-dense-burst").over_capacity > 0, "{all:?}");
    // Its burst repeats the same places: standing aircraft, forecast but not paired (surface
    // traffic); the probe's bounds on dense traffic are checked in tests/conflict.rs.
    let dense = get("seed-live-dense-burst");
    assert!(dense.predicted > 0 && dense.surface_aircraft > 0, "{all:?}");
}
