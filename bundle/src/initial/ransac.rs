//! Deterministic seeded LO-RANSAC (Fischler and Bolles 1981; Chum, Matas and Kittler 2003): minimal
//! samples from a seeded SplitMix64 stream, so that a project orients the same way every run; each new
//! best consensus is locally optimised by re-estimating from all its inliers and re-counting, repeated
//! while the consensus grows (Chum et al. 2003, §3, the "iterative" local optimisation). The number of
//! samples follows the standard bound `N = log(1 − p) / log(1 − wˢ)` (Fischler and Bolles 1981, §IV.B)
//! with the best inlier ratio w found so far.

/// SplitMix64 (Steele, Lea and Flood 2014): tiny, seeded, the same stream on every platform.
#[derive(Debug, Clone)]
pub struct Sampler(u64);

impl Sampler {
    pub fn new(seed: u64) -> Self {
        Sampler(seed ^ 0x6A09_E667_F3BC_C908)
    }

    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// `k` distinct indices below `n` (k ≤ n), in `out`.
    pub fn sample(&mut self, n: usize, k: usize, out: &mut Vec<usize>) {
        out.clear();
        while out.len() < k.min(n) {
            let i = (self.next_u64() % n as u64) as usize;
            if !out.contains(&i) {
                out.push(i);
            }
        }
    }
}

/// What a robust loop fits: hypotheses from minimal samples, residuals, and a least-squares refit.
pub trait Estimator {
    type Model: Clone;
    /// Size of a minimal sample.
    fn sample_size(&self) -> usize;
    /// Number of data.
    fn len(&self) -> usize;
    fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// Every model the minimal sample gives (P3P has up to four).
    fn hypotheses(&self, sample: &[usize]) -> Vec<Self::Model>;
    /// Residual of datum `k` under `model`, in the unit of the threshold (pixels); infinite when the
    /// model cannot explain it at all (a point behind the camera).
    fn residual(&self, model: &Self::Model, k: usize) -> f64;
    /// Least-squares re-estimate from the inliers (the local optimisation), or `None`.
    fn refine(&self, model: &Self::Model, inliers: &[usize]) -> Option<Self::Model>;
}

/// The knobs of a robust loop.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Settings {
    /// Inlier threshold, in the residuals' unit.
    pub threshold: f64,
    /// Probability of having drawn at least one all-inlier sample when the loop stops.
    pub confidence: f64,
    pub min_iterations: usize,
    pub max_iterations: usize,
    pub seed: u64,
}

impl Settings {
    pub fn new(threshold: f64, seed: u64) -> Self {
        Settings {
            threshold,
            confidence: 0.9999,
            min_iterations: 20,
            max_iterations: 2000,
            seed,
        }
    }
}

/// The best consensus: its model, the inliers' indices, and how many samples were drawn.
#[derive(Debug, Clone, PartialEq)]
pub struct Consensus<M> {
    pub model: M,
    pub inliers: Vec<usize>,
    pub samples: usize,
}

/// A consensus: the inliers' indices and the sum of their squared residuals.
type Score = (Vec<usize>, f64);

/// Inliers of `model` and the sum of their squared residuals (ties go to the tighter fit, as MSAC).
fn score<E: Estimator>(e: &E, model: &E::Model, threshold: f64) -> Score {
    let mut inliers = Vec::new();
    let mut sq = 0.0;
    for k in 0..e.len() {
        let r = e.residual(model, k);
        if r <= threshold {
            inliers.push(k);
            sq += r * r;
        }
    }
    (inliers, sq)
}

fn better(a: &Score, b: &Score) -> bool {
    a.0.len() > b.0.len() || (a.0.len() == b.0.len() && a.1 < b.1)
}

/// Samples needed for `confidence` with inlier ratio `w` and sample size `s`.
pub fn required_samples(w: f64, s: usize, confidence: f64) -> f64 {
    let all_in = w.powi(s as i32);
    if all_in >= 1.0 {
        return 0.0;
    }
    if all_in <= 0.0 {
        return f64::INFINITY;
    }
    (1.0 - confidence).ln() / (1.0 - all_in).ln()
}

/// At most `m` indices below `n`, evenly spread (all of them when n ≤ m): the subset a robust loop
/// searches on when there are many data; its model is then refined on all the inliers.
pub fn spread_subset(n: usize, m: usize) -> Vec<usize> {
    if n <= m {
        return (0..n).collect();
    }
    (0..m).map(|k| k * n / m).collect()
}

