//! COLMAP's text model: `cameras.txt`, `images.txt`, `points3D.txt` (colmap/colmap
//! `src/base/reconstruction.cc`, `WriteCamerasText`/`ReadCamerasText` and the image and point
//! equivalents, 3.8; `scripts/python/read_write_model.py`). Fields are separated by single spaces, `#`
//! starts a comment line, and each image takes two lines, the second (its 2-D points as `X Y
//! POINT3D_ID` triples, −1 for none) possibly empty. Numbers are written in Rust's shortest round-trip
//! form, which COLMAP's `std::stod` reads back to the same double.

use std::fmt::Write as _;
use std::path::Path;

use super::model::{
    Camera, Image, Model, ModelError, Point2D, Point3D, TrackElement, model_by_name, model_names,
};

/// The three files' text.
pub(crate) fn write(model: &Model) -> [(&'static str, String); 3] {
    let mut cams = String::from(
        "# Camera list with one line of data per camera:\n#   CAMERA_ID, MODEL, WIDTH, HEIGHT, PARAMS[]\n",
    );
    let _ = writeln!(cams, "# Number of cameras: {}", model.cameras.len());
    for c in &model.cameras {
        let _ = write!(cams, "{} {} {} {}", c.id, c.model, c.width, c.height);
        for p in &c.params {
            let _ = write!(cams, " {p}");
        }
        cams.push('\n');
    }
    let observations: usize = model.images.iter().map(|i| i.points.len()).sum();
    let mut ims = String::from(
        "# Image list with two lines of data per image:\n#   IMAGE_ID, QW, QX, QY, QZ, TX, TY, TZ, CAMERA_ID, NAME\n#   POINTS2D[] as (X, Y, POINT3D_ID)\n",
    );
    let _ = writeln!(
        ims,
        "# Number of images: {}, mean observations per image: {}",
        model.images.len(),
        mean(observations, model.images.len())
    );
    for im in &model.images {
        let [qw, qx, qy, qz] = im.qvec;
        let [tx, ty, tz] = im.tvec;
        let _ = writeln!(
            ims,
            "{} {qw} {qx} {qy} {qz} {tx} {ty} {tz} {} {}",
            im.id, im.camera, im.name
        );
        let pts: Vec<String> = im
            .points
            .iter()
            .map(|p| {
                let id = p.point3d.map_or("-1".to_string(), |i| i.to_string());
                format!("{} {} {id}", p.x, p.y)
            })
            .collect();
        let _ = writeln!(ims, "{}", pts.join(" "));
    }
    let track_total: usize = model.points.iter().map(|p| p.track.len()).sum();
    let mut pts = String::from(
        "# 3D point list with one line of data per point:\n#   POINT3D_ID, X, Y, Z, R, G, B, ERROR, TRACK[] as (IMAGE_ID, POINT2D_IDX)\n",
    );
    let _ = writeln!(
        pts,
        "# Number of points: {}, mean track length: {}",
        model.points.len(),
        mean(track_total, model.points.len())
    );
    for p in &model.points {
        let [x, y, z] = p.xyz;
        let [r, g, b] = p.rgb;
        let _ = write!(pts, "{} {x} {y} {z} {r} {g} {b} {}", p.id, p.error);
        for t in &p.track {
            let _ = write!(pts, " {} {}", t.image, t.point2d);
        }
        pts.push('\n');
    }
    [
        ("cameras.txt", cams),
        ("images.txt", ims),
        ("points3D.txt", pts),
    ]
}

fn mean(total: usize, n: usize) -> f64 {
    if n == 0 { 0.0 } else { total as f64 / n as f64 }
}

/// Reads the text model in `dir`.
pub(crate) fn read(dir: &Path) -> Result<Model, ModelError> {
    let text = |name: &str| {
        let path = dir.join(name);
        crate::input::read_to_string(&path).map_err(|error| ModelError::Io {
            path: path.display().to_string(),
            error,
        })
    };
    let model = Model {
        cameras: read_cameras(&text("cameras.txt")?, &dir.join("cameras.txt"))?,
        images: read_images(&text("images.txt")?, &dir.join("images.txt"))?,
        points: read_points(&text("points3D.txt")?, &dir.join("points3D.txt"))?,
    };
    model.check(&dir.display().to_string())?;
    Ok(model)
}

/// The fields of one line, and the error for field `name` holding a bad value.
struct Fields<'a> {
    path: &'a Path,
    line: usize,
    items: Vec<&'a str>,
}

