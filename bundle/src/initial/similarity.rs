//! The least-squares similarity `y ≈ s·R·x + t` between two sets of ≥ 3 corresponding points
//! (Umeyama 1991, Theorem and eqs. 40–42; Horn 1987 in closed form). With the scale held at 1 it is
//! the rigid motion of the absolute orientation that P3P needs; with the scale free, the 7-parameter
//! transformation that places a relatively oriented block on the control.

use nalgebra::{Matrix3, Vector3};

/// `y = scale·rotation·x + translation`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Similarity {
    pub scale: f64,
    pub rotation: Matrix3<f64>,
    pub translation: Vector3<f64>,
}

impl Similarity {
    pub fn apply(&self, x: &Vector3<f64>) -> Vector3<f64> {
        self.rotation * x * self.scale + self.translation
    }
}

/// Why no similarity was found.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SimilarityFailure {
    #[error("{0} point pairs (a similarity needs 3, not on one line)")]
    TooFewPoints(usize),
    #[error("the points are (nearly) collinear or coincident")]
    Degenerate,
}

/// Umeyama's estimate of the similarity from `x` to `y`; `with_scale = false` keeps s = 1.
pub fn fit(
    x: &[Vector3<f64>],
    y: &[Vector3<f64>],
    with_scale: bool,
) -> Result<Similarity, SimilarityFailure> {
    let n = x.len();
    if n < 3 || y.len() != n {
        return Err(SimilarityFailure::TooFewPoints(n.min(y.len())));
    }
    let mx = x.iter().sum::<Vector3<f64>>() / n as f64;
    let my = y.iter().sum::<Vector3<f64>>() / n as f64;
    let mut cov = Matrix3::zeros();
    let mut var_x = 0.0;
    for (a, b) in x.iter().zip(y) {
        cov += (b - my) * (a - mx).transpose();
        var_x += (a - mx).norm_squared();
    }
    cov /= n as f64;
    var_x /= n as f64;
    let svd = cov.svd(true, true);
    let (Some(u), Some(v_t)) = (svd.u, svd.v_t) else {
        return Err(SimilarityFailure::Degenerate);
    };
    let d = &svd.singular_values;
    let mut order = [0usize, 1, 2];
    order.sort_by(|&i, &j| d[j].total_cmp(&d[i]));
    // Rank ≥ 2 is needed (eq. 43): collinear points leave the rotation about their line free.
    if d[order[0]].is_nan()
        || d[order[0]] <= 0.0
        || d[order[1]] <= 1e-12 * d[order[0]]
        || var_x.is_nan()
        || var_x <= 0.0
    {
        return Err(SimilarityFailure::Degenerate);
    }
    let mut s_sign = Matrix3::identity();
    if u.determinant() * v_t.determinant() < 0.0 {
        s_sign[(order[2], order[2])] = -1.0;
    }
    let rotation = u * s_sign * v_t;
    let scale = if with_scale {
        (0..3).map(|k| d[k] * s_sign[(k, k)]).sum::<f64>() / var_x
    } else {
        1.0
    };
    let translation = my - rotation * mx * scale;
    Ok(Similarity {
        scale,
        rotation,
        translation,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rotation;

    #[test]
    fn a_similarity_is_recovered_exactly_and_a_line_is_refused() {
        let r = rotation::exp(&Vector3::new(0.3, -1.2, 2.5));
        let t = Vector3::new(100.0, -20.0, 3.0);
        let x: Vec<Vector3<f64>> = (0..6)
            .map(|k| {
                let k = k as f64;
                Vector3::new(k.sin() * 3.0, (k * 1.7).cos(), k * 0.4 - 1.0)
            })
            .collect();
        let y: Vec<Vector3<f64>> = x.iter().map(|p| r * p * 2.5 + t).collect();
        let s = fit(&x, &y, true).expect("a similarity");
        assert!((s.scale - 2.5).abs() < 1e-12);
        assert!((s.rotation - r).norm() < 1e-12);
        assert!((s.translation - t).norm() < 1e-10);
        let rigid =
            fit(&x, &x.iter().map(|p| r * p + t).collect::<Vec<_>>(), false).expect("rigid");
        assert!((rigid.rotation - r).norm() < 1e-12 && rigid.scale == 1.0);
        let line: Vec<Vector3<f64>> = (0..4).map(|k| Vector3::x() * k as f64).collect();
        assert_eq!(fit(&line, &line, true), Err(SimilarityFailure::Degenerate));
        assert_eq!(
            fit(&x[..2], &y[..2], true),
            Err(SimilarityFailure::TooFewPoints(2))
        );
    }
}
