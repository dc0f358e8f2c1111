//! One line of `ascent watch --out-jsonl`: an update's forecasts (in the schema of
//! `ascent predict --format json`, plus callsigns), the aircraft not predicted and why, the
//! conflict alerts, and the status of the feed and the update.

use std::io::{IoSlice, Write};

use serde::ser::{SerializeMap, SerializeSeq};
use serde::{Serialize, Serializer};

use crate::conflict::tier::Tier;
use crate::conflict::Alert;
use crate::forecast::Predictions;
use crate::geo::{Projection, FT_KM};

use super::geojson::MapAircraft;
use super::json::{AircraftForecast, StepTimes};

/// One update, serialized straight from the forecasts (no JSON tree in between): `{"time_s",
/// "aircraft", "skipped", "alerts", "status"}`; `aircraft[b]` is forecast `b`, alerts index into
/// `aircraft` (and `tiers`, when given, is each alert's tier), `skipped` and `status` are
/// serialized as given.
pub struct UpdateRecord<'a, K, S> {
    pub time_s: f64,
    pub proj: &'a Projection,
    pub aircraft: &'a [MapAircraft<'a>],
    pub predictions: &'a Predictions,
    pub skipped: &'a K,
    pub alerts: &'a [Alert],
    pub tiers: Option<&'a [Tier]>,
    pub status: &'a S,
    /// The frame the km positions are in, written for a region's watch (whose frame is not
    /// the model's scene): `{"name", "origin_lat_deg", "origin_lon_deg", "x_bearing_deg"}`.
    pub frame: Option<&'a crate::config::Scene>,
}

impl<K: Serialize, S: Serialize> Serialize for UpdateRecord<'_, K, S> {
    fn serialize<Z: Serializer>(&self, z: Z) -> Result<Z::Ok, Z::Error> {
        let mut map = z.serialize_map(Some(5))?;
        map.serialize_entry("time_s", &self.time_s)?;
        if let Some(f) = self.frame {
            map.serialize_entry("frame", f)?;
        }
        map.serialize_entry("aircraft", &Forecasts(self))?;
        map.serialize_entry("skipped", self.skipped)?;
        map.serialize_entry("alerts", &Alerts(self))?;
        map.serialize_entry("status", self.status)?;
        map.end()
    }
}

/// The buffers a line is serialized into, kept from one update to the next: at 20,000
/// aircraft a line is about 47 MB (docs/SCALE.md), and fresh buffers would fault every page of
/// it in again at each update. They hold up to twice the longest line written so far (a
/// vector's growth), bounded by the tracker's capacity ([`max_aircraft_bytes`] an aircraft), and
/// give memory back when the lines grow four times shorter.
#[derive(Default)]
pub struct LineBuffers {
    head: Vec<u8>,
    /// One per serializer thread: its aircraft, comma-separated.
    pieces: Vec<Vec<u8>>,
    tail: Vec<u8>,
}

