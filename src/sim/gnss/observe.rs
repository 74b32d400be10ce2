//! GPS L1 C/A and L2 code, carrier phase, Doppler, C/N0 and lock time at one receiver, epoch by
//! epoch (the observation equations of Hofmann-Wellenhof, Lichtenegger & Wasle, *GNSS*, 2008,
//! §5.2, eqs. 5.13 and 5.22):
//!
//! P_f = ρ + c(dt_r − dt^s) + c·γ_f·T_GD + T + I_f + M_f + ε_P
//! Φ_f = [ρ + c(dt_r − dt^s) + T − I_f + m_f] / λ_f + N_f + ε_Φ        (cycles)
//!
//! with γ_1 = 1, γ_2 = (f1/f2)² and I_2 = γ_2·I_1 (IS-GPS-200 §20.3.3.3.3.2–3). ρ is the range from
//! the satellite at transmission, rotated into the Earth-fixed frame of reception (Sagnac), to the
//! antenna at reception. Receiver time tags are receiver time: true reception time = tag − dt_r.

use nalgebra::Vector3;

use super::atmosphere::{klobuchar_l1_m, troposphere_m};
use super::constellation::select;
use super::ephemeris::Ephemeris;
use super::{C, L1_HZ, L2_HZ, OMEGA_E};
use crate::geodesy::{ecef_to_enu_rotation, ecef_to_geodetic};
use crate::sim::rng::{Rng, STREAM_OBSERVATIONS};

/// A cycle slip injected into one satellite's carrier phase (scenario `[rtk] cycle_slips`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct CycleSlip {
    /// Seconds after the first epoch.
    pub(crate) t_s: f64,
    pub(crate) prn: u8,
    pub(crate) cycles: [i64; 2],
}

/// The error model and the receiver's tracking (scenario `[rtk]`).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct ErrorModel {
    /// Zenith σ of code on L1, L2, m; scaled by 1/sin(el) toward the horizon.
    pub(crate) code_sigma_m: [f64; 2],
    /// Zenith σ of carrier phase on L1, L2, m.
    pub(crate) phase_sigma_m: [f64; 2],
    /// Code multipath amplitude at the horizon, m (0: none); phase multipath is 1/100 of it.
    pub(crate) multipath_m: f64,
    /// Tracking mask, deg: below it a satellite is not tracked.
    pub(crate) mask_deg: f64,
    pub(crate) cycle_slips: Vec<CycleSlip>,
    /// (start s after the first epoch, duration s): no observations at all.
    pub(crate) outages: Vec<(f64, f64)>,
}

/// One receiver: its name (seeds its draws), its clock offset (s, constant: a steered clock).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Receiver {
    pub(crate) id: u64,
    pub(crate) clock_offset_s: f64,
}

/// One satellite's observations at one epoch; index 0 is L1 C/A, 1 is L2.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct SatObservation {
    pub(crate) prn: u8,
    pub(crate) code_m: [f64; 2],
    pub(crate) phase_cycles: [f64; 2],
    pub(crate) doppler_hz: [f64; 2],
    pub(crate) cn0_dbhz: [f64; 2],
    /// Continuous tracking time, s.
    pub(crate) lock_s: f64,
    /// Loss of lock since the previous epoch (RINEX LLI bit 0).
    pub(crate) slip: bool,
    pub(crate) elevation_deg: f64,
}

/// The observations of one epoch at receiver time tag `time` (s since the GPS epoch).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Epoch {
    pub(crate) time: f64,
    pub(crate) satellites: Vec<SatObservation>,
}

/// What the geometry gives for one satellite at one true reception time.
struct Geometry {
    /// ρ + c(dt_r − dt^s) + T, m (the non-dispersive part).
    range_m: f64,
    iono_l1_m: f64,
    tgd_m: f64,
    el: f64,
}

