//! The reader of a PhotoModeler "Bundle Soln" text export (the format DBAT's `loadpm.m` reads; Börlin
//! and Grussenmeyer 2013), every field checked once, every error naming the file, the line, the
//! field and the value.
//!
//! The layout, as the sxb exports show it (docs/formats.md §10 gives it in full):
//! 1. a title line (`Bundle Soln`);
//! 2. the solution tolerance and the iteration limit, optionally followed by the image width and
//!    height in pixels (this line holds no counts);
//! 3. nine default σ (photo coordinates, control, object points, camera X Y Z, camera κ φ ω);
//! 4. the default camera: f, X_p, Y_p, F_w, F_h (mm), K1, K2, K3, P1, P2; 5. its ten σ;
//! 6. one block per photo, `N` its 0-based index: `N IMAGE`, `N X Y Z κ φ ω` (m, degrees), `N` and
//!    their six σ, a covariance line (blank in these exports), `N` and the photo's ten camera values,
//!    `N` and their σ; a blank line ends the photos;
//! 7. control points `ID X Y Z σX σY σZ` (PhotoModeler's adjusted values; a negative σ marks a fixed
//!    point), then a blank line; 8. every object point in the same form, then a blank line;
//! 9. the marks `PHOTO ID x y σx σy` (pixels, origin at the image's top-left corner, y down; σ 0 for
//!    SmartPoints), then a blank line;
//! 10. optionally features (`ID COUNT ID…`) and their visibility (`PHOTO FEATURE`), checked but not
//!     used.

use std::path::Path;

/// The image sides accepted from the header [px]: the camera file's, which the imported project's
/// camera is written to (a larger side would be imported and then refused by `adjust`).
pub(crate) use crate::project::camera_file::{MAX_IMAGE_SIDE_PX, MIN_IMAGE_SIDE_PX};

/// A PhotoModeler export or control file that cannot be used.
#[derive(Debug, thiserror::Error)]
pub(crate) enum ImportError {
    #[error("{path}: cannot read: {error}")]
    Read { path: String, error: std::io::Error },
    #[error("{path}: line {line}: {message}")]
    At {
        path: String,
        line: usize,
        message: String,
    },
    #[error("{path}: {message}")]
    File { path: String, message: String },
}

/// The ten camera values of a PhotoModeler camera line: f, X_p, Y_p, F_w, F_h [mm], K1, K2, K3, P1, P2.
pub(crate) type PmCamera = [f64; 10];

/// Names of the camera line's fields, for errors.
const CAMERA_FIELDS: [&str; 10] = ["f", "xp", "yp", "fw", "fh", "k1", "k2", "k3", "p1", "p2"];

/// One photo block.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct PmPhoto {
    /// The line of `N IMAGE`.
    pub(crate) line: usize,
    pub(crate) image: String,
    /// X, Y, Z [m], κ, φ, ω [degrees], as the export orders them.
    pub(crate) outer: [f64; 6],
    pub(crate) outer_sigma: [f64; 6],
    pub(crate) inner: PmCamera,
}

/// A control or object point: PhotoModeler's adjusted coordinates and σ (negative: fixed).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct PmPoint {
    pub(crate) line: usize,
    pub(crate) id: String,
    pub(crate) xyz: [f64; 3],
    pub(crate) sigma: [f64; 3],
}

/// One mark: a point measured on a photo, in pixels.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct PmMark {
    pub(crate) line: usize,
    /// The 0-based photo index of the photo blocks.
    pub(crate) photo: usize,
    pub(crate) point: String,
    pub(crate) xy_px: [f64; 2],
    pub(crate) sigma_px: [f64; 2],
}

/// A whole export.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Export {
    pub(crate) title: String,
    /// Width and height [px] from the end of line 2, when the export has them.
    pub(crate) image_size: Option<(u32, u32)>,
    pub(crate) camera: PmCamera,
    pub(crate) photos: Vec<PmPhoto>,
    pub(crate) control: Vec<PmPoint>,
    pub(crate) points: Vec<PmPoint>,
    pub(crate) marks: Vec<PmMark>,
    /// Features listed after the marks (checked, not used).
    pub(crate) features: usize,
}

/// The export's lines, trimmed (CR LF or LF), with a cursor; line numbers are 1-based.
struct Lines<'a> {
    path: &'a Path,
    lines: Vec<&'a str>,
    next: usize,
}

impl<'a> Lines<'a> {
    fn at(&self, line: usize, message: String) -> ImportError {
        ImportError::At {
            path: self.path.display().to_string(),
            line,
            message,
        }
    }

