//! `ascent eval --alerts --sweep --sweep-plot`: the operating curves as a PNG, written whole or
//! not at all, and refused before the replay when no font can draw its text.

use std::collections::HashSet;
use std::path::Path;
use std::time::Duration;

mod common;
use common::ascent_bounded as ascent;

/// Half an hour of SIMULATED traffic at KBTP as an SBS-1 log, in `dir`.
fn simulated(dir: &Path) -> std::path::PathBuf {
    let sbs = dir.join("sim.sbs");
    let o = ascent(
        &[
            "simulate",
            "--sbs",
            sbs.to_str().unwrap(),
            "--hours",
            "0.5",
            "--seed",
            "5",
        ],
        Duration::from_secs(60),
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    sbs
}

/// `ascent eval --alerts SBS --backend cpu --sweep EXTRA...`.
fn sweep(sbs: &Path, extra: &[&str]) -> std::process::Output {
    let mut args = vec![
        "eval",
        "--alerts",
        sbs.to_str().unwrap(),
        "--backend",
        "cpu",
        "--sweep",
    ];
    args.extend_from_slice(extra);
    ascent(&args, Duration::from_secs(300))
}

/// The names in `dir`, sorted.
fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

#[test]
fn sweep_plot_writes_a_png_of_the_operating_curves() {
    let d = common::Scratch::new("alerts-plot");
    let sbs = simulated(&d);
    let plot = d.join("curve.png");
    let o = sweep(&sbs, &["--json", "--sweep-plot", plot.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(!v["evaluation"]["curve"].as_array().unwrap().is_empty());
    // No temporary file left beside it.
    assert_eq!(names(&d), ["curve.png", "sim.sbs"]);
    let bytes = std::fs::read(&plot).unwrap();
    let mut reader = png::Decoder::new(std::io::Cursor::new(&bytes))
        .read_info()
        .unwrap();
    let mut rgb = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut rgb).unwrap();
    assert_eq!((info.width, info.height), (1600, 800));
    assert_eq!(info.color_type, png::ColorType::Rgb);
    let colours: HashSet<&[u8]> = rgb[..info.buffer_size()].chunks_exact(3).collect();
    // White, black, grey grid lines, antialiased text and one colour per curve.
    assert!(colours.len() > 20, "{} colours", colours.len());
    // The model's curve at a 30 s look-ahead (its first colour) and the straight line's.
    for c in [[31u8, 119, 180], [255, 127, 14]] {
        assert!(colours.contains(&c[..]), "no pixel of {c:?}");
    }
}

/// One aircraft alone for a minute: no loss, so no point has a share; the plot still comes,
/// its axes without curves, and the points left out are counted.
#[test]
fn sweep_plot_of_a_recording_without_losses_draws_no_point_and_says_so() {
    let d = common::Scratch::new("alerts-plot-empty");
    let mut s = String::from("Frame ID x y z\n");
    for t in 0..60 {
        s += &format!("{t} A {:.4} 0.0 0.9\n", 0.06 * f64::from(t));
    }
    let scene = d.join("alone.txt");
    std::fs::write(&scene, s).unwrap();
    let plot = d.join("curve.png");
    let o = sweep(&scene, &["--sweep-plot", plot.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(err.contains("points not finite"), "{err}");
    let info = png::Decoder::new(std::io::Cursor::new(std::fs::read(&plot).unwrap()))
        .read_info()
        .unwrap()
        .info()
        .clone();
    assert_eq!((info.width, info.height), (1600, 800));
}

#[test]
fn sweep_plot_refuses_a_missing_font_or_input_path_and_writes_nothing() {
    let d = common::Scratch::new("alerts-plot-refused");
    let sbs = simulated(&d);
    let recording = std::fs::read(&sbs).unwrap();
    let plot = d.join("curve.png");
    let missing = d.join("no-such-font.ttf");
    for (font, says) in [
        (missing.as_path(), "fonts-dejavu-core"),
        // A file that is there but no font.
        (sbs.as_path(), "not a TrueType"),
    ] {
        let o = sweep(
            &sbs,
            &[
                "--sweep-plot",
                plot.to_str().unwrap(),
                "--plot-font",
                font.to_str().unwrap(),
            ],
        );
        assert!(!o.status.success(), "{font:?} accepted");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains("--plot-font") && err.contains(says), "{err}");
        assert!(!plot.exists(), "a plot written without a font");
    }
    // A folder that is not there fails before the replay.
    let nowhere = d.join("no-such-folder").join("curve.png");
    let o = sweep(&sbs, &["--sweep-plot", nowhere.to_str().unwrap()]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("--sweep-plot"));
    assert!(o.stdout.is_empty(), "it replayed first");
    // The plot may not overwrite the recording; it needs the sweep.
    let o = sweep(&sbs, &["--sweep-plot", sbs.to_str().unwrap()]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("--sweep-plot names the same file"));
    assert_eq!(std::fs::read(&sbs).unwrap(), recording);
    let o = ascent(
        &[
            "eval",
            "--alerts",
            sbs.to_str().unwrap(),
            "--sweep-plot",
            plot.to_str().unwrap(),
        ],
        Duration::from_secs(60),
    );
    assert!(!o.status.success());
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("--sweep"),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert_eq!(names(&d), ["sim.sbs"]);
}
