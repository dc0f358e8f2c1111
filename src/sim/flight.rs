//! Point-mass flight dynamics with smooth controls, and waypoint guidance.
//!
//! State: position (km), heading ψ, airspeed v, bank φ, vertical speed w. Each second:
//!
//! - the commanded bank is proportional to the heading error to the next waypoint, limited to
//!   min(max bank, the bank of the pilot's turn rate): φ_c = atan(ω_p·v/g), about standard rate;
//! - φ, v and w move towards their commands at a limited rate (roll 6°/s, 1 kt/s, 0.4 m/s²), so
//!   turn and climb rates change gradually;
//! - ψ̇ = g·tan φ / v (a coordinated turn of radius v²/(g·tan φ));
//! - the ground velocity is the air velocity plus the wind.
//!
//! Waypoints are flown by: the turn towards the following leg starts R·tan(Δ/2) before the point
//! (a fly-by turn of radius R through the angle Δ). Vertical guidance either holds a target
//! altitude (climb or descend at the pilot's rates) or, on an approach leg, descends so as to
//! reach the waypoint's altitude when it reaches the point.
//!
//! Two legs end at an altitude rather than at a point: a **tow** (aerotow or winch launch) climbs
//! at the waypoint's `lift` and speed with a bank of at most [`TOW_BANK`] whoever flies it, so a
//! towplane and its glider flying the same tow waypoints fly the same path; a **thermal** is
//! flown to its entry point, then circled at the glider's thermalling bank, climbing at the
//! thermal's `lift` less the glider's sink, drifting with the wind, up to the waypoint's
//! altitude. A glider ([`Glider`]) never climbs otherwise: off tow and out of thermals it sinks
//! at least as its polar says, faster with airbrakes down to the pilot's descent rate.

use crate::sim::airport::Runway;
use crate::sim::pilot::{Pilot, KT_KM_S};

/// Gravity, km/s².
const G_KM_S2: f64 = 0.00981;
const ROLL_RATE: f64 = 6.0 * std::f64::consts::PI / 180.0;
const ACCEL_KM_S2: f64 = KT_KM_S;
const VZ_ACCEL_KM_S2: f64 = 0.0004;
/// The largest bank on tow, rad: gentle, so the glider can follow (handbooks: 15-20°).
pub const TOW_BANK: f64 = 20.0 * std::f64::consts::PI / 180.0;
/// A tow or thermal leg is over this close below its altitude, km.
const LEVEL_OFF_KM: f64 = 0.005;

/// What a leg is, for sequencing and for what happens at its end.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Leg {
    /// Ground roll of a touch-and-go, to the lift-off point.
    Roll,
    Upwind,
    Crosswind,
    Downwind,
    Base,
    /// Ends at the touchdown point.
    Final,
    /// Arriving, departing or crossing outside the pattern.
    Enroute,
    /// Climbing on tow (behind a towplane, or on a winch cable) up to the waypoint's altitude.
    Tow,
    /// Circling in a thermal from the waypoint up to its altitude.
    Thermal,
}

/// A point to fly to, with the altitude, speed and leg that lead to it.
#[derive(Clone, Debug)]
pub struct Waypoint {
    pub p: [f64; 2],
    pub z: f64,
    pub speed: f64,
    pub leg: Leg,
    /// Descend (or climb) so as to arrive at `z` at the point, instead of at the pilot's rate.
    pub arrive: bool,
    /// Climb rate of a tow, or the rising air of a thermal, km/s (0 on other legs).
    pub lift: f64,
}

/// A glider's still-air sink rate against airspeed: a parabola through its minimum.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Polar {
    /// Speed of minimum sink, km/s.
    pub min_sink_speed: f64,
    /// Minimum sink, km/s.
    pub min_sink: f64,
    /// Curvature, 1/(km/s): sink = min_sink + k·(v − min_sink_speed)².
    pub k: f64,
}

impl Polar {
    /// Sink rate at airspeed `v` (km/s), km/s.
    pub fn sink(&self, v: f64) -> f64 {
        self.min_sink + self.k * (v - self.min_sink_speed).powi(2)
    }
}

