//! Pairing images with marks (postprocess.md §1.3): by order with interval checks, or by image time
//! with a camera clock offset (given or found). Times are seconds on the GPS time line (f64 since the
//! GPS epoch: 0.2 µs resolution, far below the 1 s EXIF resolution).

/// Why photos and marks cannot be paired; the message names the photo, mark or index and the fix.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{0}")]
pub(crate) struct MatchError(pub String);

/// The result of a pairing.
#[derive(Debug, Clone, PartialEq)]
pub struct Pairing {
    /// For each image (in capture order), the index of its mark, or `None` (`no_mark`).
    pub(crate) mark_of_image: Vec<Option<usize>>,
    /// Marks without an image.
    pub extra_marks: Vec<usize>,
    /// camera − GPS, seconds (`exif` only).
    pub offset_s: Option<f64>,
    /// Per image, image time − offset − mark time, seconds (when both are known).
    pub(crate) residual_s: Vec<Option<f64>>,
}

/// `match = "order"`: image i ↔ mark i. Checks equal counts and, where the images have times, that
/// consecutive intervals agree within `tolerance_s`. The first violation names the index and the likely
/// cause.
pub(crate) fn by_order(
    image_names: &[String],
    image_times: &[Option<f64>],
    mark_numbers: &[u64],
    mark_times: &[f64],
    tolerance_s: f64,
) -> Result<Pairing, MatchError> {
    let n = image_names.len().min(mark_times.len());
    // match = "exif" needs camera times: without them the advice would send the user nowhere.
    let advice = if image_times.iter().any(Option::is_some) {
        "try match = \"exif\""
    } else {
        "the images carry no EXIF time, so match = \"exif\" cannot pair them: list only the photos that have a mark"
    };
    for i in 1..n {
        if let (Some(a), Some(b)) = (image_times[i - 1], image_times[i]) {
            let di = b - a;
            let dm = mark_times[i] - mark_times[i - 1];
            if (di - dm).abs() > tolerance_s {
                return Err(MatchError(format!(
                    "pairing by order fails at index {i}: image interval {} → {} is {di:.3} s but mark \
                     interval {} → {} is {dm:.3} s (tolerance {tolerance_s} s); mark {} has no image, or {} \
                     no mark; {advice}",
                    image_names[i - 1],
                    image_names[i],
                    mark_numbers[i - 1],
                    mark_numbers[i],
                    mark_numbers[i],
                    image_names[i]
                )));
            }
        }
    }
    if image_names.len() != mark_times.len() {
        let (what, which) = if image_names.len() > mark_times.len() {
            ("image", image_names[n].clone())
        } else {
            ("mark", format!("mark {}", mark_numbers[n]))
        };
        return Err(MatchError(format!(
            "pairing by order: {} images but {} marks; the first unpaired {what} is {which} (index {n}); \
             {advice}",
            image_names.len(),
            mark_times.len()
        )));
    }
    let residual_s = (0..n).map(|_| None).collect();
    Ok(Pairing {
        mark_of_image: (0..n).map(Some).collect(),
        extra_marks: Vec::new(),
        offset_s: None,
        residual_s,
    })
}

/// The candidate offset (every image − mark difference) with the most differences within tolerance,
/// refined later by the median of the matched differences (§1.3 `auto`).
pub(crate) fn auto_offset(
    image_times: &[f64],
    mark_times: &[f64],
    tolerance_s: f64,
) -> Option<f64> {
    let mut d: Vec<f64> = image_times
        .iter()
        .flat_map(|i| mark_times.iter().map(move |m| i - m))
        .collect();
    if d.is_empty() {
        return None;
    }
    d.sort_by(f64::total_cmp);
    // Sliding window of width 2·tolerance: the densest cluster of differences.
    let (mut best, mut best_count, mut hi) = (0usize, 0usize, 0usize);
    for lo in 0..d.len() {
        while hi < d.len() && d[hi] - d[lo] <= 2.0 * tolerance_s {
            hi += 1;
        }
        if hi - lo > best_count {
            best_count = hi - lo;
            best = lo;
        }
    }
    let cluster = &d[best..best + best_count];
    Some(cluster[cluster.len() / 2])
}

fn median(v: &mut [f64]) -> Option<f64> {
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    let mid = v.len() / 2;
    Some(if v.len() % 2 == 1 {
        v[mid]
    } else {
        0.5 * (v[mid - 1] + v[mid])
    })
}

/// Per image its mark (or none) and its time residual.
type PairsAndResiduals = (Vec<Option<usize>>, Vec<Option<f64>>);

/// One-to-one matching in time order at a given offset. Marks flagged as bounces are never preferred:
/// they are matched only when no other mark is within tolerance.
fn pair_at(
    image_names: &[String],
    image_times: &[f64],
    mark_times: &[f64],
    bounce: &[bool],
    offset: f64,
    tolerance_s: f64,
) -> Result<PairsAndResiduals, MatchError> {
    let mut taken = vec![false; mark_times.len()];
    let mut pairs = Vec::with_capacity(image_times.len());
    let mut residuals = Vec::with_capacity(image_times.len());
    for (i, &ti) in image_times.iter().enumerate() {
        let t = ti - offset;
        let lo = mark_times.partition_point(|&m| m < t - tolerance_s);
        let candidates: Vec<usize> = (lo..mark_times.len())
            .take_while(|&j| mark_times[j] <= t + tolerance_s)
            .filter(|&j| !taken[j])
            .collect();
        let primary: Vec<usize> = candidates.iter().copied().filter(|&j| !bounce[j]).collect();
        if primary.len() > 1 {
            return Err(MatchError(format!(
                "image {} (camera time − offset = {t:.3} s): marks {} are all within {tolerance_s} s; \
                 two marks within tolerance of one image cannot be paired",
                image_names[i],
                primary
                    .iter()
                    .map(|j| j.to_string())
                    .collect::<Vec<_>>()
                    .join(", ")
            )));
        }
        let chosen = primary.first().or(candidates.first()).copied();
        if let Some(j) = chosen {
            taken[j] = true;
            residuals.push(Some(t - mark_times[j]));
        } else {
            residuals.push(None);
        }
        pairs.push(chosen);
    }
    Ok((pairs, residuals))
}