/// Satellite position at transmission rotated into the Earth-fixed frame at reception, found by
/// iterating the light time (three iterations reach sub-mm).
pub(crate) fn transmit_position(
    eph: &Ephemeris,
    t_rx: f64,
    antenna: &Vector3<f64>,
) -> Vector3<f64> {
    let mut tau = 0.075;
    let mut sat = eph.position(t_rx - tau);
    for _ in 0..4 {
        let theta = OMEGA_E * tau;
        let (s, c) = theta.sin_cos();
        let p = eph.position(t_rx - tau);
        sat = Vector3::new(c * p.x + s * p.y, -s * p.x + c * p.y, p.z);
        tau = (sat - antenna).norm() / C;
    }
    sat
}

fn geometry(eph: &Ephemeris, t_true: f64, antenna: &Vector3<f64>, clock_s: f64) -> Geometry {
    let sat = transmit_position(eph, t_true, antenna);
    let rho = (sat - antenna).norm();
    let g = ecef_to_geodetic(antenna);
    let enu = ecef_to_enu_rotation(g.lat_deg, g.lon_deg) * (sat - antenna) / rho;
    let el = enu.z.asin();
    let az = enu.x.atan2(enu.y);
    let (lat, lon) = (g.lat_deg.to_radians(), g.lon_deg.to_radians());
    let tow = t_true.rem_euclid(604_800.0);
    let dt_sv = eph.clock(t_true - rho / C);
    Geometry {
        range_m: rho + C * (clock_s - dt_sv) + troposphere_m(lat, g.h_m, el),
        iono_l1_m: klobuchar_l1_m(lat, lon, az, el, tow),
        tgd_m: C * eph.tgd_s,
        el,
    }
}

/// Per-satellite tracking state between epochs.
#[derive(Debug, Clone, Copy)]
struct Arc {
    ambiguity: [i64; 2],
    start: f64,
    last: f64,
}

/// The seeded generator of one receiver's draws for one satellite at one epoch.
fn draw(seed: u64, receiver: u64, prn: u8, epoch: u64) -> Rng {
    let key = receiver
        .wrapping_mul(0x9E37_79B9)
        .wrapping_add(u64::from(prn) << 40)
        .wrapping_add(epoch);
    Rng::new(
        seed ^ key.wrapping_mul(0xA24B_AED4_963E_E407),
        STREAM_OBSERVATIONS,
    )
}

