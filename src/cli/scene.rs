//! `ascent scene`: a scene definition for any airport from the two thresholds of a runway.

use std::path::PathBuf;

use anyhow::Context;
use ascent::data::scene_json::{check_pattern_altitude, from_runway, Pattern, PatternSide};

/// A pattern side, as `--pattern` takes it.
#[derive(clap::ValueEnum, Clone, Copy, Debug)]
enum Side {
    Left,
    Right,
}

impl From<Side> for PatternSide {
    fn from(s: Side) -> Self {
        match s {
            Side::Left => PatternSide::Left,
            Side::Right => PatternSide::Right,
        }
    }
}

#[derive(clap::Args, Debug)]
pub struct Args {
    /// The runway's two thresholds, `LAT,LON LAT,LON` (degrees): origin at the first, x towards
    /// the second.
    #[arg(
        long,
        num_args = 2,
        value_name = "LAT,LON",
        allow_hyphen_values = true,
        required = true
    )]
    runway: Vec<String>,
    /// Field elevation, ft above mean sea level (-1,500 to 15,000): the simulator and
    /// scripts/new-airport.sh need it, so a scene is never written without it.
    #[arg(long, allow_negative_numbers = true, required = true)]
    elevation_ft: f64,
    /// The traffic pattern's side for landings from the first threshold and from the second
    /// (`left,right`, say); default left traffic both ways.
    #[arg(long, value_enum, value_delimiter = ',', value_name = "SIDE,SIDE")]
    pattern: Option<Vec<Side>>,
    /// Pattern altitude above the field, ft (400 to 3000; default 1000).
    #[arg(long)]
    pattern_altitude_ft: Option<f64>,
    /// The scene's name (an ICAO code, say).
    #[arg(long)]
    name: String,
    /// Write here (atomically) instead of standard output.
    #[arg(long)]
    out: Option<PathBuf>,
}

fn lat_lon(s: &str) -> anyhow::Result<[f64; 2]> {
    let (lat, lon) = s
        .split_once(',')
        .with_context(|| format!("--runway `{s}`: expected LAT,LON"))?;
    let num = |v: &str| {
        v.trim()
            .parse::<f64>()
            .ok()
            .filter(|x| x.is_finite())
            .with_context(|| format!("--runway `{s}`: `{v}` is not a number"))
    };
    Ok([num(lat)?, num(lon)?])
}

pub fn run(a: Args) -> anyhow::Result<()> {
    anyhow::ensure!(
        !a.name.trim().is_empty() && a.name.len() <= 64,
        "--name must be 1 to 64 characters"
    );
    let mut def = from_runway(
        &a.name,
        lat_lon(&a.runway[0])?,
        lat_lon(&a.runway[1])?,
        Some(a.elevation_ft),
    )?;
    if a.pattern.is_some() || a.pattern_altitude_ft.is_some() {
        let mut p = Pattern::default();
        if let Some(ft) = a.pattern_altitude_ft {
            check_pattern_altitude(ft).context("--pattern-altitude-ft")?;
            p.altitude_agl_ft = ft;
        }
        if let Some(sides) = &a.pattern {
            anyhow::ensure!(
                sides.len() == 2,
                "--pattern takes two sides, for landings from the first threshold and from the second (left,right)"
            );
            p.sides = [sides[0].into(), sides[1].into()];
        }
        def.pattern = Some(p);
    }
    let text = serde_json::to_string_pretty(&def)? + "\n";
    match &a.out {
        Some(p) => ascent::files::write_atomically(p, text.as_bytes())?,
        None => print!("{text}"),
    }
    eprintln!(
        "scene {}: origin {}, {}; x at {:.4}° true; runway {:.0} m",
        def.frame.name,
        def.frame.origin_lat_deg,
        def.frame.origin_lon_deg,
        def.frame.x_bearing_deg,
        def.runway.as_ref().map_or(0.0, |r| r.length_m)
    );
    Ok(())
}