/// `match = "exif"`: one-to-one in time order, with `offset_s` (camera − GPS) given or found.
pub(crate) fn by_time(
    image_names: &[String],
    image_times: &[f64],
    mark_times: &[f64],
    bounce: &[bool],
    offset_s: Option<f64>,
    tolerance_s: f64,
) -> Result<Pairing, MatchError> {
    let offset = match offset_s {
        Some(o) => o,
        None => {
            let primary: Vec<f64> = mark_times
                .iter()
                .zip(bounce)
                .filter(|(_, b)| !**b)
                .map(|(t, _)| *t)
                .collect();
            let first = auto_offset(image_times, &primary, tolerance_s).ok_or_else(|| {
                MatchError("camera_clock_offset_s = \"auto\" needs images and marks".to_string())
            })?;
            let (_, residuals) = pair_at(
                image_names,
                image_times,
                mark_times,
                bounce,
                first,
                tolerance_s,
            )?;
            let mut matched: Vec<f64> = residuals.iter().flatten().map(|r| r + first).collect();
            median(&mut matched).unwrap_or(first)
        }
    };
    let (mark_of_image, residual_s) = pair_at(
        image_names,
        image_times,
        mark_times,
        bounce,
        offset,
        tolerance_s,
    )?;
    let mut used = vec![false; mark_times.len()];
    for j in mark_of_image.iter().flatten() {
        used[*j] = true;
    }
    Ok(Pairing {
        extra_marks: (0..mark_times.len()).filter(|j| !used[*j]).collect(),
        mark_of_image,
        offset_s: Some(offset),
        residual_s,
    })
}

/// ±hh:mm:ss.s (§1.3 "Reported: the offset as ±hh:mm:ss.s").
pub(crate) fn format_offset(seconds: f64) -> String {
    let sign = if seconds < 0.0 { '-' } else { '+' };
    let tenths = (seconds.abs() * 10.0).round() as u64;
    format!(
        "{sign}{:02}:{:02}:{:02}.{}",
        tenths / 36_000,
        tenths / 600 % 60,
        tenths / 10 % 60,
        tenths % 10
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names(n: usize) -> Vec<String> {
        (0..n).map(|i| format!("IMG_{:04}", 100 + i)).collect()
    }

    #[test]
    fn exif_finds_orphan_image_and_extra_mark() {
        // postprocess.md §7.2: delete one mark and add one bounce.
        let truth: Vec<f64> = (0..20)
            .map(|i| 1000.0 + 7.3 * i as f64 + 0.01 * (i * i) as f64)
            .collect();
        let camera_offset = 3600.0 * 2.0 + 18.0 + 0.4;
        let images: Vec<f64> = truth.iter().map(|t| (t + camera_offset).floor()).collect();
        let mut marks = truth.clone();
        marks.remove(13);
        marks.insert(5, truth[4] + 0.05); // a bounce after mark 4
        let bounce: Vec<bool> = (0..marks.len())
            .map(|j| j > 0 && marks[j] - marks[j - 1] < 0.2)
            .collect();
        let n = names(20);
        let p = by_time(&n, &images, &marks, &bounce, None, 1.5).expect("pairs");
        assert_eq!(p.mark_of_image.iter().filter(|m| m.is_none()).count(), 1);
        assert_eq!(p.mark_of_image[13], None);
        assert_eq!(p.extra_marks, vec![5]);
        assert!((p.offset_s.expect("offset") - camera_offset).abs() < 1.0);
        assert_eq!(format_offset(-7218.44), "-02:00:18.4");
        // By order the same data fails, naming the index.
        let numbers: Vec<u64> = (1..=marks.len() as u64).collect();
        let times: Vec<Option<f64>> = images.iter().map(|t| Some(*t)).collect();
        let e = by_order(&n, &times, &numbers, &marks, 1.5).expect_err("order");
        assert!(e.to_string().contains("index 5"), "{e}");
        assert!(e.to_string().contains("try match = \"exif\""), "{e}");
    }

    #[test]
    fn order_without_times_checks_counts() {
        let n = names(3);
        let p = by_order(&n, &[None, None, None], &[1, 2, 3], &[0.0, 5.0, 9.0], 1.5).expect("ok");
        assert_eq!(p.mark_of_image, vec![Some(0), Some(1), Some(2)]);
        let e = by_order(&n, &[None, None, None], &[1, 2], &[0.0, 5.0], 1.5).expect_err("short");
        assert!(
            e.to_string().contains("3 images but 2 marks") && e.to_string().contains("IMG_0102"),
            "{e}"
        );
    }

    #[test]
    fn two_marks_for_one_image_is_an_error() {
        let n = names(1);
        let e =
            by_time(&n, &[10.0], &[9.5, 10.5], &[false, false], Some(0.0), 1.5).expect_err("two");
        assert!(e.to_string().contains("two marks within tolerance"), "{e}");
    }
}