impl<'a> Fields<'a> {
    fn new(path: &'a Path, line: usize, text: &'a str) -> Self {
        Fields {
            path,
            line,
            items: text.split_whitespace().collect(),
        }
    }

    fn error(&self, field: &str, message: String) -> ModelError {
        ModelError::Invalid {
            path: self.path.display().to_string(),
            at: format!("line {}, field {field}", self.line),
            message,
        }
    }

    fn get(&self, k: usize, field: &str) -> Result<&'a str, ModelError> {
        self.items
            .get(k)
            .copied()
            .ok_or_else(|| self.error(field, "missing (the line ends before it)".into()))
    }

    fn parse<T: std::str::FromStr>(
        &self,
        k: usize,
        field: &str,
        what: &str,
    ) -> Result<T, ModelError> {
        let s = self.get(k, field)?;
        s.parse()
            .map_err(|_| self.error(field, format!("{s:?}: expected {what}")))
    }

    fn real(&self, k: usize, field: &str) -> Result<f64, ModelError> {
        let v: f64 = self.parse(k, field, "a number")?;
        if !v.is_finite() {
            return Err(self.error(field, format!("{v}: expected a finite number")));
        }
        Ok(v)
    }
}

/// Data lines (not blank, not `#`), with their 1-based line numbers.
fn data_lines(text: &str) -> impl Iterator<Item = (usize, &str)> {
    text.lines()
        .enumerate()
        .map(|(k, l)| (k + 1, l.trim()))
        .filter(|(_, l)| !l.is_empty() && !l.starts_with('#'))
}

fn read_cameras(text: &str, path: &Path) -> Result<Vec<Camera>, ModelError> {
    let mut out: Vec<Camera> = Vec::new();
    let mut seen = std::collections::HashSet::new();
    for (line, l) in data_lines(text) {
        let f = Fields::new(path, line, l);
        let id: u32 = f.parse(0, "CAMERA_ID", "an unsigned 32-bit integer")?;
        let name = f.get(1, "MODEL")?;
        let Some((model, _, n)) = model_by_name(name) else {
            return Err(f.error(
                "MODEL",
                format!("{name:?}: expected one of {}", model_names()),
            ));
        };
        if f.items.len() != 4 + n {
            return Err(f.error(
                "PARAMS",
                format!(
                    "{name} takes {n} parameters, found {}",
                    f.items.len().saturating_sub(4)
                ),
            ));
        }
        let params = (0..n)
            .map(|k| f.real(4 + k, &format!("PARAMS[{k}]")))
            .collect::<Result<_, _>>()?;
        if !seen.insert(id) {
            return Err(f.error("CAMERA_ID", format!("{id} appears twice")));
        }
        out.push(Camera {
            id,
            model,
            width: f.parse(2, "WIDTH", "an unsigned integer")?,
            height: f.parse(3, "HEIGHT", "an unsigned integer")?,
            params,
        });
    }
    Ok(out)
}

fn read_images(text: &str, path: &Path) -> Result<Vec<Image>, ModelError> {
    let mut out: Vec<Image> = Vec::new();
    let mut seen = std::collections::HashSet::new();
    let mut lines = text.lines().enumerate().map(|(k, l)| (k + 1, l.trim()));
    while let Some((line, l)) = lines.next() {
        if l.is_empty() || l.starts_with('#') {
            continue;
        }
        let f = Fields::new(path, line, l);
        let id: u32 = f.parse(0, "IMAGE_ID", "an unsigned 32-bit integer")?;
        let mut qvec = [0.0; 4];
        for (k, n) in ["QW", "QX", "QY", "QZ"].iter().enumerate() {
            qvec[k] = f.real(1 + k, n)?;
        }
        let mut tvec = [0.0; 3];
        for (k, n) in ["TX", "TY", "TZ"].iter().enumerate() {
            tvec[k] = f.real(5 + k, n)?;
        }
        let camera = f.parse(8, "CAMERA_ID", "an unsigned 32-bit integer")?;
        let name = f.get(9, "NAME")?.to_string();
        if f.items.len() > 10 {
            return Err(f.error(
                "NAME",
                "a name with spaces: COLMAP's reader splits the line at spaces".into(),
            ));
        }
        // The 2-D points' line always follows, even when it is empty (ReadImagesText).
        let (pline, ptext) = lines.next().unwrap_or((line + 1, ""));
        let pf = Fields::new(path, pline, ptext);
        if pf.items.len() % 3 != 0 {
            return Err(pf.error(
                "POINTS2D",
                format!(
                    "{} values: expected (X, Y, POINT3D_ID) triples",
                    pf.items.len()
                ),
            ));
        }
        let mut points = Vec::with_capacity(pf.items.len() / 3);
        for k in 0..pf.items.len() / 3 {
            let pid: i64 = pf.parse(3 * k + 2, &format!("POINT3D_ID[{k}]"), "an integer")?;
            points.push(Point2D {
                x: pf.real(3 * k, &format!("X[{k}]"))?,
                y: pf.real(3 * k + 1, &format!("Y[{k}]"))?,
                point3d: u64::try_from(pid).ok(),
            });
            if pid < -1 {
                return Err(pf.error(
                    &format!("POINT3D_ID[{k}]"),
                    format!("{pid}: expected a point id or -1"),
                ));
            }
        }
        if !seen.insert(id) {
            return Err(f.error("IMAGE_ID", format!("{id} appears twice")));
        }
        out.push(Image {
            id,
            qvec,
            tvec,
            camera,
            name,
            points,
        });
    }
    Ok(out)
}