impl<K: Serialize + Sync, S: Serialize + Sync> UpdateRecord<'_, K, S> {
    /// Writes the line and its newline to `w` in one vectored write and flushes it: the bytes of
    /// `serde_json::to_vec`, with the aircraft serialized on `threads` threads into `bufs`.
    pub fn write_line<W: Write + ?Sized>(
        &self,
        threads: usize,
        bufs: &mut LineBuffers,
        w: &mut W,
    ) -> std::io::Result<()> {
        let n = self.aircraft.len();
        let threads = if n < 512 { 1 } else { threads.clamp(1, 64) };
        let per = n.div_ceil(threads).max(1);
        bufs.pieces.resize_with(n.div_ceil(per).max(1), Vec::new);
        let times = StepTimes::new(self.predictions);
        let serialize = |lo: usize, piece: &mut Vec<u8>| -> serde_json::Result<()> {
            // Into a vector of the thread's own: the pieces' headers share a cache line, and
            // two threads pushing onto them would pass it back and forth at every byte.
            let mut buf = std::mem::take(piece);
            buf.clear();
            let mut result = Ok(());
            for b in lo..n.min(lo + per) {
                if b > lo {
                    buf.push(b',');
                }
                result = self.forecast(b).write(&mut buf, &times);
                if result.is_err() {
                    break;
                }
            }
            *piece = buf;
            result
        };
        if bufs.pieces.len() == 1 {
            serialize(0, &mut bufs.pieces[0])?;
        } else {
            std::thread::scope(|scope| {
                let handles: Vec<_> = bufs
                    .pieces
                    .iter_mut()
                    .enumerate()
                    .map(|(i, buf)| scope.spawn(move || serialize(i * per, buf)))
                    .collect();
                handles
                    .into_iter()
                    .try_for_each(|h| h.join().expect("a serializer thread panicked"))
            })?;
        }
        let head = &mut bufs.head;
        head.clear();
        head.extend_from_slice(b"{\"time_s\":");
        serde_json::to_writer(&mut *head, &self.time_s)?;
        if let Some(f) = self.frame {
            head.extend_from_slice(b",\"frame\":");
            serde_json::to_writer(&mut *head, f)?;
        }
        head.extend_from_slice(b",\"aircraft\":[");
        let tail = &mut bufs.tail;
        tail.clear();
        tail.extend_from_slice(b"],\"skipped\":");
        serde_json::to_writer(&mut *tail, self.skipped)?;
        tail.extend_from_slice(b",\"alerts\":");
        serde_json::to_writer(&mut *tail, &Alerts(self))?;
        tail.extend_from_slice(b",\"status\":");
        serde_json::to_writer(&mut *tail, self.status)?;
        tail.extend_from_slice(b"}\n");
        let mut slices = Vec::with_capacity(2 * bufs.pieces.len() + 1);
        slices.push(IoSlice::new(&bufs.head));
        for (i, p) in bufs.pieces.iter().enumerate() {
            if i > 0 {
                slices.push(IoSlice::new(b","));
            }
            slices.push(IoSlice::new(p));
        }
        slices.push(IoSlice::new(&bufs.tail));
        write_all_vectored(w, &mut slices)?;
        w.flush()?;
        for p in &mut bufs.pieces {
            if p.capacity() > (1 << 20) && p.capacity() / 4 > p.len() {
                p.shrink_to(2 * p.len());
            }
        }
        Ok(())
    }

    /// The line's bytes (without its newline), as `serde_json::to_vec` writes them, with the
    /// aircraft serialized on `threads` threads.
    pub fn to_vec_threaded(&self, threads: usize) -> std::io::Result<Vec<u8>> {
        let mut out = Vec::new();
        self.write_line(threads, &mut LineBuffers::default(), &mut out)?;
        out.pop();
        Ok(out)
    }
}

/// `Write::write_all` for several slices: as few system calls as the writer allows (one
/// `writev` for a file), so a reader sees the line appear as at most a few writes.
fn write_all_vectored<W: Write + ?Sized>(
    w: &mut W,
    mut slices: &mut [IoSlice<'_>],
) -> std::io::Result<()> {
    IoSlice::advance_slices(&mut slices, 0);
    while !slices.is_empty() {
        match w.write_vectored(slices) {
            Ok(0) => {
                return Err(std::io::Error::new(
                    std::io::ErrorKind::WriteZero,
                    "failed to write a whole line",
                ))
            }
            Ok(k) => IoSlice::advance_slices(&mut slices, k),
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
            Err(e) => return Err(e),
        }
    }
    Ok(())
}

impl<'a, K, S> UpdateRecord<'a, K, S> {
    /// Aircraft `b`'s entry.
    fn forecast<'r>(&'r self, b: usize) -> Forecast<'r, 'a> {
        let a = &self.aircraft[b];
        Forecast {
            forecast: AircraftForecast {
                id: a.id,
                position: a.history.last(),
                b,
                predictions: self.predictions,
            },
            a,
        }
    }
}

/// Every forecast aircraft, with its callsign and velocity.
struct Forecasts<'r, 'a, K, S>(&'r UpdateRecord<'a, K, S>);

impl<K, S> Serialize for Forecasts<'_, '_, K, S> {
    fn serialize<Z: Serializer>(&self, z: Z) -> Result<Z::Ok, Z::Error> {
        let r = self.0;
        let mut seq = z.serialize_seq(Some(r.aircraft.len()))?;
        for b in 0..r.aircraft.len() {
            seq.serialize_element(&r.forecast(b))?;
        }
        seq.end()
    }
}

struct Forecast<'r, 'a> {
    forecast: AircraftForecast<'r>,
    a: &'r MapAircraft<'a>,
}

