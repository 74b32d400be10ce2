//! The nominal 24-slot GPS constellation as broadcast ephemerides, so the simulator and the demo
//! need no recorded data.
//!
//! Slots: GPS SPS Performance Standard, 5th ed. (2020), Table 3.1-1 "Reference Orbit Slot
//! Assignments as of the Defined Epoch" (unchanged since the 2001 and 2008 editions): RAAN and
//! argument of latitude of each slot at 0000Z, 1 July 1993, Greenwich hour angle 18h36m14.4s,
//! circular orbits (e 0.00–0.02) at 55° inclination.
//!
//! Propagation to the scenario's epoch keeps what the Control Segment maintains, the ground track
//! (SPS PS §3.1, "Groundtrack Equatorial Crossing ±2°"):
//! - the node regresses at the J2 rate Ω̇ = −(3/2) n J2 (R/a)² cos i (Vallado, *Fundamentals of
//!   Astrodynamics*, 4th ed., eq. 9-41, e = 0);
//! - each satellite makes exactly two revolutions while the Earth turns once relative to the node,
//!   so its argument of latitude advances at n_u = 2(ω_E − Ω̇) and the semi-major axis follows from
//!   n_u by Kepler's third law (26 559.86 km, inside the table's 26 559.7 ± 50 km).
//!
//! The orbit is then an exact Keplerian ephemeris (e = 0, ω = 0, no harmonic corrections) whose
//! Table 20-IV evaluation *is* the truth: the simulator and RTKLIB see the same orbit.

use super::ephemeris::Ephemeris;
use super::{MU, OMEGA_E};
use crate::geodesy::gpstime::days_from_civil;
use crate::sim::rng::Rng;

/// (slot, RAAN deg, argument of latitude deg) at the epoch, SPS PS 2020 Table 3.1-1.
/// PRN = row number + 1 (the assignment of PRNs to slots is the simulator's).
pub(crate) const SLOTS: [(&str, f64, f64); 24] = [
    ("A1", 272.847, 268.126),
    ("A2", 272.847, 161.786),
    ("A3", 272.847, 11.676),
    ("A4", 272.847, 41.806),
    ("B1", 332.847, 80.956),
    ("B2", 332.847, 173.336),
    ("B3", 332.847, 309.976),
    ("B4", 332.847, 204.376),
    ("C1", 32.847, 111.876),
    ("C2", 32.847, 11.796),
    ("C3", 32.847, 339.666),
    ("C4", 32.847, 241.556),
    ("D1", 92.847, 135.226),
    ("D2", 92.847, 265.446),
    ("D3", 92.847, 35.156),
    ("D4", 92.847, 167.356),
    ("E1", 152.847, 197.046),
    ("E2", 152.847, 302.596),
    ("E3", 152.847, 66.066),
    ("E4", 152.847, 333.686),
    ("F1", 212.847, 238.886),
    ("F2", 212.847, 345.226),
    ("F3", 212.847, 105.206),
    ("F4", 212.847, 135.346),
];

const INCLINATION_DEG: f64 = 55.0;
/// Greenwich hour angle at the epoch: 18h 36m 14.4s.
const GHA_EPOCH_DEG: f64 = (18.0 + 36.0 / 60.0 + 14.4 / 3600.0) * 15.0;
/// WGS84 J2 and equatorial radius (NIMA TR8350.2, Table 3.1 and §3.2).
const J2: f64 = 1.082_626_683_553_15e-3;
const EARTH_RADIUS_M: f64 = 6_378_137.0;
/// GPS − UTC on 1 July 1993 00:00 (the leap second of 30 June 1993 made it 9 s).
const LEAP_1993_S: f64 = 9.0;

/// The table's epoch as seconds since the GPS epoch (1980-01-06 00:00 GPS).
pub(crate) fn slot_epoch_gps() -> f64 {
    let days = days_from_civil(1993, 7, 1) - days_from_civil(1980, 1, 6);
    days as f64 * 86_400.0 + LEAP_1993_S
}