/// What makes an aircraft a glider.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Glider {
    pub polar: Polar,
    /// Bank while circling in a thermal, rad; its sign is the direction of the circle.
    pub thermal_bank: f64,
}

/// One simulated aircraft.
#[derive(Clone, Debug)]
pub struct Aircraft {
    pub id: u64,
    pub pos: [f64; 3],
    pub heading: f64,
    pub speed: f64,
    pub bank: f64,
    pub vz: f64,
    pub route: Vec<Waypoint>,
    pub next: usize,
    pub pilot: Pilot,
    pub runway: Runway,
    /// Flies the traffic pattern (takes part in sequencing).
    pub in_pattern: bool,
    /// Has been inside the recording area.
    pub entered: bool,
    /// Landed or left: to be removed.
    pub done: bool,
    /// Downwind extended so far while waiting for traffic ahead, km.
    pub extension: f64,
    /// A glider: no engine (see the module's notes).
    pub glider: Option<Glider>,
    /// Circling in the thermal of the current waypoint.
    pub circling: bool,
    /// Distant traffic of a wide coverage ([`crate::sim::coverage`]), not the field's own.
    pub distant: bool,
    /// Has gone around once (no second go-around is drawn for it).
    pub went_around: bool,
}

fn wrap(a: f64) -> f64 {
    let t = std::f64::consts::TAU;
    (a + std::f64::consts::PI).rem_euclid(t) - std::f64::consts::PI
}

/// Which way an aircraft that only comes or goes flies (helicopters, instrument traffic).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Direction {
    Arrival,
    Departure,
}

