//! Writes the test fixture weights (`tests/fixtures/random-small.safetensors`) with the library's own
//! writer: `cargo run --example make_fixtures`. The files are deterministic for their seeds.

use std::collections::BTreeMap;

use ascent::{Config, Weights};

fn main() -> ascent::Result<()> {
    let small = Weights::random(&Config::small(), 2)?;
    let meta = BTreeMap::from([(
        "ascent.note".to_string(),
        "random weights for tests".to_string(),
    )]);
    small.save("tests/fixtures/random-small.safetensors", &meta)?;
    Ok(())
}