fn read_points(text: &str, path: &Path) -> Result<Vec<Point3D>, ModelError> {
    let mut out: Vec<Point3D> = Vec::new();
    let mut seen = std::collections::HashSet::new();
    for (line, l) in data_lines(text) {
        let f = Fields::new(path, line, l);
        let id: u64 = f.parse(0, "POINT3D_ID", "an unsigned 64-bit integer")?;
        let xyz = [f.real(1, "X")?, f.real(2, "Y")?, f.real(3, "Z")?];
        let rgb = [
            f.parse(4, "R", "an integer 0…255")?,
            f.parse(5, "G", "an integer 0…255")?,
            f.parse(6, "B", "an integer 0…255")?,
        ];
        let error = f.real(7, "ERROR")?;
        let rest = f.items.len().saturating_sub(8);
        if rest % 2 != 0 {
            return Err(f.error(
                "TRACK",
                format!("{rest} values: expected (IMAGE_ID, POINT2D_IDX) pairs"),
            ));
        }
        let mut track = Vec::with_capacity(rest / 2);
        for k in 0..rest / 2 {
            track.push(TrackElement {
                image: f.parse(8 + 2 * k, &format!("IMAGE_ID[{k}]"), "an unsigned integer")?,
                point2d: f.parse(
                    9 + 2 * k,
                    &format!("POINT2D_IDX[{k}]"),
                    "an unsigned integer",
                )?,
            });
        }
        if !seen.insert(id) {
            return Err(f.error("POINT3D_ID", format!("{id} appears twice")));
        }
        out.push(Point3D {
            id,
            xyz,
            rgb,
            error,
            track,
        });
    }
    Ok(out)
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// A two-image, two-point model with values that need all 17 digits.
    pub(crate) fn sample() -> Model {
        let image = |id: u32, name: &str, x: f64| Image {
            id,
            qvec: [0.1_f64.sqrt(), 0.3, -0.9_f64.sqrt() / 3.0, 1.0 / 3.0],
            tvec: [1.0 / 7.0, -2.5, 40.000000000000014],
            camera: 1,
            name: name.into(),
            points: vec![
                Point2D {
                    x,
                    y: 0.1 + 0.2,
                    point3d: Some(7),
                },
                Point2D {
                    x: 3.0,
                    y: 4.0,
                    point3d: None,
                },
                Point2D {
                    x: 5.5,
                    y: 6.5,
                    point3d: Some(9),
                },
            ],
        };
        Model {
            cameras: vec![Camera {
                id: 1,
                model: "OPENCV",
                width: 1536,
                height: 1024,
                params: vec![1702.4, 1702.4, 765.2, 509.8, -0.1, 1e-300, 2e-7, -3e-7],
            }],
            images: vec![
                image(1, "IMG_0001.JPG", 1.0 / 3.0),
                image(2, "IMG_0002", 2.0 / 3.0),
            ],
            points: vec![
                Point3D {
                    id: 7,
                    xyz: [-12.0, 40.8, 1.0e-17],
                    rgb: [1, 2, 3],
                    error: 0.25,
                    track: vec![
                        TrackElement {
                            image: 1,
                            point2d: 0,
                        },
                        TrackElement {
                            image: 2,
                            point2d: 0,
                        },
                    ],
                },
                Point3D {
                    id: 9,
                    xyz: [1.0, 2.0, 3.0],
                    rgb: [255, 255, 255],
                    error: 0.0,
                    track: vec![
                        TrackElement {
                            image: 2,
                            point2d: 2,
                        },
                        TrackElement {
                            image: 1,
                            point2d: 2,
                        },
                    ],
                },
            ],
        }
    }

    fn write_to(dir: &Path, model: &Model) {
        for (name, text) in write(model) {
            std::fs::write(dir.join(name), text).unwrap();
        }
    }

    #[test]
    fn text_round_trips_exactly() {
        let dir = tempfile::tempdir().unwrap();
        write_to(dir.path(), &sample());
        assert_eq!(read(dir.path()).unwrap(), sample());
    }

    #[test]
    fn an_image_without_points_keeps_its_empty_line() {
        let dir = tempfile::tempdir().unwrap();
        let mut m = sample();
        m.points.clear();
        for im in &mut m.images {
            im.points.clear();
        }
        write_to(dir.path(), &m);
        assert_eq!(read(dir.path()).unwrap(), m);
    }

    #[test]
    fn bad_lines_name_the_file_line_field_and_what_is_allowed() {
        // (file, line replaced, its new text, what the error must say)
        let cases: [(&str, usize, &str, &[&str]); 5] = [
            (
                "cameras.txt",
                4,
                "1 BROWN 1536 1024 1 2 3",
                &[
                    "cameras.txt",
                    "line 4, field MODEL",
                    "\"BROWN\"",
                    "FULL_OPENCV",
                ],
            ),
            (
                "cameras.txt",
                4,
                "1 OPENCV 1536 1024 1 2 3",
                &["line 4, field PARAMS", "takes 8 parameters, found 3"],
            ),
            (
                "images.txt",
                5,
                "1 x 0 0 0 0 0 0 1 IMG_0001",
                &["images.txt", "line 5, field QW", "\"x\": expected a number"],
            ),
            (
                "images.txt",
                7,
                "2 1 0 0 0 0 0 0 1 IMG 0002",
                &["line 7, field NAME", "spaces"],
            ),
            (
                "points3D.txt",
                4,
                "7 -12 40.8 0 1 2 300 0.25 1 0 2 0",
                &[
                    "points3D.txt",
                    "line 4, field B",
                    "\"300\": expected an integer 0…255",
                ],
            ),
        ];
        for (file, line, to, wanted) in cases {
            let dir = tempfile::tempdir().unwrap();
            write_to(dir.path(), &sample());
            let path = dir.path().join(file);
            let mut lines: Vec<String> = crate::input::read_to_string(&path)
                .unwrap()
                .lines()
                .map(String::from)
                .collect();
            lines[line - 1] = to.to_string();
            std::fs::write(&path, lines.join("\n") + "\n").unwrap();
            let e = read(dir.path()).unwrap_err().to_string();
            for w in wanted {
                assert!(e.contains(w), "{file}: {e:?} lacks {w:?}");
            }
        }
    }

    #[test]
    fn sizes_out_of_range_points_outside_the_frame_and_one_name_twice_are_refused() {
        type Edit = fn(&mut Model);
        let cases: [(Edit, &str); 4] = [
            (
                |m| m.cameras[0].width = 0,
                "camera 1 is 0 × 1024 px: expected 16 … 65535 px a side",
            ),
            (
                |m| m.cameras[0].height = 1_000_000_000_000,
                "camera 1 is 1536 × 1000000000000 px",
            ),
            (
                |m| m.images[1].points[1].x = 1600.0,
                "image 2 (IMG_0002): 2-D point 1 at (1600, 4) lies outside its camera's 1536 × 1024 px frame",
            ),
            (
                |m| m.images[1].name = "IMG_0001.JPG".into(),
                "images 1 and 2 are both named \"IMG_0001.JPG\"",
            ),
        ];
        for (edit, wanted) in cases {
            let dir = tempfile::tempdir().unwrap();
            let mut m = sample();
            edit(&mut m);
            write_to(dir.path(), &m);
            let e = read(dir.path()).unwrap_err().to_string();
            assert!(e.contains(wanted), "{e:?} lacks {wanted:?}");
        }
    }

    #[test]
    fn a_track_that_does_not_match_its_image_is_refused() {
        let dir = tempfile::tempdir().unwrap();
        let mut m = sample();
        m.points[0].track[1].point2d = 1;
        write_to(dir.path(), &m);
        let e = read(dir.path()).unwrap_err().to_string();
        assert!(
            e.contains("point 7's track names 2-D point 1 of image 2"),
            "{e}"
        );
    }
}