    /// The next line and its number, or a truncation error saying what was expected.
    fn expect(&mut self, what: &str) -> Result<(usize, &'a str), ImportError> {
        match self.lines.get(self.next) {
            Some(l) => {
                self.next += 1;
                Ok((self.next, l.trim()))
            }
            None => Err(ImportError::File {
                path: self.path.display().to_string(),
                message: format!(
                    "truncated: the file ends after line {} (expected {what} next)",
                    self.lines.len()
                ),
            }),
        }
    }

    /// The next line unless the file has ended.
    fn optional(&mut self) -> Option<(usize, &'a str)> {
        let l = self.lines.get(self.next)?;
        self.next += 1;
        Some((self.next, l.trim()))
    }

    /// A line's fields as finite numbers, exactly `names.len()` of them.
    fn numbers(&self, line: usize, text: &str, names: &[&str]) -> Result<Vec<f64>, ImportError> {
        let fields: Vec<&str> = text.split_whitespace().collect();
        if fields.len() != names.len() {
            return Err(self.at(
                line,
                format!(
                    "expected {} fields ({}), found {}",
                    names.len(),
                    names.join(" "),
                    fields.len()
                ),
            ));
        }
        fields
            .iter()
            .zip(names)
            .map(|(f, n)| finite(f).ok_or_else(|| self.at(line, not_a_number(n, f))))
            .collect()
    }
}

fn finite(text: &str) -> Option<f64> {
    text.parse::<f64>().ok().filter(|v| v.is_finite())
}

fn not_a_number(field: &str, value: &str) -> String {
    format!("field {field}: expected a finite number, found {value:?}")
}

/// A 0-based index or a point id: a non-negative integer.
fn index(lines: &Lines<'_>, line: usize, field: &str, text: &str) -> Result<u64, ImportError> {
    text.parse::<u64>().map_err(|_| {
        lines.at(
            line,
            format!("field {field}: expected a non-negative integer, found {text:?}"),
        )
    })
}

/// Read and check the export at `path`.
pub(crate) fn read_export(path: &Path) -> Result<Export, ImportError> {
    let text = crate::input::read_to_string(path).map_err(|error| ImportError::Read {
        path: path.display().to_string(),
        error,
    })?;
    parse_export(&text, path)
}

/// Parse an export's text; `path` names it in errors.
pub(crate) fn parse_export(text: &str, path: &Path) -> Result<Export, ImportError> {
    let mut lines = Lines {
        path,
        lines: text.lines().collect(),
        next: 0,
    };
    let (_, title) = lines.expect("the title line (Bundle Soln)")?;
    let title = title.trim_start_matches('\u{feff}').to_string();
    let image_size = header(&mut lines)?;
    let (l, t) = lines.expect("the nine default σ")?;
    check_numbers(&lines, l, t, "default σ")?;
    let (l, t) = lines.expect("the default camera")?;
    let camera = camera_line(&lines, l, t, None)?;
    let (l, t) = lines.expect("the default camera's σ")?;
    camera_line(&lines, l, t, None)?;
    let photos = photo_blocks(&mut lines)?;
    let control = point_block(&mut lines, "control points")?;
    let points = point_block(&mut lines, "object points")?;
    let marks = mark_block(&mut lines, photos.len())?;
    let features = feature_blocks(&mut lines, photos.len())?;
    Ok(Export {
        title,
        image_size,
        camera,
        photos,
        control,
        points,
        marks,
        features,
    })
}

/// Line 2: tolerance, iteration limit, and optionally width and height [px].
fn header(lines: &mut Lines<'_>) -> Result<Option<(u32, u32)>, ImportError> {
    let (l, t) = lines.expect("the tolerance and iteration limit")?;
    let fields: Vec<&str> = t.split_whitespace().collect();
    if fields.len() != 2 && fields.len() != 4 {
        return Err(lines.at(
            l,
            format!(
                "expected 2 fields (tolerance, iteration limit) or 4 (and the image width, height in px), found {}",
                fields.len()
            ),
        ));
    }
    match finite(fields[0]) {
        Some(v) if v >= 0.0 => {}
        _ => {
            return Err(lines.at(
                l,
                format!(
                    "field tolerance: expected a finite number ≥ 0, found {:?}",
                    fields[0]
                ),
            ));
        }
    }
    index(lines, l, "iteration limit", fields[1])?;
    if fields.len() == 2 {
        return Ok(None);
    }
    let side = |field: &str, text: &str| -> Result<u32, ImportError> {
        match text.parse::<u32>() {
            Ok(v) if (MIN_IMAGE_SIDE_PX..=MAX_IMAGE_SIDE_PX).contains(&v) => Ok(v),
            _ => Err(lines.at(
                l,
                format!(
                    "field {field}: expected an image size in px from {MIN_IMAGE_SIDE_PX} to {MAX_IMAGE_SIDE_PX}, found {text:?}"
                ),
            )),
        }
    };
    Ok(Some((
        side("width", fields[2])?,
        side("height", fields[3])?,
    )))
}

