//! GPS broadcast ephemeris and the user algorithm of IS-GPS-200 §20.3.3.4.3 (Table 20-IV): satellite
//! position in ECEF at a GPS time, and the satellite clock correction of §20.3.3.3.3.1 (polynomial,
//! relativistic term; the L1 C/A group delay `T_GD` of §20.3.3.3.3.2 is applied by the observer).

use nalgebra::Vector3;

use super::{MU, OMEGA_E};

/// Seconds in a GPS week.
const WEEK_S: f64 = 604_800.0;
/// Relativistic correction constant F = −2√μ/c², s/√m (IS-GPS-200 §20.3.3.3.3.1).
const F_REL: f64 = -4.442_807_633e-10;

/// One satellite's broadcast ephemeris and clock (angles in rad, times in s of `week`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Ephemeris {
    pub(crate) prn: u8,
    /// Full GPS week of `toe` and `toc`.
    pub(crate) week: u32,
    pub(crate) toe_s: f64,
    pub(crate) toc_s: f64,
    pub(crate) sqrt_a: f64,
    pub(crate) eccentricity: f64,
    pub(crate) i0: f64,
    pub(crate) omega0: f64,
    pub(crate) omega: f64,
    pub(crate) m0: f64,
    pub(crate) delta_n: f64,
    pub(crate) idot: f64,
    pub(crate) omega_dot: f64,
    pub(crate) cuc: f64,
    pub(crate) cus: f64,
    pub(crate) crc: f64,
    pub(crate) crs: f64,
    pub(crate) cic: f64,
    pub(crate) cis: f64,
    pub(crate) af0: f64,
    pub(crate) af1: f64,
    pub(crate) af2: f64,
    pub(crate) tgd_s: f64,
    pub(crate) iode: u32,
    pub(crate) iodc: u32,
    pub(crate) health: u32,
    /// User range accuracy, m (RINEX "SV accuracy").
    pub(crate) ura_m: f64,
}

/// Time from the ephemeris epoch, corrected for the week crossover (IS-GPS-200 Table 20-IV, t_k).
fn since(t_gps: f64, week: u32, t_ref: f64) -> f64 {
    let mut dt = t_gps - (f64::from(week) * WEEK_S + t_ref);
    if dt > WEEK_S / 2.0 {
        dt -= WEEK_S;
    } else if dt < -WEEK_S / 2.0 {
        dt += WEEK_S;
    }
    dt
}

impl Ephemeris {
    /// Eccentric anomaly at `t_gps` (seconds since the GPS epoch) by Newton iteration of Kepler's
    /// equation M = E − e sin E.
    fn eccentric_anomaly(&self, tk: f64) -> f64 {
        let a = self.sqrt_a * self.sqrt_a;
        let n = (MU / (a * a * a)).sqrt() + self.delta_n;
        let m = self.m0 + n * tk;
        let mut e_anom = m;
        for _ in 0..30 {
            let step = (e_anom - self.eccentricity * e_anom.sin() - m)
                / (1.0 - self.eccentricity * e_anom.cos());
            e_anom -= step;
            if step.abs() < 1e-15 {
                break;
            }
        }
        e_anom
    }

    /// The antenna phase centre in ECEF (WGS84) at GPS time `t_gps` (seconds since the GPS epoch),
    /// in the Earth-fixed frame of that same instant (IS-GPS-200 Table 20-IV).
    pub(crate) fn position(&self, t_gps: f64) -> Vector3<f64> {
        let a = self.sqrt_a * self.sqrt_a;
        let tk = since(t_gps, self.week, self.toe_s);
        let e = self.eccentricity;
        let ek = self.eccentric_anomaly(tk);
        let nu = ((1.0 - e * e).sqrt() * ek.sin()).atan2(ek.cos() - e);
        let phi = nu + self.omega;
        let (s2, c2) = (2.0 * phi).sin_cos();
        let u = phi + self.cus * s2 + self.cuc * c2;
        let r = a * (1.0 - e * ek.cos()) + self.crs * s2 + self.crc * c2;
        let i = self.i0 + self.idot * tk + self.cis * s2 + self.cic * c2;
        let (xp, yp) = (r * u.cos(), r * u.sin());
        let node = self.omega0 + (self.omega_dot - OMEGA_E) * tk - OMEGA_E * self.toe_s;
        let (sn, cn) = node.sin_cos();
        let (si, ci) = i.sin_cos();
        Vector3::new(xp * cn - yp * ci * sn, xp * sn + yp * ci * cn, yp * si)
    }

    /// Satellite clock offset Δt_sv at GPS time `t_gps`, s: af0 + af1·Δt + af2·Δt² + Δt_r
    /// (IS-GPS-200 §20.3.3.3.3.1), without `T_GD`. GPS time = SV time − Δt_sv.
    pub(crate) fn clock(&self, t_gps: f64) -> f64 {
        let dt = since(t_gps, self.week, self.toc_s);
        let tk = since(t_gps, self.week, self.toe_s);
        let ek = self.eccentric_anomaly(tk);
        let relativistic = F_REL * self.eccentricity * self.sqrt_a * ek.sin();
        self.af0 + self.af1 * dt + self.af2 * dt * dt + relativistic
    }

    /// Whether `t_gps` lies within the 4-hour curve fit of this ephemeris (±2 h of toe,
    /// IS-GPS-200 §20.3.3.4.3.1 with fit interval flag 0).
    pub(crate) fn valid_at(&self, t_gps: f64) -> bool {
        since(t_gps, self.week, self.toe_s).abs() <= 7200.0
    }
}