impl Forecast<'_, '_> {
    /// Appends the entry to `out`: the bytes of its [`Serialize`] impl, written by hand where
    /// the numbers are (most of a line's time, docs/SCALE.md).
    fn write(&self, out: &mut Vec<u8>, times: &StepTimes) -> serde_json::Result<()> {
        out.extend_from_slice(b"{\"id\":");
        serde_json::to_writer(&mut *out, self.forecast.id)?;
        out.extend_from_slice(b",\"position\":");
        serde_json::to_writer(&mut *out, &self.forecast.position)?;
        out.push(b',');
        self.forecast.write_modes(out, times);
        if let Some(f) = self.a.field {
            out.extend_from_slice(b",\"field\":");
            serde_json::to_writer(&mut *out, f)?;
        }
        out.extend_from_slice(b",\"callsign\":");
        serde_json::to_writer(&mut *out, &self.a.callsign)?;
        out.extend_from_slice(b",\"velocity\":");
        serde_json::to_writer(&mut *out, &self.a.velocity)?;
        out.push(b'}');
        Ok(())
    }
}

impl Serialize for Forecast<'_, '_> {
    fn serialize<Z: Serializer>(&self, z: Z) -> Result<Z::Ok, Z::Error> {
        let mut map = z.serialize_map(Some(5))?;
        self.forecast.serialize_fields(&mut map)?;
        if let Some(f) = self.a.field {
            map.serialize_entry("field", f)?;
        }
        map.serialize_entry("callsign", &self.a.callsign)?;
        map.serialize_entry("velocity", &self.a.velocity)?;
        map.end()
    }
}

struct Alerts<'r, 'a, K, S>(&'r UpdateRecord<'a, K, S>);

impl<K, S> Serialize for Alerts<'_, '_, K, S> {
    fn serialize<Z: Serializer>(&self, z: Z) -> Result<Z::Ok, Z::Error> {
        let r = self.0;
        let mut seq = z.serialize_seq(Some(r.alerts.len()))?;
        for (i, al) in r.alerts.iter().enumerate() {
            let (lat, lon, alt_ft) = r.proj.to_geodetic(al.likely.place_km);
            let (a, b) = (&r.aircraft[al.a], &r.aircraft[al.b]);
            seq.serialize_element(&AlertRecord {
                ids: [a.id, b.id],
                fields: super::geojson::fields_of(a, b),
                callsigns: [a.callsign, b.callsign],
                probability: al.probability,
                per_step: &al.per_step,
                first_loss_s: al.likely.first_loss_s,
                place: Place {
                    lat,
                    lon,
                    alt_m: alt_ft * FT_KM * 1000.0,
                    scene_km: al.likely.place_km,
                },
                modes: al.likely.modes,
                modes_probability: al.likely.probability,
                earliest_loss_s: al.earliest.first_loss_s,
                inside_now: al.inside_now,
                tier: r.tiers.and_then(|t| t.get(i)),
            })?;
        }
        seq.end()
    }
}

