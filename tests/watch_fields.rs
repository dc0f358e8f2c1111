//! `ascent watch` over many fields (`--fields DIR`, `--icao A,B`): which field an aircraft
//! belongs to at a border (with and without hysteresis), a conflict across the border, an
//! unknown code, models that do not fit together, and fields added and removed while it runs.

use std::path::Path;
use std::process::Output;
use std::time::{Duration, Instant};

use ascent::data::time;

mod common;
use common::ascent_bounded as ascent;

const T0: f64 = 1_797_360_000.0;
/// Two fields 30 km apart on the meridian 80° W; the border between them at MID_LAT.
const A_LAT: f64 = 40.0;
const B_LAT: f64 = 40.27;
const LON: f64 = -80.0;
const MID_LAT: f64 = (A_LAT + B_LAT) / 2.0;

fn field_file(dir: &Path, name: &str, lat: f64, extra: &str) {
    let text = format!(
        r#"{{"name": "{name}", "origin_lat_deg": {lat}, "origin_lon_deg": {LON}, "x_bearing_deg": 30.0, "field_elevation_ft": 1000, "radius_km": 25{extra}}}"#
    );
    // Atomically, as a user's `ascent scene --out` does: the watch never reads half a file.
    let tmp = dir.join(format!(".{name}.tmp"));
    std::fs::write(&tmp, text).unwrap();
    std::fs::rename(&tmp, dir.join(format!("{name}.json"))).unwrap();
}

/// A MSG 3 line at `north_km`, `east_km` from the border's middle, `alt_ft`.
fn msg3(hex: &str, t: f64, north_km: f64, east_km: f64, alt_ft: f64) -> String {
    let lat = MID_LAT + north_km / 111.0;
    let lon = LON + east_km / (111.32 * MID_LAT.to_radians().cos());
    let (d, h) = time::format(t);
    format!("MSG,3,1,1,{hex},1,{d},{h},{d},{h},,{alt_ft:.0},,,{lat:.6},{lon:.6},,,0,0,0,0\n")
}

/// 240 s of four aircraft: A00001 circles the border (0.8 km radius, so never farther than
/// 1 km from it); A00002 flies north from field A into field B at 100 m/s, crossing at 120 s;
/// A00003 (in A) and A00004 (in B) head-on across the border at 50 m/s each, meeting there at
/// 60 s, 5 km east; A00005 circles 10 km north of field B, 40 km from A (so in B's disk only).
fn border_log(seconds: usize) -> String {
    let mut s = String::new();
    for k in 0..seconds {
        let t = T0 + k as f64 + 0.5;
        let w = k as f64 * 2.0 * std::f64::consts::PI / 84.0;
        s += &msg3("A00001", t, 0.8 * w.sin(), -0.8 * w.cos(), 3000.0);
        s += &msg3("A00002", t, -12.0 + 0.1 * k as f64, -5.0, 4000.0);
        s += &msg3("A00005", t, 25.0 + 2.0 * w.sin(), 2.0 * w.cos(), 3500.0);
        if k < 75 {
            s += &msg3("A00003", t, -3.0 + 0.05 * k as f64, 5.0, 2500.0);
            s += &msg3("A00004", t, 3.0 - 0.05 * k as f64, 5.0, 2500.0);
        }
    }
    s
}

fn records(path: &Path) -> Vec<serde_json::Value> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect()
}

/// (update time − T0, field) at every update that forecast `id`.
fn fields_of(recs: &[serde_json::Value], id: &str) -> Vec<(f64, String)> {
    recs.iter()
        .filter_map(|r| {
            let a = r["aircraft"].as_array()?.iter().find(|a| a["id"] == id)?;
            Some((
                r["time_s"].as_f64()? - T0,
                a["field"].as_str().unwrap().to_string(),
            ))
        })
        .collect()
}

/// A JSON array of strings, sorted.
fn sorted(v: &serde_json::Value) -> Vec<&str> {
    let mut s: Vec<&str> = v
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap())
        .collect();
    s.sort();
    s
}

/// `ascent watch` replaying `log` as fast as it goes on the CPU backend over the fields of
/// `fields`, one JSONL line every `every` s of log into `jsonl`, with `extra` flags.
fn watch_fields(log: &Path, fields: &Path, every: &str, jsonl: &Path, extra: &[&str]) -> Output {
    let (log, fields, jsonl) = (
        log.to_str().unwrap(),
        fields.to_str().unwrap(),
        jsonl.to_str().unwrap(),
    );
    let mut args = vec![
        "watch",
        "--sbs-file",
        log,
        "--speed",
        "max",
        "--backend",
        "cpu",
        "--fields",
        fields,
        "--every",
        every,
        "--out-jsonl",
        jsonl,
    ];
    args.extend_from_slice(extra);
    ascent(&args, Duration::from_secs(120))
}

