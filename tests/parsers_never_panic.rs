//! The scene-file, weights and encounter-model parsers return errors, never panics, on random and
//! truncated bytes (and an encounter model that still parses samples without panicking).

use std::collections::BTreeMap;
use std::path::Path;

use ascent::data::SceneFile;
use ascent::{Config, Weights};
use proptest::prelude::*;

fn weights_bytes() -> Vec<u8> {
    let c = Config {
        d_model: 8,
        n_heads: 2,
        ffn_dim: 8,
        head_hidden: 8,
        modes: 2,
        ..Config::default()
    };
    Weights::random(&c, 1)
        .unwrap()
        .to_bytes(&BTreeMap::new())
        .unwrap()
}

const SCENE: &str = "Frame ID x y z Headwind Crosswind\n0 1 0.1 0.2 0.6 2 1\n1 1 0.15 0.2 0.6 2 1\n1 2 -3 4 1.2 2 1\n";

proptest! {
    #![proptest_config(ProptestConfig { cases: 400, ..ProptestConfig::default() })]

    #[test]
    fn weights_parser_survives_random_bytes(bytes in proptest::collection::vec(any::<u8>(), 0..512)) {
        prop_assert!(Weights::from_bytes(&bytes, "fuzz").is_err());
    }

    #[test]
    fn weights_parser_survives_truncation_and_flips(cut in 0usize..4000, flip in 0usize..4000, bit in 0u8..8) {
        let mut b = weights_bytes();
        if flip < b.len() { b[flip] ^= 1 << bit; }
        b.truncate(cut.min(b.len() - 1));
        let _ = Weights::from_bytes(&b, "fuzz");
    }

    #[test]
    fn scene_parser_survives_random_bytes(bytes in proptest::collection::vec(any::<u8>(), 0..512)) {
        let _ = SceneFile::parse(&bytes, Path::new("fuzz.txt"));
    }

    #[test]
    fn scene_parser_survives_random_text(text in "[0-9a-zA-Z .eE+\\-\n#]{0,300}") {
        let _ = SceneFile::parse(text.as_bytes(), Path::new("fuzz.txt"));
    }

    #[test]
    fn encounter_model_parser_survives_random_text(text in "[0-9 .e\\-\n#*\"a-zA-Z_,()+]{0,400}") {
        let _ = ascent::sim::encounter::parse::parse(&text, Path::new("fuzz.txt"));
    }

    #[test]
    fn encounter_models_survive_truncation_and_flips(cut in 0usize..180_000, flip in 0usize..180_000, to in 0u8..128) {
        use ascent::sim::encounter::{parse::parse, Builtin, Generator, Stats};
        let mut b = Builtin::Glider.text().as_bytes().to_vec();
        if flip < b.len() { b[flip] = to; }
        if cut % 3 == 0 { b.truncate(cut.min(b.len())); }
        let Ok(text) = std::str::from_utf8(&b) else { return Ok(()) };
        if let Ok(model) = parse(text, Path::new("fuzz.txt")) {
            if let Ok(g) = Generator::new(&model, &[]) {
                let _ = g.encounter(1, 0, &mut Stats::default());
            }
        }
    }

    #[test]
    fn scene_parser_survives_truncation(cut in 0usize..200) {
        let b = &SCENE.as_bytes()[..cut.min(SCENE.len())];
        let _ = SceneFile::parse(b, Path::new("fuzz.txt"));
    }
}