/// Every epoch from `t0` at `rate_hz` for `n` epochs of a receiver whose antenna phase centre is
/// `antenna(t)` (ECEF, at true time t), tracking every satellite of `ephs` above the mask.
pub(crate) fn observe(
    ephs: &[Ephemeris],
    receiver: Receiver,
    model: &ErrorModel,
    seed: u64,
    (t0, rate_hz, n): (f64, f64, u64),
    antenna: &dyn Fn(f64) -> Vector3<f64>,
) -> Vec<Epoch> {
    let mut prns: Vec<u8> = ephs.iter().map(|e| e.prn).collect();
    prns.sort_unstable();
    prns.dedup();
    let mut arcs: Vec<Option<Arc>> = vec![None; 256];
    let lambda = [C / L1_HZ, C / L2_HZ];
    let gamma = [1.0, (L1_HZ / L2_HZ).powi(2)];
    let mut out = Vec::with_capacity(n as usize);
    for k in 0..n {
        let tag = t0 + k as f64 / rate_hz;
        let since_start = tag - t0;
        if model
            .outages
            .iter()
            .any(|&(a, d)| since_start >= a && since_start < a + d)
        {
            continue;
        }
        let t_true = tag - receiver.clock_offset_s;
        let pos = antenna(t_true);
        let mut sats = Vec::new();
        for &prn in &prns {
            let Some(eph) = select(ephs, prn, t_true) else {
                continue;
            };
            let g = geometry(eph, t_true, &pos, receiver.clock_offset_s);
            if g.el.to_degrees() < model.mask_deg {
                arcs[usize::from(prn)] = None;
                continue;
            }
            let mut r = draw(seed, receiver.id, prn, k);
            let gap = 1.5 / rate_hz;
            let slipped = model.cycle_slips.iter().filter(|s| {
                s.prn == prn && s.t_s <= since_start && s.t_s > since_start - 1.0 / rate_hz
            });
            let arc = match arcs[usize::from(prn)] {
                Some(a) if tag - a.last <= gap => a,
                _ => Arc {
                    ambiguity: [
                        (r.uniform() * 2e5) as i64 - 100_000,
                        (r.uniform() * 2e5) as i64 - 100_000,
                    ],
                    // The first epoch's satellites have been tracked a while already.
                    start: if k == 0 { tag - 300.0 } else { tag },
                    last: tag,
                },
            };
            let mut arc = Arc { last: tag, ..arc };
            let mut slip = arcs[usize::from(prn)].is_none_or(|a| tag - a.last > gap) && k > 0;
            for s in slipped {
                arc.ambiguity[0] += s.cycles[0];
                arc.ambiguity[1] += s.cycles[1];
                arc.start = tag;
                slip = true;
            }
            arcs[usize::from(prn)] = Some(arc);
            let g_next = geometry(
                eph,
                t_true + 0.5,
                &antenna(t_true + 0.5),
                receiver.clock_offset_s,
            );
            let g_prev = geometry(
                eph,
                t_true - 0.5,
                &antenna(t_true - 0.5),
                receiver.clock_offset_s,
            );
            let sin_el = g.el.sin().max(0.05);
            let mp_phase = prn as f64 * 0.7 + receiver.id as f64;
            let mp = model.multipath_m
                * g.el.cos().powi(2)
                * (std::f64::consts::TAU * tag / 300.0 + mp_phase).sin();
            let mut obs = SatObservation {
                prn,
                code_m: [0.0; 2],
                phase_cycles: [0.0; 2],
                doppler_hz: [0.0; 2],
                cn0_dbhz: [0.0; 2],
                lock_s: tag - arc.start,
                slip,
                elevation_deg: g.el.to_degrees(),
            };
            for f in 0..2 {
                let iono = gamma[f] * g.iono_l1_m;
                obs.code_m[f] = g.range_m
                    + gamma[f] * g.tgd_m
                    + iono
                    + mp
                    + model.code_sigma_m[f] / sin_el * r.normal();
                obs.phase_cycles[f] =
                    (g.range_m - iono + mp / 100.0 + model.phase_sigma_m[f] / sin_el * r.normal())
                        / lambda[f]
                        + arc.ambiguity[f] as f64;
                let rate = (g_next.range_m - gamma[f] * g_next.iono_l1_m)
                    - (g_prev.range_m - gamma[f] * g_prev.iono_l1_m);
                obs.doppler_hz[f] = -rate / lambda[f];
                // C/N0 rises with elevation (antenna gain); L2 (semi-codeless P(Y)) 6 dB lower.
                obs.cn0_dbhz[f] = 36.0 + 14.0 * sin_el - 6.0 * f as f64 + 0.5 * r.normal();
            }
            sats.push(obs);
        }
        out.push(Epoch {
            time: tag,
            satellites: sats,
        });
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geodesy::{Geodetic, geodetic_to_ecef};
    use crate::sim::gnss::constellation::nominal_sets;

    fn quiet() -> ErrorModel {
        ErrorModel {
            code_sigma_m: [0.0; 2],
            phase_sigma_m: [0.0; 2],
            multipath_m: 0.0,
            mask_deg: 10.0,
            cycle_slips: Vec::new(),
            outages: Vec::new(),
        }
    }

    /// Noise-free observations at a fixed antenna over `n` s from 2026-06-01 17:00 GPS.
    fn run(model: &ErrorModel, n: u64) -> (Vec<Epoch>, Vector3<f64>, f64) {
        let t0 = 2421.0 * 604_800.0 + 147_600.0;
        let ephs = nominal_sets(t0, t0 + n as f64, 7);
        let rx = geodetic_to_ecef(Geodetic {
            lat_deg: 51.08,
            lon_deg: -114.13,
            h_m: 1100.0,
        });
        let receiver = Receiver {
            id: 1,
            clock_offset_s: 0.0,
        };
        (
            observe(&ephs, receiver, model, 7, (t0, 1.0, n), &|_| rx),
            rx,
            t0,
        )
    }

    #[test]
    fn ionosphere_delays_code_and_advances_phase_scaled_by_f1_over_f2_squared() {
        let (epochs, rx, t0) = run(&quiet(), 601);
        let g = crate::geodesy::ecef_to_geodetic(&rx);
        let ephs = nominal_sets(t0, t0 + 601.0, 7);
        let gamma = (L1_HZ / L2_HZ).powi(2);
        let lambda = [C / L1_HZ, C / L2_HZ];
        let (first, last) = (&epochs[0], &epochs[600]);
        let mut checked = 0;
        for a in &first.satellites {
            let Some(b) = last.satellites.iter().find(|b| b.prn == a.prn) else {
                continue;
            };
            // Code minus carrier: the ambiguity and all non-dispersive terms cancel, leaving 2·I_f.
            let cmc = |o: &SatObservation, f: usize| o.code_m[f] - lambda[f] * o.phase_cycles[f];
            let iono = |t: f64| {
                let e = select(&ephs, a.prn, t).expect("eph");
                let sat = transmit_position(e, t, &rx);
                let enu = ecef_to_enu_rotation(g.lat_deg, g.lon_deg) * (sat - rx).normalize();
                klobuchar_l1_m(
                    g.lat_deg.to_radians(),
                    g.lon_deg.to_radians(),
                    enu.x.atan2(enu.y),
                    enu.z.asin(),
                    t.rem_euclid(604_800.0),
                )
            };
            let d_iono = iono(last.time) - iono(first.time);
            assert!(
                d_iono.abs() > 1e-3,
                "PRN {}: ionosphere did not change",
                a.prn
            );
            for (f, scale) in [(0, 1.0), (1, gamma)] {
                let d = cmc(b, f) - cmc(a, f);
                assert!(
                    (d - 2.0 * scale * d_iono).abs() < 2e-3,
                    "PRN {} f{f}: {d} vs {d_iono}",
                    a.prn
                );
            }
            // Troposphere is not dispersive: the geometry-free code combination holds only I and T_GD.
            let e = select(&ephs, a.prn, first.time).expect("eph");
            let gf = a.code_m[1] - a.code_m[0];
            assert!((gf - (gamma - 1.0) * (iono(first.time) + C * e.tgd_s)).abs() < 2e-3);
            checked += 1;
        }
        assert!(checked >= 5, "{checked} satellites");
    }

    #[test]
    fn a_slip_and_an_outage_restart_the_lock_and_set_the_flag() {
        let mut model = quiet();
        model.cycle_slips.push(CycleSlip {
            t_s: 20.0,
            prn: 0,
            cycles: [7, -3],
        });
        model.outages.push((40.0, 30.0));
        let (clean, ..) = run(&quiet(), 90);
        let prn = clean[0].satellites[0].prn;
        model.cycle_slips[0].prn = prn;
        let (epochs, ..) = run(&model, 90);
        assert_eq!(epochs.len(), 60, "30 of 90 epochs dropped");
        let find = |es: &[Epoch], t: f64| {
            es.iter()
                .find(|e| (e.time - clean[0].time - t).abs() < 1e-6)
                .and_then(|e| e.satellites.iter().find(|s| s.prn == prn).copied())
                .expect("observed")
        };
        let (before, at, clean_at) = (find(&epochs, 19.0), find(&epochs, 20.0), find(&clean, 20.0));
        assert!(!before.slip && at.slip);
        assert_eq!(at.lock_s, 0.0);
        assert!(before.lock_s > 300.0);
        assert!((at.phase_cycles[0] - clean_at.phase_cycles[0] - 7.0).abs() < 1e-6);
        assert!((at.phase_cycles[1] - clean_at.phase_cycles[1] + 3.0).abs() < 1e-6);
        assert_eq!(at.code_m, clean_at.code_m);
        let after = find(&epochs, 70.0);
        assert!(after.slip && after.lock_s == 0.0, "{after:?}");
    }
}
