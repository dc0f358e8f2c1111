//! The forecasts an alert system without a model makes, from the same histories as the model:
//! a **straight line** (the velocity of the last seconds held, as the open receivers' conflict
//! displays draw it) and a **constant turn** (turn rate, speed and climb rate held). One mode
//! each, probability 1, so the probe's alert is a yes or a no.

use crate::forecast::{History, Predictions};

/// Which kinematic forecast.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Kinematic {
    StraightLine,
    ConstantTurn,
}

impl Kinematic {
    pub fn name(self) -> &'static str {
        match self {
            Kinematic::StraightLine => "straight line",
            Kinematic::ConstantTurn => "constant turn",
        }
    }
}

/// The velocity is taken over the last this many seconds of history (or its whole length).
pub const VELOCITY_WINDOW_S: f64 = 5.0;
/// The turn rate a constant-turn forecast holds at most, rad/s (30°/s: a glider circling in a
/// thermal turns at 15-25°/s; more is noise on a slow track).
pub const MAX_TURN_RAD_S: f64 = std::f64::consts::FRAC_PI_6;

/// Forecasts of `kind` for every history (`hist_dt_s` apart), `steps` steps `fut_dt_s` apart.
pub fn forecast(
    kind: Kinematic,
    histories: &[History],
    hist_dt_s: f64,
    fut_dt_s: f64,
    steps: usize,
) -> Predictions {
    let mut p = Predictions {
        modes: 1,
        fut_len: steps,
        fut_dt_s,
        positions: Vec::with_capacity(histories.len() * steps),
        probabilities: vec![1.0; histories.len()],
    };
    for h in histories {
        let pts: Vec<[f64; 3]> = h.points.iter().map(|q| q.map(f64::from)).collect();
        let m = motion(kind, &pts, hist_dt_s);
        for j in 1..=steps {
            p.positions
                .push(m.at(j as f64 * fut_dt_s).map(|v| v as f32));
        }
    }
    p
}

/// A track's state now and what is held.
struct Motion {
    now: [f64; 3],
    /// Horizontal speed, km/s, and heading from +x towards +y, rad.
    speed: f64,
    heading: f64,
    /// rad/s (0 for a straight line).
    turn: f64,
    /// km/s.
    climb: f64,
}

impl Motion {
    fn at(&self, t: f64) -> [f64; 3] {
        let (x, y) = if self.turn.abs() < 1e-6 {
            (
                self.speed * t * self.heading.cos(),
                self.speed * t * self.heading.sin(),
            )
        } else {
            let r = self.speed / self.turn;
            let h1 = self.heading + self.turn * t;
            (
                r * (h1.sin() - self.heading.sin()),
                r * (self.heading.cos() - h1.cos()),
            )
        };
        [
            self.now[0] + x,
            self.now[1] + y,
            self.now[2] + self.climb * t,
        ]
    }
}

fn motion(kind: Kinematic, p: &[[f64; 3]], dt: f64) -> Motion {
    let n = p.len();
    let now = p[n - 1];
    if n < 2 || dt <= 0.0 {
        return Motion {
            now,
            speed: 0.0,
            heading: 0.0,
            turn: 0.0,
            climb: 0.0,
        };
    }
    let m = ((VELOCITY_WINDOW_S / dt).round() as usize).clamp(1, n - 1);
    let span = m as f64 * dt;
    let from = p[n - 1 - m];
    let (vx, vy) = ((now[0] - from[0]) / span, (now[1] - from[1]) / span);
    let climb = (now[2] - from[2]) / span;
    let turn = match kind {
        Kinematic::StraightLine => 0.0,
        Kinematic::ConstantTurn => turn_rate(&p[n - 1 - m..], dt),
    };
    // On an arc the chord is shorter than the path: 2 sin(a/2) / a of it for a turn of a.
    let half = (turn * span / 2.0).abs();
    let arc = if half > 1e-6 { half / half.sin() } else { 1.0 };
    let speed = vx.hypot(vy) * arc;
    // The heading of the chord over the window lags the heading now by half the turn it saw.
    let heading = vy.atan2(vx) + turn * span / 2.0;
    Motion {
        now,
        speed,
        heading,
        turn,
        climb,
    }
}