#[derive(Serialize)]
struct AlertRecord<'a> {
    ids: [&'a str; 2],
    #[serde(skip_serializing_if = "Option::is_none")]
    fields: Option<[&'a str; 2]>,
    callsigns: [Option<&'a str>; 2],
    probability: f64,
    per_step: &'a [f64],
    first_loss_s: f64,
    place: Place,
    modes: [usize; 2],
    modes_probability: f64,
    earliest_loss_s: f64,
    /// Inside the volume now: no loss to come (the first loss "in 0 s" is now).
    inside_now: bool,
    #[serde(skip_serializing_if = "Option::is_none")]
    tier: Option<&'a Tier>,
}

#[derive(Serialize)]
struct Place {
    lat: f64,
    lon: f64,
    alt_m: f64,
    scene_km: [f64; 3],
}

/// The most bytes one forecast aircraft adds to a line with `modes` trajectories of `fut_len`
/// points: every number at its longest (an f32 in shortest form is at most 15 characters, an
/// f64 velocity 24), a callsign of at most 8 characters (the parsers refuse longer ones).
pub fn max_aircraft_bytes(modes: usize, fut_len: usize) -> usize {
    250 + modes * (50 + fut_len * (4 * 16 + 3))
}

/// The most bytes one alert adds to a line with `fut_len` forecast steps.
pub fn max_alert_bytes(fut_len: usize) -> usize {
    700 + fut_len * 25
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::data::report::Velocity;
    use crate::{Config, Scene};

    /// The longest shortest-form f32s and f64s there are, at every number the record writes.
    #[test]
    fn a_line_stays_within_its_stated_bound_whatever_the_numbers() {
        let c = Config::default();
        let worst32 = -1.1754944e-38_f32; // 15 characters
        let n = 3;
        let p = Predictions {
            modes: c.modes,
            fut_len: c.fut_len,
            fut_dt_s: c.fut_dt_s,
            positions: vec![[worst32; 3]; n * c.modes * c.fut_len],
            probabilities: vec![worst32; n * c.modes],
        };
        let history = vec![[worst32; 3]; c.hist_len];
        let v = Some(Velocity {
            ground_speed_kt: Some(-1.2345678901234567e-300),
            track_deg: Some(-1.2345678901234567e-300),
            vertical_rate_fpm: Some(-1.2345678901234567e-300),
        });
        let ids: Vec<String> = (0..n).map(|i| format!("a{i:05x}")).collect();
        let map: Vec<MapAircraft> = ids
            .iter()
            .map(|id| MapAircraft {
                id,
                callsign: Some("WWWWWWWW"),
                velocity: v,
                history: &history,
                field: None,
            })
            .collect();
        let alert = Alert {
            a: 0,
            b: 1,
            probability: -1.2345678901234567e-300,
            per_step: vec![-1.2345678901234567e-300; c.fut_len],
            cumulative: vec![-1.2345678901234567e-300; c.fut_len],
            step_s: c.fut_dt_s,
            earliest: crate::conflict::ModePair {
                modes: [c.modes - 1; 2],
                probability: -1.2345678901234567e-300,
                first_loss_s: -1.2345678901234567e-300,
                place_km: [worst32 as f64; 3],
            },
            likely: crate::conflict::ModePair {
                modes: [c.modes - 1; 2],
                probability: -1.2345678901234567e-300,
                first_loss_s: -1.2345678901234567e-300,
                place_km: [worst32 as f64; 3],
            },
            inside_now: true,
        };
        let proj = Projection::new(&Scene::kbtp());
        let (none, two) = (Predictions::empty(&c), [alert.clone(), alert]);
        let record = |time_s, aircraft, predictions, alerts| UpdateRecord {
            time_s,
            proj: &proj,
            aircraft,
            predictions,
            skipped: &(),
            alerts,
            tiers: None,
            status: &(),
            frame: None,
        };
        let empty = record(0.0, &[], &none, &[]);
        let full = record(-1.2345678901234567e-300, &map, &p, &two);
        let (e, f) = (
            serde_json::to_string(&empty).unwrap().len(),
            serde_json::to_string(&full).unwrap().len(),
        );
        let bound = n * max_aircraft_bytes(c.modes, c.fut_len) + 2 * max_alert_bytes(c.fut_len);
        assert!(f - e <= bound, "{} bytes over a bound of {bound}", f - e);
        // And the bound is not loose by more than a third: it says something.
        assert!(3 * (f - e) >= 2 * bound, "{} bytes, bound {bound}", f - e);
    }

    /// Ids, histories, forecasts and alerts of one random update.
    pub(crate) type RandomUpdate = (Vec<String>, Vec<Vec<[f32; 3]>>, Predictions, Vec<Alert>);

    /// Random realistic forecasts: positions within 30 km, probabilities that sum to one,
    /// velocities and callsigns on some aircraft, alerts between random pairs.
    pub(crate) fn random_update(rng: &mut crate::rng::Rng, n: usize, c: &Config) -> RandomUpdate {
        let ids: Vec<String> = (0..n)
            .map(|i| format!("{:06x}", 0xa00000 + i * 37))
            .collect();
        let histories: Vec<Vec<[f32; 3]>> = (0..n)
            .map(|_| {
                (0..c.hist_len)
                    .map(|_| {
                        [
                            rng.range(-30.0, 30.0) as f32,
                            rng.range(-30.0, 30.0) as f32,
                            rng.range(0.1, 3.0) as f32,
                        ]
                    })
                    .collect()
            })
            .collect();
        let mut probabilities = Vec::new();
        for _ in 0..n {
            let raw: Vec<f64> = (0..c.modes).map(|_| rng.range(0.01, 1.0)).collect();
            let sum: f64 = raw.iter().sum();
            probabilities.extend(raw.iter().map(|p| (p / sum) as f32));
        }
        let positions = (0..n * c.modes * c.fut_len)
            .map(|_| {
                [
                    rng.range(-30.0, 30.0) as f32,
                    rng.range(-30.0, 30.0) as f32,
                    rng.range(0.1, 3.0) as f32,
                ]
            })
            .collect();
        let p = Predictions {
            modes: c.modes,
            fut_len: c.fut_len,
            fut_dt_s: c.fut_dt_s,
            positions,
            probabilities,
        };
        let pair = |rng: &mut crate::rng::Rng| crate::conflict::ModePair {
            modes: [rng.below(c.modes), rng.below(c.modes)],
            probability: rng.uniform(),
            first_loss_s: rng.range(10.0, 120.0),
            place_km: [
                rng.range(-9.0, 9.0),
                rng.range(-9.0, 9.0),
                rng.range(0.2, 1.0),
            ],
        };
        let alerts = (0..n / 2)
            .map(|i| Alert {
                a: i,
                b: n - 1 - i,
                probability: rng.uniform(),
                per_step: (0..c.fut_len).map(|_| rng.uniform()).collect(),
                cumulative: (0..c.fut_len).map(|_| rng.uniform()).collect(),
                step_s: c.fut_dt_s,
                earliest: pair(rng),
                likely: pair(rng),
                inside_now: rng.chance(0.5),
            })
            .collect();
        (ids, histories, p, alerts)
    }

    /// Two JSON documents alike, numbers compared as the f32s or f64s they stand for (the tree
    /// this writer replaced printed an f32 widened to f64, `0.10000000149011612`; the typed
    /// writer prints it as `0.1`).
    pub(crate) fn same_json(a: &serde_json::Value, b: &serde_json::Value, at: &str) {
        use serde_json::Value::*;
        match (a, b) {
            (Number(x), Number(y)) => {
                let (x, y) = (x.as_f64().unwrap(), y.as_f64().unwrap());
                assert!(x == y || x as f32 == y as f32, "{at}: {x} against {y}");
            }
            (Array(x), Array(y)) => {
                assert_eq!(x.len(), y.len(), "{at}: lengths");
                for (i, (x, y)) in x.iter().zip(y).enumerate() {
                    same_json(x, y, &format!("{at}[{i}]"));
                }
            }
            (Object(x), Object(y)) => {
                let keys = |m: &serde_json::Map<std::string::String, serde_json::Value>| {
                    m.keys().cloned().collect::<Vec<_>>()
                };
                let (mut kx, mut ky) = (keys(x), keys(y));
                kx.sort();
                ky.sort();
                assert_eq!(kx, ky, "{at}: keys");
                for (k, v) in x {
                    same_json(v, &y[k], &format!("{at}.{k}"));
                }
            }
            _ => assert_eq!(a, b, "{at}"),
        }
    }

    /// The tree the typed writer replaced (serde_json::Value built with `json!`), kept as the
    /// oracle of what each line says.
    fn tree(
        time_s: f64,
        proj: &Projection,
        aircraft: &[MapAircraft],
        predictions: &Predictions,
        alerts: &[Alert],
        tiers: &[Tier],
    ) -> serde_json::Value {
        use serde_json::json;
        let short = |v: f32| -> f64 { v.to_string().parse().unwrap() };
        let forecasts: Vec<serde_json::Value> = aircraft
            .iter()
            .enumerate()
            .map(|(b, a)| {
                let modes: Vec<serde_json::Value> = predictions
                    .ranked(b)
                    .into_iter()
                    .map(|m| {
                        let points: Vec<serde_json::Value> = predictions
                            .trajectory(b, m)
                            .iter()
                            .enumerate()
                            .map(|(j, p)| {
                                json!([predictions.time_s(j), short(p[0]), short(p[1]), short(p[2])])
                            })
                            .collect();
                        json!({"mode": m, "probability": short(predictions.probability(b, m)), "points": points})
                    })
                    .collect();
                json!({"id": a.id, "position": a.history.last(), "modes": modes,
                       "callsign": a.callsign, "velocity": a.velocity})
            })
            .collect();
        let alerts: Vec<serde_json::Value> = alerts
            .iter()
            .zip(tiers)
            .map(|(al, tier)| {
                let (lat, lon, alt_ft) = proj.to_geodetic(al.likely.place_km);
                json!({
                    "ids": [aircraft[al.a].id, aircraft[al.b].id],
                    "callsigns": [aircraft[al.a].callsign, aircraft[al.b].callsign],
                    "probability": al.probability,
                    "per_step": al.per_step,
                    "first_loss_s": al.likely.first_loss_s,
                    "place": {"lat": lat, "lon": lon, "alt_m": alt_ft * FT_KM * 1000.0, "scene_km": al.likely.place_km},
                    "modes": al.likely.modes,
                    "modes_probability": al.likely.probability,
                    "earliest_loss_s": al.earliest.first_loss_s,
                    "inside_now": al.inside_now,
                    "tier": tier,
                })
            })
            .collect();
        json!({"time_s": time_s, "aircraft": forecasts, "skipped": [], "alerts": alerts, "status": {}})
    }

    /// The typed line says what the tree said, number for number, at several sizes.
    #[test]
    fn the_typed_line_says_what_the_json_tree_said() {
        let c = Config::default();
        let proj = Projection::new(&Scene::kbtp());
        let mut rng = crate::rng::Rng::new(crate::rng::Rng::new(7).next_u64());
        // Buffers reused from line to line, a long line before a short one among them.
        let mut bufs = LineBuffers::default();
        for n in [0, 1, 3, 1100, 17] {
            let (ids, histories, mut p, alerts) = random_update(&mut rng, n, &c);
            if n == 3 {
                // Written as serde_json writes it (the watch drops such aircraft before).
                p.positions[4][1] = f32::NAN;
                p.probabilities[2] = f32::INFINITY;
            }
            let velocity = Velocity {
                ground_speed_kt: Some(91.5),
                track_deg: Some(271.25),
                vertical_rate_fpm: None,
            };
            let map: Vec<MapAircraft> = (0..n)
                .map(|i| MapAircraft {
                    id: &ids[i],
                    callsign: (i % 2 == 0).then_some("N123AB"),
                    velocity: (i % 3 == 0).then_some(velocity),
                    history: &histories[i],
                    field: None,
                })
                .collect();
            let tiers: Vec<Tier> = (0..alerts.len())
                .map(|i| [Tier::Caution, Tier::Warning][i % 2])
                .collect();
            let empty: [crate::data::Skipped; 0] = [];
            let record = UpdateRecord {
                time_s: 1_781_000_000.5,
                proj: &proj,
                aircraft: &map,
                predictions: &p,
                skipped: &empty,
                alerts: &alerts,
                tiers: Some(&tiers),
                status: &serde_json::json!({}),
                frame: None,
            };
            let line = serde_json::to_string(&record).unwrap();
            assert!(!line.contains('\n'));
            // Split over threads, with and without the region's frame: the same bytes.
            let scene = Scene::kbtp();
            let framed = UpdateRecord {
                frame: Some(&scene),
                ..record
            };
            let framed_line = serde_json::to_string(&framed).unwrap();
            assert!(framed_line.contains(r#","frame":{"name":"KBTP""#));
            // Aircraft of a region name their fields (one name that needs escaping).
            let named: Vec<MapAircraft> = (0..n)
                .map(|i| MapAircraft {
                    field: (i % 4 != 1).then_some(["EDFE", "K\"B\\TP"][i % 2]),
                    ..map[i]
                })
                .collect();
            let named = UpdateRecord {
                aircraft: &named,
                ..framed
            };
            let named_line = serde_json::to_string(&named).unwrap();
            for threads in [1, 2, 3, 16, 64] {
                for (r, l) in [
                    (&record, &line),
                    (&framed, &framed_line),
                    (&named, &named_line),
                ] {
                    let split = String::from_utf8(r.to_vec_threaded(threads).unwrap()).unwrap();
                    assert!(split == *l, "n={n}, {threads} threads");
                    let mut reused = Vec::new();
                    r.write_line(threads, &mut bufs, &mut reused).unwrap();
                    assert!(
                        reused == format!("{l}\n").into_bytes(),
                        "n={n}, {threads} threads, reused"
                    );
                }
            }
            let typed: serde_json::Value = serde_json::from_str(&line).unwrap();
            same_json(
                &typed,
                &tree(1_781_000_000.5, &proj, &map, &p, &alerts, &tiers),
                &format!("n={n}"),
            );
        }
    }
}