/// LO-RANSAC over `e`; `None` when no sample gave a model.
pub fn lo_ransac<E: Estimator>(e: &E, s: &Settings) -> Option<Consensus<E::Model>> {
    let n = e.len();
    let k = e.sample_size();
    if n < k {
        return None;
    }
    let mut sampler = Sampler::new(s.seed);
    let mut sample = Vec::with_capacity(k);
    let mut best: Option<(E::Model, Score)> = None;
    let mut drawn = 0;
    while drawn < s.max_iterations {
        let w = best
            .as_ref()
            .map_or(0.0, |(_, sc)| sc.0.len() as f64 / n as f64);
        if drawn >= s.min_iterations && (drawn as f64) >= required_samples(w, k, s.confidence) {
            break;
        }
        drawn += 1;
        sampler.sample(n, k, &mut sample);
        for m in e.hypotheses(&sample) {
            let sc = score(e, &m, s.threshold);
            if best.as_ref().is_some_and(|(_, b)| !better(&sc, b)) {
                continue;
            }
            best = Some(local_optimisation(e, m, sc, s.threshold));
        }
        // An exhaustive loop when there are fewer distinct samples than the bound asks for is not
        // needed: the bound is met quickly at the inlier ratios where a small n matters.
    }
    best.map(|(model, (inliers, _))| Consensus {
        model,
        inliers,
        samples: drawn,
    })
}

/// Re-estimate from the inliers and re-count while the consensus improves (at most 8 times).
fn local_optimisation<E: Estimator>(
    e: &E,
    mut model: E::Model,
    mut sc: Score,
    threshold: f64,
) -> (E::Model, Score) {
    for _ in 0..8 {
        let Some(m) = e.refine(&model, &sc.0) else {
            break;
        };
        let next = score(e, &m, threshold);
        if !better(&next, &sc) {
            break;
        }
        (model, sc) = (m, next);
    }
    (model, sc)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A line y = a·x + b through 2-point samples, refit by least squares.
    struct Line<'a>(&'a [(f64, f64)]);

    impl Estimator for Line<'_> {
        type Model = (f64, f64);
        fn sample_size(&self) -> usize {
            2
        }
        fn len(&self) -> usize {
            self.0.len()
        }
        fn hypotheses(&self, s: &[usize]) -> Vec<(f64, f64)> {
            let ((x0, y0), (x1, y1)) = (self.0[s[0]], self.0[s[1]]);
            if x0 == x1 {
                return Vec::new();
            }
            let a = (y1 - y0) / (x1 - x0);
            vec![(a, y0 - a * x0)]
        }
        fn residual(&self, m: &(f64, f64), k: usize) -> f64 {
            let (x, y) = self.0[k];
            (y - m.0 * x - m.1).abs()
        }
        fn refine(&self, _: &(f64, f64), inl: &[usize]) -> Option<(f64, f64)> {
            let n = inl.len() as f64;
            let (sx, sy) = inl
                .iter()
                .fold((0.0, 0.0), |(a, b), &k| (a + self.0[k].0, b + self.0[k].1));
            let (mx, my) = (sx / n, sy / n);
            let (sxx, sxy) = inl.iter().fold((0.0, 0.0), |(a, b), &k| {
                let (dx, dy) = (self.0[k].0 - mx, self.0[k].1 - my);
                (a + dx * dx, b + dx * dy)
            });
            (sxx > 0.0).then(|| (sxy / sxx, my - sxy / sxx * mx))
        }
    }

    /// 100 points on y = 2x + 1 with ±0.01 noise, 30 of them replaced by gross outliers: the loop finds
    /// exactly the 70 inliers, the line to 1e-2, and the same result for the same seed.
    #[test]
    fn seeded_lo_ransac_finds_the_inliers_among_30_percent_outliers() {
        let mut sm = Sampler::new(5);
        let mut data = Vec::new();
        for k in 0..100 {
            let x = k as f64 * 0.1;
            let noise = ((sm.next_u64() % 2001) as f64 / 1000.0 - 1.0) * 0.01;
            let y = if k % 10 < 3 {
                50.0 + x * 3.0
            } else {
                2.0 * x + 1.0 + noise
            };
            data.push((x, y));
        }
        let s = Settings::new(0.05, 42);
        let c = lo_ransac(&Line(&data), &s).expect("a line");
        assert_eq!(c.inliers.len(), 70);
        assert!(c.inliers.iter().all(|k| k % 10 >= 3));
        assert!(
            (c.model.0 - 2.0).abs() < 1e-2 && (c.model.1 - 1.0).abs() < 1e-2,
            "{:?}",
            c.model
        );
        assert_eq!(lo_ransac(&Line(&data), &s), Some(c.clone()));
        // The bound: 70 % inliers, samples of 2, 0.9999 → ln(1e-4)/ln(0.51) = 13.68 samples; the minimum
        // of 20 applies.
        assert!((required_samples(0.7, 2, 0.9999) - 13.678).abs() < 0.001);
        assert_eq!(c.samples, 20);
    }
}
