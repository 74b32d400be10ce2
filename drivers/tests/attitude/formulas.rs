//! Formula vectors of attitude.md §2.4, §3.1–§3.4, including the thesis' angle example reproduced by
//! linear propagation and by a seeded Monte-Carlo run.

use packmap_drivers::attitude::angles::{self, DeviceSigns, OmegaPhiKappa, RollPitchYaw};
use packmap_drivers::attitude::circular::{self, CircularError};
use packmap_drivers::attitude::propagation::{self, PropagationError};
use packmap_drivers::attitude::rotation::{self, P_BODY_TO_CAMERA};
use packmap_drivers::attitude::tilt::{self, RollPitch, TiltError};

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol
}

/// Angles equal up to a multiple of 360°.
fn angle_close(a: f64, b: f64, tol: f64) -> bool {
    circular::wrap_180(a - b).abs() <= tol
}

#[test]
fn nominal_mount_is_a_proper_rotation() {
    // Errata eq. 3.26: det = +1, not a reflection; it equals Rz(180°)·Rx(−90°) (bundle.md §2).
    assert!(close(rotation::determinant(&P_BODY_TO_CAMERA), 1.0, 1e-15));
    let r = rotation::mul(
        &rotation::rz(std::f64::consts::PI),
        &rotation::rx(-std::f64::consts::FRAC_PI_2),
    );
    for (row_r, row_p) in r.iter().zip(P_BODY_TO_CAMERA.iter()) {
        for (a, b) in row_r.iter().zip(row_p) {
            assert!(close(*a, *b, 1e-15));
        }
    }
}

#[test]
fn omega_phi_kappa_round_trips() {
    for &(o, p, k) in &[
        (10.0, 20.0, 30.0),
        (-35.0, -65.0, -126.0),
        (170.0, 5.0, -179.0),
    ] {
        let r =
            rotation::mapping_to_camera(f64::to_radians(o), f64::to_radians(p), f64::to_radians(k));
        let (o2, p2, k2) = rotation::omega_phi_kappa(&r);
        assert!(angle_close(o2.to_degrees(), o, 1e-9) && close(p2.to_degrees(), p, 1e-9));
        assert!(angle_close(k2.to_degrees(), k, 1e-9));
    }
}

#[test]
fn compass_to_omega_phi_kappa_table() {
    // attitude.md §2.4 table, R_b^c = P.
    let cases: [(f64, f64, f64, f64, [f64; 3]); 4] = [
        (0.0, 0.0, 0.0, 0.0, [-90.0, 0.0, 180.0]),
        (45.0, -0.5625, 1.125, 0.0, [-90.7955, 44.9972, -178.3125]),
        (45.0, -0.5625, 1.125, 13.36, [-91.0722, 58.3555, -177.9622]),
        (180.0, -56.25, 22.5, 0.0, [146.25, 0.0, 22.5]),
    ];
    for (az, el, bank, decl, expected) in cases {
        let rpy = angles::device_to_roll_pitch_yaw(az, el, bank, decl, DeviceSigns::default());
        let opk = angles::omega_phi_kappa_from_roll_pitch_yaw(rpy, &P_BODY_TO_CAMERA);
        assert!(
            angle_close(opk.omega_deg, expected[0], 1e-4),
            "{az} {el} {bank} {decl}: {opk:?}"
        );
        assert!(close(opk.phi_deg, expected[1], 1e-4), "{opk:?}");
        assert!(angle_close(opk.kappa_deg, expected[2], 1e-4), "{opk:?}");
        // And back.
        let back = angles::roll_pitch_yaw_from_omega_phi_kappa(opk, &P_BODY_TO_CAMERA);
        if el.abs() < 89.0 {
            assert!(
                angle_close(back.roll_deg, rpy.roll_deg, 1e-9)
                    && close(back.pitch_deg, rpy.pitch_deg, 1e-9)
            );
            assert!(angle_close(back.yaw_deg, rpy.yaw_deg, 1e-9));
        }
    }
    // Roll 2, pitch 20, yaw 75 (A = 285).
    let rpy = RollPitchYaw {
        roll_deg: 2.0,
        pitch_deg: 20.0,
        yaw_deg: 75.0,
    };
    let opk = angles::omega_phi_kappa_from_roll_pitch_yaw(rpy, &P_BODY_TO_CAMERA);
    assert!(close(opk.omega_deg, -35.4166, 1e-4) && close(opk.phi_deg, -65.1858, 1e-4));
    assert!(close(opk.kappa_deg, -126.0763, 1e-4), "{opk:?}");
    let from_device =
        angles::device_to_roll_pitch_yaw(285.0, 20.0, 2.0, 0.0, DeviceSigns::default());
    assert!(angle_close(from_device.yaw_deg, 75.0, 1e-12));
}

