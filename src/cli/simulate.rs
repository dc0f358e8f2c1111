//! `ascent simulate`: writes a SIMULATED KBTP traffic data set (see `docs/DATA.md`).

use std::path::PathBuf;
use std::time::Instant;

use ascent::sim::{write_dataset, SimOptions};

#[derive(clap::Args, Debug)]
#[command(
    long_about = "Writes SIMULATED general-aviation traffic at KBTP in the TrajAir frame \
(not recorded data): departures, arrivals, touch-and-goes and transients under a slowly varying \
wind, with ADS-B-like noise and dropouts. Writes DIR/train and DIR/test, one scene file per hour."
)]
pub struct Args {
    /// Output folder (gets train/ and test/).
    #[arg(long)]
    out: PathBuf,
    /// Hours of simulated training traffic.
    #[arg(long, default_value_t = 10.0)]
    hours: f64,
    /// Hours of simulated test traffic (default: a quarter of --hours, at least one).
    #[arg(long)]
    test_hours: Option<f64>,
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Most aircraft flying at once.
    #[arg(long, default_value_t = 6)]
    max_aircraft: usize,
    /// Exact positions every second, without the ADS-B measurement model.
    #[arg(long)]
    no_noise: bool,
}

pub fn run(a: Args) -> anyhow::Result<()> {
    anyhow::ensure!(
        a.hours.is_finite() && a.hours >= 0.0,
        "--hours must be a non-negative number"
    );
    let test_hours = a.test_hours.unwrap_or((a.hours / 4.0).max(1.0));
    anyhow::ensure!(
        test_hours.is_finite() && test_hours >= 0.0,
        "--test-hours must be a non-negative number"
    );
    let start = Instant::now();
    let opts = SimOptions {
        train_hours: a.hours,
        test_hours,
        seed: a.seed,
        max_aircraft: a.max_aircraft.max(1),
        noise: !a.no_noise,
    };
    let r = write_dataset(&a.out, &opts)?;
    eprintln!(
        "simulated {} h train + {} h test: {} files, {} aircraft, {} rows in {}/{{train,test}} ({:.1} s; simulated data)",
        a.hours,
        test_hours,
        r.files,
        r.aircraft,
        r.rows,
        a.out.display(),
        start.elapsed().as_secs_f64()
    );
    Ok(())
}