/// Any number of finite numbers (at least one).
fn check_numbers(lines: &Lines<'_>, l: usize, t: &str, what: &str) -> Result<(), ImportError> {
    let fields: Vec<&str> = t.split_whitespace().collect();
    if fields.is_empty() {
        return Err(lines.at(l, format!("expected the {what}, found a blank line")));
    }
    for (k, f) in fields.iter().enumerate() {
        if finite(f).is_none() {
            return Err(lines.at(l, not_a_number(&format!("{what} {}", k + 1), f)));
        }
    }
    Ok(())
}

/// A camera line (optionally led by the photo index `photo`).
fn camera_line(
    lines: &Lines<'_>,
    l: usize,
    t: &str,
    photo: Option<usize>,
) -> Result<PmCamera, ImportError> {
    let t = strip_index(lines, l, t, photo)?;
    let v = lines.numbers(l, t, &CAMERA_FIELDS)?;
    let mut out = [0.0; 10];
    out.copy_from_slice(&v);
    Ok(out)
}

/// A photo block's line without its leading photo index, which must be `photo`.
fn strip_index<'t>(
    lines: &Lines<'_>,
    l: usize,
    t: &'t str,
    photo: Option<usize>,
) -> Result<&'t str, ImportError> {
    let Some(expected) = photo else {
        return Ok(t);
    };
    let (first, rest) = t.split_once(char::is_whitespace).unwrap_or((t, ""));
    let n = index(lines, l, "photo", first)?;
    if n != expected as u64 {
        return Err(lines.at(
            l,
            format!("field photo: {n} in the block of photo {expected} (photos are numbered 0, 1, 2, … in order)"),
        ));
    }
    Ok(rest.trim())
}

/// The photo blocks, up to the blank line after them.
fn photo_blocks(lines: &mut Lines<'_>) -> Result<Vec<PmPhoto>, ImportError> {
    let mut photos = Vec::new();
    loop {
        let (line, t) = lines.expect("a photo block or the blank line after the photos")?;
        if t.is_empty() {
            break;
        }
        let k = photos.len();
        let image = strip_index(lines, line, t, Some(k))?;
        if image.is_empty() {
            return Err(lines.at(
                line,
                "field image: blank (expected the photo's image file)".into(),
            ));
        }
        let (l, t) = lines.expect("the photo's X Y Z κ φ ω")?;
        let outer = six(
            lines,
            l,
            strip_index(lines, l, t, Some(k))?,
            ["x", "y", "z", "kappa", "phi", "omega"],
        )?;
        let (l, t) = lines.expect("the σ of the photo's X Y Z κ φ ω")?;
        let outer_sigma = six(
            lines,
            l,
            strip_index(lines, l, t, Some(k))?,
            ["sx", "sy", "sz", "skappa", "sphi", "somega"],
        )?;
        let (l, t) = lines.expect("the photo's covariance line (blank or N cXY cXZ cYZ)")?;
        if !t.is_empty() {
            lines.numbers(
                l,
                strip_index(lines, l, t, Some(k))?,
                &["cxy", "cxz", "cyz"],
            )?;
        }
        let (l, t) = lines.expect("the photo's camera")?;
        let inner = camera_line(lines, l, t, Some(k))?;
        let (l, t) = lines.expect("the σ of the photo's camera")?;
        camera_line(lines, l, t, Some(k))?;
        photos.push(PmPhoto {
            line,
            image: image.to_string(),
            outer,
            outer_sigma,
            inner,
        });
    }
    if photos.is_empty() {
        return Err(lines.at(lines.next, "no photo block before this blank line".into()));
    }
    Ok(photos)
}

fn six(lines: &Lines<'_>, l: usize, t: &str, names: [&str; 6]) -> Result<[f64; 6], ImportError> {
    let v = lines.numbers(l, t, &names)?;
    let mut out = [0.0; 6];
    out.copy_from_slice(&v);
    Ok(out)
}