#[test]
fn boresight_recovers_the_mount() {
    // Eq. 3.29 with the factor order corrected: R_b^c = R_ll^c·(R_ll^b)ᵀ.
    let r_b = angles::body_rotation(RollPitchYaw {
        roll_deg: 3.0,
        pitch_deg: -7.0,
        yaw_deg: 130.0,
    });
    let r_c = rotation::mul(&P_BODY_TO_CAMERA, &r_b);
    let bs = angles::boresight_from(&r_c, &r_b);
    for (row, p) in bs.iter().zip(P_BODY_TO_CAMERA.iter()) {
        for (a, b) in row.iter().zip(p) {
            assert!(close(*a, *b, 1e-12));
        }
    }
}

#[test]
fn level_camera_looking_east_is_singular() {
    let rpy = RollPitchYaw {
        roll_deg: 0.0,
        pitch_deg: 0.0,
        yaw_deg: -90.0,
    };
    assert_eq!(
        propagation::opk_jacobian_nominal_mount(rpy),
        Err(PropagationError::Singular)
    );
}

#[test]
fn analytic_jacobian_matches_central_differences() {
    // attitude.md §3.4: checked at (2, 20, 75), (−7, 35, −120), (10, −15, 200) with h = 1e−6 rad.
    for &(r, p, y) in &[
        (2.0, 20.0, 75.0),
        (-7.0, 35.0, -120.0),
        (10.0, -15.0, 200.0),
    ] {
        let rpy = RollPitchYaw {
            roll_deg: r,
            pitch_deg: p,
            yaw_deg: y,
        };
        let analytic = propagation::opk_jacobian_nominal_mount(rpy).unwrap();
        let numeric = propagation::opk_jacobian_numeric(rpy, &P_BODY_TO_CAMERA, 1e-6).unwrap();
        for (ra, rn) in analytic.iter().zip(numeric.iter()) {
            for (a, n) in ra.iter().zip(rn) {
                assert!(
                    close(*a, *n, 1e-6),
                    "at {rpy:?}: analytic {analytic:?} numeric {numeric:?}"
                );
            }
        }
    }
    let j = propagation::opk_jacobian_nominal_mount(RollPitchYaw {
        roll_deg: 2.0,
        pitch_deg: 20.0,
        yaw_deg: 75.0,
    })
    .unwrap();
    let expected = [
        [0.0, 1.4695, 1.7626],
        [0.0, 0.7872, -0.5795],
        [1.0, 1.3338, 1.9419],
    ];
    for (row, e) in j.iter().zip(expected.iter()) {
        for (a, b) in row.iter().zip(e) {
            assert!(close(*a, *b, 1e-4), "{j:?}");
        }
    }
}

const EXAMPLE: RollPitchYaw = RollPitchYaw {
    roll_deg: 2.0,
    pitch_deg: 20.0,
    yaw_deg: 75.0,
};
const EXAMPLE_SIGMA: [f64; 3] = [1.0, 1.0, 10.0];