impl Aircraft {
    /// A powered aircraft at `pos` on `heading` (rad) at `speed` (km/s), level and wings level,
    /// about to fly `route`; `in_pattern` if it takes part in the circuit's sequencing.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        id: u64,
        pos: [f64; 3],
        heading: f64,
        speed: f64,
        route: Vec<Waypoint>,
        pilot: Pilot,
        runway: Runway,
        in_pattern: bool,
    ) -> Aircraft {
        Aircraft {
            id,
            pos,
            heading,
            speed,
            bank: 0.0,
            vz: 0.0,
            route,
            next: 0,
            pilot,
            runway,
            in_pattern,
            entered: false,
            done: false,
            extension: 0.0,
            glider: None,
            circling: false,
            went_around: false,
            distant: false,
        }
    }

    /// The leg being flown (towards `route[next]`).
    pub fn leg(&self) -> Leg {
        self.route.get(self.next).map_or(Leg::Enroute, |w| w.leg)
    }

    /// The largest bank this pilot uses at the current speed (on tow: [`TOW_BANK`]).
    fn bank_limit(&self) -> f64 {
        if self.leg() == Leg::Tow {
            return TOW_BANK;
        }
        (self.pilot.turn_rate * self.speed / G_KM_S2)
            .atan()
            .min(self.pilot.max_bank)
    }

    /// Advances one second. `wind` is the air-mass velocity (km/s); `slow` asks for the pilot's
    /// slowest speed (traffic close ahead); `extend` keeps the aircraft on downwind.
    pub fn step(&mut self, wind: [f64; 2], slow: bool, extend: bool) {
        let dt = 1.0;
        let Some(wp) = self.route.get(self.next).cloned() else {
            self.done = true;
            return;
        };
        if extend && wp.leg == Leg::Downwind && self.extension < 3.0 {
            // Push the base turn out along the downwind track.
            let d = self.runway.dir();
            let step = self.speed * dt;
            self.route[self.next].p[0] -= d[0] * step;
            self.route[self.next].p[1] -= d[1] * step;
            if let Some(b) = self.route.get_mut(self.next + 1) {
                b.p[0] -= d[0] * step;
                b.p[1] -= d[1] * step;
            }
            self.extension += step;
        }
        let wp = &self.route[self.next];
        let (dx, dy) = (wp.p[0] - self.pos[0], wp.p[1] - self.pos[1]);
        let dist = dx.hypot(dy);
        let on_ground = wp.leg == Leg::Roll;
        let tow = wp.leg == Leg::Tow;
        if wp.leg == Leg::Thermal && dist < 0.3 {
            self.circling = true;
        }
        // Lateral: bank towards the waypoint, or round the thermal.
        let err = wrap(dy.atan2(dx) - self.heading);
        let lim = self.bank_limit();
        let bank_cmd = match (on_ground, self.circling, self.glider) {
            (true, _, _) => 0.0,
            (false, true, Some(g)) => g.thermal_bank,
            _ => (err / 0.25 * lim).clamp(-lim, lim),
        };
        self.bank += (bank_cmd - self.bank).clamp(-ROLL_RATE * dt, ROLL_RATE * dt);
        if on_ground {
            self.heading += err.clamp(-0.02, 0.02);
        }
        self.heading = wrap(self.heading + G_KM_S2 * self.bank.tan() / self.speed * dt);
        // Speed.
        let target = if slow {
            self.pilot.approach.max(wp.speed.min(self.pilot.approach))
        } else {
            wp.speed
        };
        self.speed += (target - self.speed).clamp(-ACCEL_KM_S2 * dt, ACCEL_KM_S2 * dt);
        // Vertical.
        let dz = wp.z - self.pos[2];
        let sink = self.glider.map_or(0.0, |g| g.polar.sink(self.speed));
        let vz_cmd = if on_ground {
            0.0
        } else if tow {
            // The tow's climb, the same for the towplane and the glider behind it.
            if dz > 0.0 {
                wp.lift
            } else {
                0.0
            }
        } else if self.circling {
            wp.lift - sink
        } else {
            let v = if wp.arrive {
                dz / (dist / self.speed).max(1.0)
            } else {
                dz / 12.0
            }
            .clamp(-self.pilot.descent, self.pilot.climb);
            // Without an engine there is no climbing, only sinking at least as the polar says.
            if self.glider.is_some() {
                v.min(-sink)
            } else {
                v
            }
        };
        self.vz += (vz_cmd - self.vz).clamp(-VZ_ACCEL_KM_S2 * dt, VZ_ACCEL_KM_S2 * dt);
        // Move.
        let (s, c) = self.heading.sin_cos();
        self.pos[0] += (self.speed * c + wind[0]) * dt;
        self.pos[1] += (self.speed * s + wind[1]) * dt;
        let ground = self.runway.elevation_km;
        self.pos[2] = (self.pos[2] + self.vz * dt).max(ground);
        if self.pos[2] <= ground {
            self.vz = self.vz.max(0.0);
        }
        self.advance_waypoint();
    }

    /// Switches to the next waypoint at the start of the fly-by turn (or once past the point);
    /// a tow or a thermal ends at its altitude (a tow at its last waypoint's).
    fn advance_waypoint(&mut self) {
        let wp = &self.route[self.next];
        if matches!(wp.leg, Leg::Tow | Leg::Thermal) && self.pos[2] >= wp.z - LEVEL_OFF_KM {
            let leg = wp.leg;
            self.circling = false;
            self.next += 1;
            // Released: the rest of the tow's waypoints are not flown.
            while leg == Leg::Tow && self.route.get(self.next).is_some_and(|w| w.leg == Leg::Tow) {
                self.next += 1;
            }
            if self.next >= self.route.len() {
                self.done = true;
            }
            return;
        }
        if wp.leg == Leg::Thermal {
            return;
        }
        let (dx, dy) = (wp.p[0] - self.pos[0], wp.p[1] - self.pos[1]);
        let dist = dx.hypot(dy);
        let (s, c) = self.heading.sin_cos();
        let passed = dx * c + dy * s < 0.0 && dist < 0.6;
        let lead = match self.route.get(self.next + 1) {
            Some(n) if wp.leg != Leg::Final && n.leg != Leg::Roll => {
                let turn = wrap((n.p[1] - wp.p[1]).atan2(n.p[0] - wp.p[0]) - dy.atan2(dx)).abs();
                let r = self.speed * self.speed / (G_KM_S2 * self.bank_limit().tan());
                (r * (turn / 2.0).tan()).min(1.5)
            }
            _ => 0.0,
        };
        if dist < lead.max(0.05) || passed {
            let landed = wp.leg == Leg::Final && self.route.get(self.next + 1).is_none();
            self.next += 1;
            if landed || self.next >= self.route.len() {
                self.done = true;
            }
        }
    }
}