/// A block of `ID X Y Z σX σY σZ` lines up to a blank line; an id appears once.
fn point_block(lines: &mut Lines<'_>, what: &str) -> Result<Vec<PmPoint>, ImportError> {
    let mut out: Vec<PmPoint> = Vec::new();
    let mut seen = std::collections::HashMap::new();
    loop {
        let (l, t) = lines.expect(&format!("the {what} or the blank line after them"))?;
        if t.is_empty() {
            return Ok(out);
        }
        let (first, rest) = t.split_once(char::is_whitespace).unwrap_or((t, ""));
        let id = index(lines, l, "point", first)?.to_string();
        let v = lines.numbers(l, rest, &["x", "y", "z", "sx", "sy", "sz"])?;
        if let Some(before) = seen.insert(id.clone(), l) {
            return Err(lines.at(
                l,
                format!("field point: {id} is listed twice among the {what} (also line {before})"),
            ));
        }
        out.push(PmPoint {
            line: l,
            id,
            xyz: [v[0], v[1], v[2]],
            sigma: [v[3], v[4], v[5]],
        });
    }
}

/// The marks, up to a blank line or the end of the file; the photo index must name a photo block.
fn mark_block(lines: &mut Lines<'_>, photos: usize) -> Result<Vec<PmMark>, ImportError> {
    let mut out = Vec::new();
    let mut seen = std::collections::HashMap::new();
    // The object points' blank line may be the file's last: then there are no marks, which is a
    // truncated export, not an empty project.
    let (mut l, mut t) = lines.expect("the marks")?;
    loop {
        if t.is_empty() {
            return Ok(out);
        }
        let fields: Vec<&str> = t.split_whitespace().collect();
        if fields.len() != 6 {
            return Err(lines.at(
                l,
                format!(
                    "expected 6 fields (photo point x y sx sy) of a mark, found {}",
                    fields.len()
                ),
            ));
        }
        let photo = index(lines, l, "photo", fields[0])?;
        if photo >= photos as u64 {
            return Err(lines.at(
                l,
                format!(
                    "field photo: {photo} is no photo of the export (it has photos 0 to {})",
                    photos - 1
                ),
            ));
        }
        let point = index(lines, l, "point", fields[1])?.to_string();
        let v = lines.numbers(l, &fields[2..].join(" "), &["x", "y", "sx", "sy"])?;
        if let Some(x) = v[..2].iter().find(|x| x.abs() > 1e6) {
            return Err(lines.at(l, format!("a mark at {x} px: expected |x|, |y| ≤ 1e6 px")));
        }
        if let Some(before) = seen.insert((photo, point.clone()), l) {
            return Err(lines.at(
                l,
                format!("point {point} is marked twice on photo {photo} (also line {before})"),
            ));
        }
        out.push(PmMark {
            line: l,
            photo: photo as usize,
            point,
            xy_px: [v[0], v[1]],
            sigma_px: [v[2], v[3]],
        });
        match lines.optional() {
            Some(next) => (l, t) = next,
            None => return Ok(out),
        }
    }
}

/// The optional feature list (`ID COUNT ID…`, COUNT checked against the ids given, never allocated
/// from) and the feature visibility (`PHOTO FEATURE`); returns the number of features.
fn feature_blocks(lines: &mut Lines<'_>, photos: usize) -> Result<usize, ImportError> {
    let mut features = 0;
    while let Some((l, t)) = lines.optional() {
        if t.is_empty() {
            break;
        }
        let fields: Vec<&str> = t.split_whitespace().collect();
        if fields.len() < 2 {
            return Err(lines.at(l, "expected a feature: ID COUNT and COUNT point ids".into()));
        }
        index(lines, l, "feature", fields[0])?;
        let count = index(lines, l, "count", fields[1])?;
        let given = (fields.len() - 2) as u64;
        if count != given {
            return Err(lines.at(
                l,
                format!("field count: {count}, but the feature lists {given} point ids"),
            ));
        }
        for f in &fields[2..] {
            index(lines, l, "point", f)?;
        }
        features += 1;
    }
    while let Some((l, t)) = lines.optional() {
        if t.is_empty() {
            break;
        }
        let fields: Vec<&str> = t.split_whitespace().collect();
        if fields.len() != 2 {
            return Err(lines.at(
                l,
                format!("expected 2 fields (photo feature), found {}", fields.len()),
            ));
        }
        let photo = index(lines, l, "photo", fields[0])?;
        if photo >= photos as u64 {
            return Err(lines.at(
                l,
                format!(
                    "field photo: {photo} is no photo of the export (it has photos 0 to {})",
                    photos - 1
                ),
            ));
        }
        index(lines, l, "feature", fields[1])?;
    }
    Ok(features)
}