#[test]
fn thesis_example_by_linear_propagation() {
    let cov = propagation::diagonal_covariance(EXAMPLE_SIGMA);
    let (opk, c) = propagation::opk_with_covariance(EXAMPLE, &cov, &P_BODY_TO_CAMERA).unwrap();
    let s = propagation::sigmas(&c);
    println!("linear: ω φ κ = {opk:?}, σ = {s:?}");
    // attitude.md §3.4 linear row: 17.7°, 5.9°, 19.5° (thesis "around" 18°, 5°, 20°). The spec's own J
    // gives σφ = √(0.7872² + (10·0.5795)²) = 5.848°, so its "5.9" is a rounding slip; assert the exact value.
    assert!(
        close(s[0], 17.687, 0.001) && close(s[1], 5.848, 0.001) && close(s[2], 19.490, 0.001),
        "{s:?}"
    );
    assert!(
        close(s[0], 17.7, 0.05) && close(s[1], 5.9, 0.06) && close(s[2], 19.5, 0.05),
        "{s:?}"
    );
    // The spec's correlations ρ(ω,κ) = 0.999 and ρ(ω,φ) = −0.976 are Monte-Carlo figures; linearly they are
    // of the same sign and size.
    let rho_ok = c[0][2] / (s[0] * s[2]);
    let rho_op = c[0][1] / (s[0] * s[1]);
    assert!(rho_ok > 0.99 && rho_op < -0.9, "{rho_ok} {rho_op}");
    // Any other boresight goes through the numeric Jacobian: a near-P mount gives nearly the same σ.
    let tilted = rotation::mul(&P_BODY_TO_CAMERA, &rotation::rz(1e-9));
    let (_, c2) = propagation::opk_with_covariance(EXAMPLE, &cov, &tilted).unwrap();
    let s2 = propagation::sigmas(&c2);
    assert!(
        s.iter().zip(&s2).all(|(a, b)| close(*a, *b, 1e-4)),
        "{s:?} {s2:?}"
    );
}

/// splitmix64 (Steele, Lea & Flood 2014): a small, self-contained, seeded generator for the test.
struct SplitMix64(u64);

