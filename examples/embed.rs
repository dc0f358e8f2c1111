//! Embedding the engine in an app: build it once, then predict every tracked aircraft at once,
//! many times a second. Run with `cargo run --release --example embed` (`-- cpu`, `-- gpu` or
//! `-- reference` picks the backend; the default is `auto`: a hardware GPU, else the native CPU
//! backend).
//!
//! Uses the default weights embedded in the library when this build has them, else random
//! weights of the default shape (the numbers are then meaningless, the API is the same).

use ascent::{Backend, Config, History, Predictor, Weights};

fn main() -> ascent::Result<()> {
    let weights = match ascent::weights::embedded() {
        Some(w) => w,
        None => Weights::random(&Config::default(), 0)?,
    };
    let config = weights.config.clone();

    let backend: Backend = match std::env::args().nth(1) {
        Some(b) => b.parse()?,
        None => Backend::Auto,
    };
    // Once, at start-up: opens the adapter and uploads the weights (GPU), or repacks them and
    // starts the workers (CPU).
    let mut engine = match Predictor::new(&weights, backend, &Default::default()) {
        Ok(e) => e,
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(1);
        }
    };
    println!("running on {}", engine.describe());

    // Every update: the last `hist_len` positions (km, scene frame, `hist_dt_s` apart) of each
    // aircraft. Here, three aircraft flying straight at about 90 kt.
    let tracks: Vec<History> = (0..3)
        .map(|i| {
            let (x0, y0, z) = (-2.0 + i as f32, 1.0 - 0.5 * i as f32, 0.7 + 0.1 * i as f32);
            History::new(
                (0..config.hist_len)
                    .map(|t| [x0 + 0.046 * t as f32, y0 + 0.01 * t as f32, z])
                    .collect(),
            )
        })
        .collect();
    for _ in 0..3 {
        let forecast = engine.predict(&tracks)?;
        for a in 0..forecast.len() {
            let best = forecast.ranked(a)[0];
            let end = forecast.trajectory(a, best).last().unwrap();
            println!(
                "aircraft {a}: most likely mode {best} (p = {:.2}) ends at ({:.2}, {:.2}, {:.2}) km after {} s",
                forecast.probability(a, best),
                end[0],
                end[1],
                end[2],
                forecast.time_s(forecast.fut_len - 1)
            );
        }
        if let Predictor::Gpu(e) = &engine {
            let s = e.stats();
            println!(
                "{} aircraft, {} dispatch, {} submission, {:.2} ms on {} ({})",
                s.aircraft, s.dispatches, s.submissions, s.elapsed_ms, s.adapter, s.backend
            );
        }
    }
    Ok(())
}