fn watch_region(d: &common::Scratch, hysteresis_km: &str) -> Vec<serde_json::Value> {
    let jsonl = d.join(format!("out-{hysteresis_km}.jsonl"));
    let o = watch_fields(
        &d.join("border.sbs"),
        &d.join("fields"),
        "2",
        &jsonl,
        &["--field-hysteresis-km", hysteresis_km],
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(err.contains("fields: 2 (A, B), 1 models"), "{err}");
    records(&jsonl)
}

#[test]
fn aircraft_belong_to_the_nearest_field_with_hysteresis_and_conflicts_cross_the_border() {
    let d = common::Scratch::new("fields-border");
    std::fs::create_dir(d.join("fields")).unwrap();
    field_file(&d.join("fields"), "A", A_LAT, "");
    field_file(&d.join("fields"), "B", B_LAT, "");
    std::fs::write(d.join("border.sbs"), border_log(240)).unwrap();
    let recs = watch_region(&d, "2");
    let last = recs.last().unwrap();
    assert_eq!(last["frame"]["name"], "region", "{}", last["frame"]);

    // The aircraft circling within 1 km of the border stays with the field it started in.
    let circling = fields_of(&recs, "a00001");
    assert!(circling.len() > 100, "{circling:?}");
    assert!(
        circling.iter().all(|f| f.1 == circling[0].1),
        "{circling:?}"
    );

    // The one flying across changes field once, 1 km past the border (the hysteresis is 2 km
    // of distance difference), and is forecast at every update on both sides: its history
    // was carried into the new field's frame, not restarted.
    let across = fields_of(&recs, "a00002");
    let firsts: Vec<&(f64, String)> = across
        .iter()
        .enumerate()
        .filter(|(i, f)| *i == 0 || across[i - 1].1 != f.1)
        .map(|(_, f)| f)
        .collect();
    assert_eq!(firsts.len(), 2, "{across:?}");
    assert_eq!((firsts[0].1.as_str(), firsts[1].1.as_str()), ("A", "B"));
    assert!((128.0..=136.0).contains(&firsts[1].0), "{firsts:?}");
    let times: Vec<f64> = across.iter().map(|f| f.0).collect();
    assert!(times.windows(2).all(|w| w[1] - w[0] == 2.0), "{times:?}");
    assert_eq!(
        last["status"]["tracker"]["field_changes"], 1,
        "{}",
        last["status"]
    );

    // The head-on pair, one on each side: an alert naming both fields before they meet.
    let cross: Vec<&serde_json::Value> = recs
        .iter()
        .filter(|r| r["time_s"].as_f64().unwrap() - T0 < 60.0)
        .flat_map(|r| r["alerts"].as_array().unwrap())
        .filter(|al| sorted(&al["ids"]) == ["a00003", "a00004"])
        .collect();
    assert!(!cross.is_empty(), "no alert for the pair across the border");
    for al in &cross {
        assert_eq!(sorted(&al["fields"]), ["A", "B"], "{al}");
        // Where they meet: at the border, 5 km east.
        let lat = al["place"]["lat"].as_f64().unwrap();
        assert!((lat - MID_LAT).abs() < 0.02, "{al}");
    }

    // Without hysteresis the circling aircraft flaps between the fields.
    let recs = watch_region(&d, "0");
    let circling = fields_of(&recs, "a00001");
    let changes = circling.windows(2).filter(|w| w[0].1 != w[1].1).count();
    assert!(changes >= 4, "{circling:?}");
}

#[test]
fn fields_by_code_an_unknown_code_and_models_that_do_not_fit_together() {
    let d = common::Scratch::new("fields-codes");
    let log = d.join("border.sbs");
    std::fs::write(&log, border_log(30)).unwrap();
    let log = log.to_str().unwrap();
    let base = [
        "watch",
        "--sbs-file",
        log,
        "--speed",
        "max",
        "--backend",
        "cpu",
    ];
    let run = |extra: &[&str]| {
        let args: Vec<&str> = base.iter().chain(extra).copied().collect();
        let o = ascent(&args, Duration::from_secs(60));
        (
            o.status.success(),
            String::from_utf8_lossy(&o.stderr).to_string(),
        )
    };
    let (ok, err) = run(&["--icao", "kbtp,KAGC"]);
    assert!(ok, "{err}");
    assert!(err.contains("fields: 2 (KBTP, KAGC), 1 models"), "{err}");

    let (ok, err) = run(&["--icao", "KBTP,ZZZQ"]);
    assert!(!ok && err.contains("ZZZQ"), "{err}");
    assert!(!err.contains("panicked"), "{err}");

    // A field naming weights of another shape (40 s of history, 20 modes) is refused at start;
    // one naming weights of the same shape is a second model.
    let fields = d.join("fields");
    std::fs::create_dir(&fields).unwrap();
    let weights = Path::new(env!("CARGO_MANIFEST_DIR")).join("weights");
    field_file(&fields, "A", A_LAT, "");
    let w40 = weights.join("ascent-kbtp-h40-k20.safetensors");
    field_file(
        &fields,
        "B",
        B_LAT,
        &format!(r#", "weights": "{}""#, w40.display()),
    );
    let dir = fields.to_str().unwrap();
    let (ok, err) = run(&["--fields", dir]);
    assert!(
        !ok && err.contains("B.json") && err.contains("same shape"),
        "{err}"
    );
    let general = weights.join("ascent-general-h11-k5.safetensors");
    field_file(
        &fields,
        "B",
        B_LAT,
        &format!(r#", "weights": "{}""#, general.display()),
    );
    let (ok, err) = run(&["--fields", dir]);
    assert!(ok, "{err}");
    assert!(err.contains("fields: 2 (A, B), 2 models"), "{err}");

    // Two fields of one name, and --scene with --fields, are refused.
    std::fs::write(
        fields.join("C.json"),
        std::fs::read_to_string(fields.join("A.json")).unwrap(),
    )
    .unwrap();
    let (ok, err) = run(&["--fields", dir]);
    assert!(!ok && err.contains("two fields are named `A`"), "{err}");
    let (ok, err) = run(&["--fields", dir, "--scene", "x.json"]);
    assert!(!ok && err.contains("cannot be used with"), "{err}");
}

#[test]
fn a_field_added_and_removed_while_watching_takes_effect_without_a_restart() {
    let d = common::Scratch::new("fields-reload");
    let fields = d.join("fields");
    std::fs::create_dir(&fields).unwrap();
    // A's own model, in a file of its own (outside the folder the watch looks at), replaced
    // while the watch runs: by another model, then by half a file, which is refused.
    let weights = Path::new(env!("CARGO_MANIFEST_DIR")).join("weights");
    let model = d.join("a-model.safetensors");
    let deliver = |from: &[u8]| {
        let tmp = d.join("incoming.tmp");
        std::fs::write(&tmp, from).unwrap();
        std::fs::rename(&tmp, &model).unwrap();
    };
    let general = std::fs::read(weights.join("ascent-general-h11-k5.safetensors")).unwrap();
    deliver(&general);
    field_file(
        &fields,
        "A",
        A_LAT,
        &format!(r#", "weights": "{}""#, model.display()),
    );
    // A00005 flies where only B reaches: tracked while B exists, nobody's before and after.
    let log = d.join("border.sbs");
    std::fs::write(&log, border_log(240)).unwrap();
    let jsonl = d.join("out.jsonl");
    let args: Vec<String> = [
        "watch",
        "--sbs-file",
        log.to_str().unwrap(),
        "--speed",
        "12",
        "--backend",
        "cpu",
        "--fields",
        fields.to_str().unwrap(),
        "--fields-poll-s",
        "0.2",
        "--weights-poll-s",
        "0.2",
        "--every",
        "2",
        "--out-jsonl",
        jsonl.to_str().unwrap(),
    ]
    .map(String::from)
    .to_vec();
    let watch = std::thread::spawn(move || {
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        ascent(&args, Duration::from_secs(90))
    });
    // At 12× real time the log's 240 s take 20 s: B appears at about 40 s of log and goes
    // at about 190 s (a bad file in between is refused and changes nothing).
    let start = Instant::now();
    let at =
        |s: f64| std::thread::sleep(Duration::from_secs_f64(s).saturating_sub(start.elapsed()));
    at(3.0);
    field_file(&fields, "B", B_LAT, "");
    at(6.0);
    deliver(&std::fs::read(weights.join("ascent-kbtp-h11-k5.safetensors")).unwrap());
    at(8.0);
    deliver(&general[..general.len() / 2]);
    at(10.0);
    std::fs::write(fields.join("broken.json"), "{\"name\": ").unwrap();
    at(12.0);
    std::fs::remove_file(fields.join("broken.json")).unwrap();
    at(16.0);
    std::fs::remove_file(fields.join("B.json")).unwrap();
    let o = watch.join().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(
        err.contains("fields: reloaded: 2 fields (1 of the 1 before kept, 1 new)"),
        "{err}"
    );
    assert!(
        err.contains("warning: fields not reloaded, the previous 2 kept"),
        "{err}"
    );
    assert!(
        err.contains("fields: reloaded: 1 fields (1 of the 2 before kept, 0 new)"),
        "{err}"
    );
    // A's model was replaced once and refused once, between updates.
    let name = model.display().to_string();
    assert_eq!(
        err.matches(&format!("model: reloaded {name}")).count(),
        1,
        "{err}"
    );
    assert_eq!(
        err.matches(&format!("warning: {name} not reloaded"))
            .count(),
        1,
        "{err}"
    );
    let recs = records(&jsonl);
    let only_b = fields_of(&recs, "a00005");
    assert!(only_b.len() >= 5, "{only_b:?}");
    assert!(only_b.iter().all(|f| f.1 == "B"), "{only_b:?}");
    let end = recs.last().unwrap();
    assert!(
        end["aircraft"]
            .as_array()
            .unwrap()
            .iter()
            .all(|a| a["id"] != "a00005" && a["field"] == "A"),
        "{}",
        end["aircraft"]
    );
    // Dropped with its field, not carried: no other field holds it.
    assert!(
        end["status"]["tracker"]["dropped"].as_u64().unwrap() >= 1,
        "{}",
        end["status"]
    );
}

#[test]
fn a_simulated_region_replays_through_one_watch_over_its_fields() {
    let d = common::Scratch::new("fields-region");
    let (log, fields) = (d.join("region.sbs"), d.join("fields"));
    let o = ascent(
        &[
            "simulate",
            "--region",
            "6",
            "--near",
            "KBTP",
            "--local-aircraft",
            "40",
            "--minutes",
            "1.5",
            "--sbs",
            log.to_str().unwrap(),
            "--fields-out",
            fields.to_str().unwrap(),
        ],
        Duration::from_secs(60),
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(err.contains("simulated data"), "{err}");
    let names = ascent::region::field::list_dir(&fields).unwrap();
    assert_eq!(names.len(), 6);
    assert!(names.iter().any(|p| p.ends_with("KBTP.json")), "{names:?}");
    // In time order, every second of it, from the start of the simulated day.
    let text = std::fs::read_to_string(&log).unwrap();
    let times: Vec<f64> = text
        .lines()
        .filter_map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            if f.len() != 22 || f[0] != "MSG" || f[4] == "ZZZZZZ" {
                return None;
            }
            let (d, t) = (f[6], f[7]);
            Some(time::parse(d, t, 0.0).unwrap())
        })
        .collect();
    assert!(times.windows(2).all(|w| w[0] <= w[1]));
    assert!(times.last().unwrap() - times[0] > 85.0, "{}", times.len());
    let jsonl = d.join("out.jsonl");
    let geojson = d.join("map.geojson");
    let o = watch_fields(
        &log,
        &fields,
        "5",
        &jsonl,
        &["--out-geojson", geojson.to_str().unwrap()],
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    let recs = records(&jsonl);
    let last = recs.last().unwrap();
    let forecast = last["aircraft"].as_array().unwrap();
    // The 40 of local traffic and the fields' own, most of them forecast, over several fields.
    assert!(forecast.len() >= 30, "{}", forecast.len());
    let mut seen: Vec<&str> = forecast
        .iter()
        .map(|a| a["field"].as_str().unwrap())
        .collect();
    seen.sort();
    seen.dedup();
    assert!(seen.len() >= 3, "{seen:?}");
    assert_eq!(last["status"]["fields"], 6);
    assert_eq!(last["status"]["updates_skipped"], 0);
    // The map names each aircraft's field too.
    let map: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&geojson).unwrap()).unwrap();
    let features = map["features"].as_array().unwrap();
    assert!(features
        .iter()
        .filter(|f| f["properties"]["kind"] != "alert")
        .all(|f| f["properties"]["field"].is_string()));
}
