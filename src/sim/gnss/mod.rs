//! GNSS observations from orbits, so that a simulated session carries what RTKLIB needs: GPS satellite positions and clocks from broadcast
//! ephemerides, L1 C/A and L2 code and carrier phase at a rover and a base station, and the RINEX
//! files RTKLIB's `rnx2rtkp` reads (docs/postprocess.md §8).
//!
//! Pure numerics: no file or process I/O below [`files`], which only renders text.

pub(crate) mod atmosphere;
#[cfg(test)]
mod capture_check;
pub(crate) mod constellation;
pub(crate) mod ephemeris;
pub(crate) mod files;
pub(crate) mod observe;
pub(crate) mod rinex_nav;
pub(crate) mod rinex_obs;
pub(crate) mod rtk_scenario;
pub(crate) mod session;

/// Speed of light, m/s (IS-GPS-200 §20.3.4.3).
pub(crate) const C: f64 = 299_792_458.0;
/// L1 and L2 carrier frequencies, Hz (IS-GPS-200 §3.3.1.1).
pub(crate) const L1_HZ: f64 = 1_575.42e6;
pub(crate) const L2_HZ: f64 = 1_227.60e6;
/// WGS84 Earth rotation rate, rad/s (IS-GPS-200 Table 20-IV).
pub(crate) const OMEGA_E: f64 = 7.292_115_146_7e-5;
/// WGS84 gravitational constant μ, m³/s² (IS-GPS-200 Table 20-IV).
pub(crate) const MU: f64 = 3.986_005e14;