/// The mean change of heading between consecutive history steps, rad/s, within
/// ±[`MAX_TURN_RAD_S`]; 0 where the track is too slow for a heading.
fn turn_rate(p: &[[f64; 3]], dt: f64) -> f64 {
    let headings: Vec<Option<f64>> = p
        .windows(2)
        .map(|w| {
            let (dx, dy) = (w[1][0] - w[0][0], w[1][1] - w[0][1]);
            // Below 5 m/s a 10 m position error swings the heading by over 90°.
            (dx.hypot(dy) > 0.005 * dt).then(|| dy.atan2(dx))
        })
        .collect();
    let mut sum = 0.0;
    let mut count = 0usize;
    for w in headings.windows(2) {
        if let [Some(a), Some(b)] = w {
            let mut d = b - a;
            while d > std::f64::consts::PI {
                d -= std::f64::consts::TAU;
            }
            while d < -std::f64::consts::PI {
                d += std::f64::consts::TAU;
            }
            sum += d;
            count += 1;
        }
    }
    if count == 0 {
        return 0.0;
    }
    (sum / count as f64 / dt).clamp(-MAX_TURN_RAD_S, MAX_TURN_RAD_S)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn circle(turn: f64, speed: f64, n: usize) -> History {
        // Heading 0.3 rad at the last point, turning at `turn` rad/s.
        let r = speed / turn;
        let pts = (0..n)
            .map(|i| {
                let t = i as f64 - (n - 1) as f64;
                let h = 0.3 + turn * t;
                // Centre chosen so that the last point is (1, 2).
                let c = [1.0 - r * 0.3f64.sin(), 2.0 + r * 0.3f64.cos()];
                [
                    (c[0] + r * h.sin()) as f32,
                    (c[1] - r * h.cos()) as f32,
                    (0.9 + 0.002 * t) as f32,
                ]
            })
            .collect();
        History::new(pts)
    }

    #[test]
    fn a_constant_turn_forecast_stays_on_the_circle_and_a_straight_line_is_straight() {
        let (turn, speed) = (0.1, 0.05);
        let h = circle(turn, speed, 11);
        let p = forecast(
            Kinematic::ConstantTurn,
            std::slice::from_ref(&h),
            1.0,
            10.0,
            12,
        );
        let r = speed / turn;
        let c = [1.0 - r * 0.3f64.sin(), 2.0 + r * 0.3f64.cos()];
        for (j, q) in p.positions.iter().enumerate() {
            let d = (f64::from(q[0]) - c[0]).hypot(f64::from(q[1]) - c[1]);
            assert!(
                (d - r).abs() < 2e-3,
                "step {j}: {d} from the centre, radius {r}"
            );
            let t = 10.0 * (j + 1) as f64;
            assert!((f64::from(q[2]) - (0.9 + 0.002 * t)).abs() < 1e-4);
        }
        let s = forecast(Kinematic::StraightLine, &[h], 1.0, 10.0, 12);
        // Straight: every step the same displacement.
        let d = |a: [f32; 3], b: [f32; 3]| [0, 1, 2].map(|c| f64::from(b[c] - a[c]));
        let d0 = d(s.positions[0], s.positions[1]);
        for w in s.positions.windows(2).skip(1) {
            let dj = d(w[0], w[1]);
            for c in 0..3 {
                assert!((dj[c] - d0[c]).abs() < 1e-4, "{dj:?} against {d0:?}");
            }
        }
        // Its speed is the chord's over 5 s: a little below the speed on the circle.
        let v = d0[0].hypot(d0[1]) / 10.0;
        assert!(v < speed && v > 0.95 * speed, "{v}");
    }

    #[test]
    fn a_standing_track_forecasts_standing_still() {
        let h = History::new(vec![[0.5, -0.2, 0.4]; 11]);
        for k in [Kinematic::StraightLine, Kinematic::ConstantTurn] {
            let p = forecast(k, std::slice::from_ref(&h), 1.0, 10.0, 6);
            assert_eq!(p.len(), 1);
            assert!(p.positions.iter().all(|q| *q == [0.5, -0.2, 0.4]));
        }
    }
}
