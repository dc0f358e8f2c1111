//! `ascent model`: what a weights file is — its shape, the real fields it trained at, and the
//! provenance its metadata records — so that a user can tell whether it knows their field before
//! pointing `watch` at it.

use std::fmt::Write as _;

use ascent::config::Scene;
use ascent::Weights;

#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(flatten)]
    model: super::ModelArgs,
    /// Print JSON instead of text.
    #[arg(long)]
    json: bool,
}

pub fn run(a: Args) -> anyhow::Result<()> {
    let w = a.model.load()?;
    let source = match (&a.model.weights, a.model.model) {
        (Some(p), _) => format!("file {}", p.display()),
        (None, m) => {
            let m = m.unwrap_or(ascent::weights::Embedded::H11K5);
            format!("embedded `{}` ({})", m.name(), m.file())
        }
    };
    if a.json {
        println!("{}", serde_json::to_string_pretty(&json(&w, &source))?);
    } else {
        print!("{}", text(&w, &source));
    }
    Ok(())
}

fn json(w: &Weights, source: &str) -> serde_json::Value {
    serde_json::json!({
        "source": source,
        "config": w.config,
        "parameters": w.config.parameter_count(),
        "fields": w.fields,
        "metadata": w.metadata,
    })
}

/// A value from the file, printable on a terminal: control characters (a newline, an escape
/// sequence in a hostile file) are written escaped.
fn printable(s: &str) -> String {
    s.chars()
        .map(|c| {
            if c.is_control() {
                c.escape_default().to_string()
            } else {
                c.to_string()
            }
        })
        .collect()
}

/// The longest metadata value the text prints whole; `--json` has every value whole.
const TEXT_VALUE_CHARS: usize = 200;

fn shortened(v: &str) -> String {
    let n = v.chars().count();
    if n <= TEXT_VALUE_CHARS {
        return v.to_string();
    }
    let head: String = v.chars().take(TEXT_VALUE_CHARS).collect();
    format!("{head}... ({n} characters; --json prints it whole)")
}

fn frame(s: &Scene) -> String {
    format!(
        "{:<8} origin {:.5}, {:.5}, x towards {:.1} deg",
        printable(&s.name),
        s.origin_lat_deg,
        s.origin_lon_deg,
        s.x_bearing_deg
    )
}

fn text(w: &Weights, source: &str) -> String {
    let c = &w.config;
    let mut o = String::new();
    let _ = writeln!(o, "model: {}", printable(source));
    let _ = writeln!(
        o,
        "forecasts: {} history samples {} s apart -> {} steps {} s apart ({} s ahead), K = {} modes",
        c.hist_len,
        c.hist_dt_s,
        c.fut_len,
        c.fut_dt_s,
        c.fut_len as f64 * c.fut_dt_s,
        c.modes
    );
    let _ = writeln!(
        o,
        "network: d_model {}, {} encoder layers, {} heads, FFN {}, head hidden {}; {} parameters",
        c.d_model,
        c.n_layers,
        c.n_heads,
        c.ffn_dim,
        c.head_hidden,
        c.parameter_count()
    );
    let _ = writeln!(o, "config's scene: {}", frame(&c.scene));
    if w.fields.is_empty() {
        let _ = writeln!(
            o,
            "real fields: none listed (trained in its config's scene; elsewhere `--scene` warns that its forecasts are untested)"
        );
    } else {
        let _ = writeln!(
            o,
            "real fields it trained at ({}; a `--scene` within {} km of one, of the same name, gets no warning):",
            w.fields.len(),
            ascent::weights::fields::SAME_FIELD_KM
        );
        for f in &w.fields {
            let _ = writeln!(o, "  {}", frame(f));
        }
    }
    if !w.metadata.is_empty() {
        let _ = writeln!(o, "metadata:");
        for (k, v) in &w.metadata {
            let _ = writeln!(o, "  {} = {}", printable(k), shortened(&printable(v)));
        }
    }
    o
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn control_characters_from_a_file_are_escaped() {
        assert_eq!(printable("a\nb\u{1b}[2J"), "a\\nb\\u{1b}[2J");
        assert_eq!(printable("Blagnac é"), "Blagnac é");
    }

    #[test]
    fn the_text_lists_the_fields_and_the_metadata() {
        let mut w = Weights::random(&ascent::Config::default(), 1).unwrap();
        let none = text(&w, "x");
        assert!(none.contains("real fields: none listed"), "{none}");
        assert!(!none.contains("metadata:"), "{none}");
        w.fields = vec![Scene {
            name: "LFBO".into(),
            origin_lat_deg: 43.6,
            origin_lon_deg: 1.36,
            x_bearing_deg: 143.0,
        }];
        w.metadata
            .insert("ascent.training.note".into(), "two\nlines".into());
        let t = text(&w, "x");
        assert!(t.contains("real fields it trained at (1;"), "{t}");
        assert!(t.contains("  LFBO     origin 43.60000, 1.36000"), "{t}");
        assert!(t.contains("ascent.training.note = two\\nlines"), "{t}");
        assert!(t.contains("695101 parameters"), "{t}");
        w.metadata
            .insert("ascent.training.extra_data".into(), "é".repeat(500));
        let t = text(&w, "x");
        let line = t.lines().find(|l| l.contains("extra_data")).unwrap();
        assert!(
            line.ends_with("... (500 characters; --json prints it whole)"),
            "{line}"
        );
        assert_eq!(
            json(&w, "x")["metadata"]["ascent.training.extra_data"]
                .as_str()
                .unwrap()
                .chars()
                .count(),
            500
        );
    }
}