/// Nodal regression rate and argument-of-latitude rate of the maintained orbit, rad/s, and the
/// semi-major axis, m (module doc).
pub(crate) fn orbit_rates() -> (f64, f64, f64) {
    let cos_i = INCLINATION_DEG.to_radians().cos();
    let mut a = 26_559_700.0;
    let (mut node_rate, mut n_u) = (0.0, 0.0);
    for _ in 0..5 {
        let n = (MU / (a * a * a)).sqrt();
        node_rate = -1.5 * n * J2 * (EARTH_RADIUS_M / a).powi(2) * cos_i;
        n_u = 2.0 * (OMEGA_E - node_rate);
        a = (MU / (n_u * n_u)).cbrt();
    }
    (node_rate, n_u, a)
}

fn wrap_pi(x: f64) -> f64 {
    x - std::f64::consts::TAU * (x / std::f64::consts::TAU).round()
}

/// Quantise to a broadcast LSB of 2^-`bits` (IS-GPS-200 Table 20-I), so the RINEX file carries it exactly.
fn quantise(x: f64, bits: i32) -> f64 {
    let lsb = 2f64.powi(-bits);
    (x / lsb).round() * lsb
}

/// One ephemeris per slot with reference time `week`/`toe_s` (toe a multiple of 16 s), and clock
/// terms drawn from `rng` (|af0| ≤ 200 µs, |af1| ≤ 5e-12, |T_GD| ≤ 8 ns: the broadcast ranges).
pub(crate) fn nominal(week: u32, toe_s: f64, iode: u32, rng: &mut Rng) -> Vec<Ephemeris> {
    let (node_rate, n_u, a) = orbit_rates();
    let toe_abs = f64::from(week) * 604_800.0 + toe_s;
    let dt = toe_abs - slot_epoch_gps();
    let earth_angle = GHA_EPOCH_DEG.to_radians() + OMEGA_E * dt;
    SLOTS
        .iter()
        .enumerate()
        .map(|(k, &(_, raan_deg, u_deg))| {
            let raan = raan_deg.to_radians() + node_rate * dt;
            // Longitude of the node at the week start, Table 20-IV: Ω = Ω0 + (Ω̇ − ω_E) t_k − ω_E toe.
            let omega0 = wrap_pi(raan - earth_angle + OMEGA_E * toe_s);
            let m0 = wrap_pi(u_deg.to_radians() + n_u * dt);
            Ephemeris {
                prn: (k + 1) as u8,
                week,
                toe_s,
                toc_s: toe_s,
                sqrt_a: a.sqrt(),
                eccentricity: 0.0,
                i0: INCLINATION_DEG.to_radians(),
                omega0,
                omega: 0.0,
                m0,
                delta_n: 0.0,
                idot: 0.0,
                omega_dot: node_rate,
                cuc: 0.0,
                cus: 0.0,
                crc: 0.0,
                crs: 0.0,
                cic: 0.0,
                cis: 0.0,
                af0: quantise((rng.uniform() - 0.5) * 4e-4, 31),
                af1: quantise((rng.uniform() - 0.5) * 1e-11, 43),
                af2: 0.0,
                tgd_s: quantise((rng.uniform() - 0.5) * 1.6e-8, 31),
                iode,
                iodc: iode,
                health: 0,
                ura_m: 2.0,
            }
        })
        .collect()
}

/// Ephemeris sets for a span: one per 2-hour boundary (toe = 0, 7200, … s of week) within 2 h of
/// any time of `[t0, t1]`, as the Control Segment uploads them. Same orbits in each set; the clock
/// terms differ by the set only in `iode`.
pub(crate) fn nominal_sets(t0: f64, t1: f64, seed: u64) -> Vec<Ephemeris> {
    let first = ((t0 - 7200.0) / 7200.0).ceil() as i64;
    let last = ((t1 + 7200.0) / 7200.0).floor() as i64;
    let mut out = Vec::new();
    for k in first..=last {
        let t = k as f64 * 7200.0;
        let week = (t / 604_800.0).floor();
        // Same seed for every set: the clocks are one physical clock per satellite.
        let mut rng = Rng::new(seed, crate::sim::rng::STREAM_SAT_CLOCKS);
        out.extend(nominal(
            week as u32,
            t - week * 604_800.0,
            k.rem_euclid(250) as u32,
            &mut rng,
        ));
    }
    out
}