impl SplitMix64 {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in (0, 1).
    fn uniform(&mut self) -> f64 {
        ((self.next_u64() >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }

    /// Two independent standard normals (Box–Muller).
    fn normal_pair(&mut self) -> (f64, f64) {
        let r = (-2.0 * self.uniform().ln()).sqrt();
        let (s, c) = (std::f64::consts::TAU * self.uniform()).sin_cos();
        (r * c, r * s)
    }
}

#[test]
fn thesis_example_by_monte_carlo() {
    // attitude.md §3.4: 10⁶ samples gave σ = 18.3°, 5.5°, 20.1° and mean offsets +3.6°, +1.3°, +3.6°.
    // 200 000 samples keep the test quick; the standard error of σ is then ≈ σ/√(2N) < 0.04°.
    let mut rng = SplitMix64(0x5EED_2001);
    let nominal = angles::omega_phi_kappa_from_roll_pitch_yaw(EXAMPLE, &P_BODY_TO_CAMERA);
    let n = 200_000;
    let (mut sum, mut sum_sq) = ([0.0f64; 3], [0.0f64; 3]);
    for _ in 0..n {
        let (a, b) = rng.normal_pair();
        let (c, _) = rng.normal_pair();
        let sample = RollPitchYaw {
            roll_deg: EXAMPLE.roll_deg + EXAMPLE_SIGMA[0] * a,
            pitch_deg: EXAMPLE.pitch_deg + EXAMPLE_SIGMA[1] * b,
            yaw_deg: EXAMPLE.yaw_deg + EXAMPLE_SIGMA[2] * c,
        };
        let OmegaPhiKappa {
            omega_deg,
            phi_deg,
            kappa_deg,
        } = angles::omega_phi_kappa_from_roll_pitch_yaw(sample, &P_BODY_TO_CAMERA);
        let d = [
            circular::wrap_180(omega_deg - nominal.omega_deg),
            circular::wrap_180(phi_deg - nominal.phi_deg),
            circular::wrap_180(kappa_deg - nominal.kappa_deg),
        ];
        for i in 0..3 {
            sum[i] += d[i];
            sum_sq[i] += d[i] * d[i];
        }
    }
    let nf = n as f64;
    let mean: Vec<f64> = sum.iter().map(|s| s / nf).collect();
    let sigma: Vec<f64> = (0..3)
        .map(|i| (sum_sq[i] / nf - mean[i] * mean[i]).sqrt())
        .collect();
    println!("Monte Carlo ({n} samples): σ = {sigma:?}, mean offset = {mean:?}");
    assert!(
        close(sigma[0], 18.3, 0.2) && close(sigma[1], 5.5, 0.2) && close(sigma[2], 20.1, 0.2),
        "{sigma:?}"
    );
    assert!(
        close(mean[0], 3.6, 0.3) && close(mean[1], 1.3, 0.3) && close(mean[2], 3.6, 0.3),
        "{mean:?}"
    );
    // The thesis' "around 18°, 5°, 20°".
    assert!(close(sigma[0], 18.0, 1.0) && close(sigma[1], 5.0, 1.0) && close(sigma[2], 20.0, 1.0));
}

const G: f64 = 9.806_65;
const M_LL: [f64; 3] = [3756.222, 15815.941, -53170.544];

#[test]
fn magnetic_vector_of_the_test_field() {
    // F = 55 600 nT, I = 73°, D = 13.36°.
    let (f, i, d) = (55_600.0f64, 73.0f64.to_radians(), 13.36f64.to_radians());
    let h = f * i.cos();
    let m = [h * d.sin(), h * d.cos(), -f * i.sin()];
    for (a, b) in m.iter().zip(M_LL) {
        assert!(close(*a, b, 1e-3), "{m:?}");
    }
}

#[test]
fn accelerometer_and_magnetometer_vectors() {
    // attitude.md §3.2 table: (roll, pitch, A) → f_b, m_b, α_m; A = α_m + D.
    /// (roll, pitch, A), f_b, m_b, α_m.
    type Row = ([f64; 3], [f64; 3], [f64; 3], f64);
    let rows: [Row; 4] = [
        (
            [0.0, 0.0, 0.0],
            [0.0, 0.0, 9.80665],
            [3756.222, 15815.941, -53170.544],
            346.64,
        ),
        (
            [-5.0, 10.0, 45.0],
            [0.84172, 1.70291, 9.62091],
            [-13268.230, 4396.387, -53814.365],
            31.64,
        ),
        (
            [30.0, -20.0, 123.4],
            [-4.60762, -3.35407, 7.98063],
            [12708.973, 12950.842, -52555.853],
            110.04,
        ),
        (
            [2.0, 20.0, 285.0],
            [-0.32161, 3.35407, 9.20962],
            [17988.580, -17748.220, -49525.465],
            271.64,
        ),
    ];
    for (rpa, f_expected, m_expected, alpha) in rows {
        let r = angles::body_rotation(RollPitchYaw {
            roll_deg: rpa[0],
            pitch_deg: rpa[1],
            yaw_deg: -rpa[2],
        });
        let f = rotation::mul_vec(&r, &[0.0, 0.0, G]);
        let m = rotation::mul_vec(&r, &M_LL);
        for (a, b) in f.iter().zip(f_expected) {
            assert!(close(*a, b, 1e-5), "f {f:?}");
        }
        for (a, b) in m.iter().zip(m_expected) {
            assert!(close(*a, b, 2e-3), "m {m:?}");
        }
        let rp = tilt::roll_pitch_from_accelerometers(f).unwrap();
        assert!(
            close(rp.roll_deg, rpa[0], 1e-6) && close(rp.pitch_deg, rpa[1], 1e-6),
            "{rp:?}"
        );
        let az = tilt::tilt_compensated_azimuth(m, rp).unwrap();
        assert!(close(az, alpha, 0.005), "α {az}");
        assert!(angle_close(az + 13.36, rpa[2], 1e-6), "A = α + D: {az}");
    }
}

#[test]
fn thesis_level_formula_is_wrong_off_level() {
    // §3.1: eq. 4.2 θ = −arctan(g_y/g_z) gives 22.80° at φ = 30°, θ = −20°; the atan2 form is exact.
    let r = angles::body_rotation(RollPitchYaw {
        roll_deg: 30.0,
        pitch_deg: -20.0,
        yaw_deg: 0.0,
    });
    let f = rotation::mul_vec(&r, &[0.0, 0.0, G]);
    let thesis = -(f[1] / f[2]).atan().to_degrees();
    assert!(close(thesis, 22.80, 0.01), "{thesis}");
    let rp = tilt::roll_pitch_from_accelerometers(f).unwrap();
    assert!(close(rp.pitch_deg, -20.0, 1e-9) && close(rp.roll_deg, 30.0, 1e-9));
}

#[test]
fn tilt_errors() {
    let vertical = RollPitch {
        roll_deg: 0.0,
        pitch_deg: 90.0,
    };
    assert!(matches!(
        tilt::tilt_compensated_azimuth(M_LL, vertical),
        Err(TiltError::VerticalLineOfSight { .. })
    ));
    assert_eq!(
        tilt::roll_pitch_from_accelerometers([0.0; 3]),
        Err(TiltError::NoGravity)
    );
    assert_eq!(
        tilt::roll_pitch_from_accelerometers([f64::NAN, 0.0, 1.0]),
        Err(TiltError::NoGravity)
    );
    let level = RollPitch {
        roll_deg: 0.0,
        pitch_deg: 0.0,
    };
    assert_eq!(
        tilt::tilt_compensated_azimuth([0.0; 3], level),
        Err(TiltError::NoField)
    );
    assert_eq!(
        tilt::tilt_compensated_azimuth([0.0, 0.0, -5.0], level),
        Err(TiltError::NoHorizontalField)
    );
}

#[test]
fn circular_mean_vectors() {
    // attitude.md §3.3.
    let a = circular::circular_mean(&[359.0, 1.0]).unwrap();
    assert!(
        angle_close(a.mean_deg, 0.0, 1e-9) && (0.0..360.0).contains(&a.mean_deg),
        "{a:?}"
    );
    let b = circular::circular_mean(&[270.0, -90.0]).unwrap();
    assert!(
        close(b.mean_deg, 270.0, 1e-9)
            && close(b.resultant_length, 1.0, 1e-12)
            && close(b.spread_deg, 0.0, 1e-5)
    );
    let c = circular::circular_mean(&[350.0, 10.0, 30.0]).unwrap();
    assert!(close(c.mean_deg, 10.0, 1e-9), "{c:?}");
    assert!(close(c.resultant_length, 0.959_795, 1e-6), "{c:?}");
    assert!(close(c.spread_deg, 16.414, 1e-3), "{c:?}");
    // The naive mean of 359 and 1 would be 180.
    assert!(!close(a.mean_deg, 180.0, 1.0));
    // Weights: a heavier 30° pulls the mean towards it.
    let w = circular::weighted_circular_mean([(350.0, 1.0), (10.0, 1.0), (30.0, 2.0)]).unwrap();
    assert!(w.mean_deg > 10.0 && w.mean_deg < 30.0);
}

#[test]
fn circular_mean_errors() {
    assert_eq!(circular::circular_mean(&[]), Err(CircularError::Empty));
    assert!(matches!(
        circular::circular_mean(&[0.0, 180.0]),
        Err(CircularError::NoMeanDirection { .. })
    ));
    assert_eq!(
        circular::circular_mean(&[1.0, f64::NAN]),
        Err(CircularError::BadInput { index: 1 })
    );
    assert_eq!(
        circular::weighted_circular_mean([(1.0, 0.0)]),
        Err(CircularError::ZeroWeight)
    );
    assert_eq!(circular::wrap_180(190.0), -170.0);
    assert_eq!(circular::wrap_180(-180.0), 180.0);
}