/// The ephemeris of `prn` with toe nearest `t_gps` (RTKLIB `seleph` picks the same: smallest
/// |t − toe| within 2 h).
pub(crate) fn select(ephs: &[Ephemeris], prn: u8, t_gps: f64) -> Option<&Ephemeris> {
    ephs.iter()
        .filter(|e| e.prn == prn && e.valid_at(t_gps))
        .min_by(|a, b| {
            let da = (t_gps - (f64::from(a.week) * 604_800.0 + a.toe_s)).abs();
            let db = (t_gps - (f64::from(b.week) * 604_800.0 + b.toe_s)).abs();
            da.total_cmp(&db)
        })
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;

    fn rot_z(angle: f64, p: &Vector3<f64>) -> Vector3<f64> {
        let (s, c) = angle.sin_cos();
        Vector3::new(c * p.x - s * p.y, s * p.x + c * p.y, p.z)
    }

    #[test]
    fn at_the_table_epoch_each_slot_has_its_raan_and_argument_of_latitude() {
        let t0 = slot_epoch_gps();
        let week = (t0 / 604_800.0).floor();
        let toe = t0 - week * 604_800.0;
        let ephs = nominal(week as u32, toe, 1, &mut Rng::new(1, 9));
        let gha = GHA_EPOCH_DEG.to_radians();
        for (e, &(slot, raan_deg, u_deg)) in ephs.iter().zip(&SLOTS) {
            // Inertial (true-of-date) position and velocity: ECEF rotated by the hour angle.
            let inertial = |dt: f64| rot_z(gha + OMEGA_E * dt, &e.position(t0 + dt));
            let r = inertial(0.0);
            let v = (inertial(0.5) - inertial(-0.5)) / 1.0;
            let h = r.cross(&v);
            let raan = h.x.atan2(-h.y).to_degrees().rem_euclid(360.0);
            let inc = (h.z / h.norm()).acos().to_degrees();
            let node = Vector3::new(raan.to_radians().cos(), raan.to_radians().sin(), 0.0);
            let u = (r.dot(&node) / r.norm()).acos().to_degrees();
            let u = if r.z < 0.0 { 360.0 - u } else { u };
            // Osculating elements from r × v: the regressing node adds Ω̇·r/v ≈ 5e-5 rad.
            assert!((raan - raan_deg).abs() < 5e-3, "{slot}: RAAN {raan}");
            assert!((inc - 55.0).abs() < 5e-3, "{slot}: i {inc}");
            assert!((u - u_deg).abs() < 5e-3, "{slot}: u {u}");
        }
    }

    #[test]
    fn the_ground_track_repeats_every_sidereal_day_years_later() {
        let (node_rate, _, a) = orbit_rates();
        // The table's 26 559.7 km within its ±50 km.
        assert!((a - 26_559_700.0).abs() < 500.0, "a = {a}");
        assert!((node_rate.to_degrees() * 86_400.0 + 0.0388).abs() < 0.001);
        // 2026-06-01, toe 16:00: the same Earth-fixed position one repeat period later.
        let ephs = nominal(2421, 144_000.0, 1, &mut Rng::new(1, 9));
        let t = 2421.0 * 604_800.0 + 144_000.0;
        let period = std::f64::consts::TAU / (OMEGA_E - node_rate);
        for e in &ephs {
            assert!((e.position(t).norm() - a).abs() < 1e-3);
            let moved = (e.position(t + period) - e.position(t)).norm();
            assert!(moved < 1e-3, "PRN {}: {moved} m", e.prn);
        }
    }
}
