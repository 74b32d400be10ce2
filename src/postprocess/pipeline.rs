//! `packmap postprocess` up to the exposures (postprocess.md §1–§5): project → sessions → marks →
//! trajectory → interpolation → attitude → `exposures.csv`, report sections and `summary.json` keys.

use std::path::{Path, PathBuf};

use nalgebra::{Matrix3, Vector3};

use super::attitude::{self, AttitudeResult};
use super::error::{PostError, Result};
use super::exposure_time::{ExposureOffset, MarkEvent, exposure_time, mark_events};
use super::exposures::{ExposureRow, RowAttitude, RowPosition, write_exposures};
use super::images::{ExifInfo, Image, list_images, read_exif};
use super::interpolate::{self, Interpolated};
use super::matching::{self, Pairing};
use super::orientation::{TrueAttitude, approximate_camera, boresight_matrix};
use super::project::{
    DeclinationSource, MappingFrame, MatchMode, OnGap, Project, TrajectorySource,
};
use super::trajectory::{
    Quality, Trajectory, csv_map::parse_csv, ecef_cov_to_enu, pos::parse_pos, receiver,
};
use crate::geodesy::declination::{Declination, DeclinationError, wmm};
use crate::geodesy::gpstime::GpsTime;
use crate::geodesy::gpstime::{builtin_leap_seconds, leap_seconds_from_utc_offset};
use crate::geodesy::{Geodetic, LocalLevel, ecef_to_enu_rotation, ecef_to_geodetic};
use crate::record::session::{ReadOptions, Session, expand_session_paths, read_session};

/// GPS − UTC and where it came from (postprocess.md §1.1).
#[derive(Debug, Clone, PartialEq)]
pub struct LeapSeconds {
    pub seconds: i64,
    pub source: String,
    pub warning: Option<String>,
}

/// Leap seconds in order of preference: `/receiver/time` with UTC status VALID; a mark's
/// `utc_offset_s`; the built-in table (13 s in 2001, 18 s since 2017) with a warning.
pub fn leap_seconds(session: &Session) -> LeapSeconds {
    if let Some(r) = session
        .receiver_times
        .iter()
        .find(|r| r.utc_status == "VALID" && r.utc_offset_s.is_finite())
    {
        return LeapSeconds {
            seconds: leap_seconds_from_utc_offset(r.utc_offset_s),
            source: "/receiver/time (UTC status VALID)".into(),
            warning: None,
        };
    }
    if let Some(m) = session
        .marks
        .iter()
        .find(|m| m.utc_offset_s.is_finite() && m.utc_offset_s != 0.0)
    {
        return LeapSeconds {
            seconds: leap_seconds_from_utc_offset(m.utc_offset_s),
            source: format!("mark {} utc_offset_s", m.mark_number),
            warning: None,
        };
    }
    let (week, tow) = session
        .marks
        .first()
        .and_then(|m| Some((m.time.gps_week?, m.time.gps_seconds?)))
        .unwrap_or((0, 0.0));
    let seconds = builtin_leap_seconds(week, tow);
    LeapSeconds {
        seconds,
        source: "built-in table".into(),
        warning: Some(format!(
            "no receiver UTC offset in the session: {seconds} leap seconds from the built-in table"
        )),
    }
}

/// The interpolation of one exposure, for the report.
#[derive(Debug, Clone, PartialEq)]
pub struct InterpolationDetail {
    pub photo: String,
    pub value: Option<Interpolated>,
    pub refusal: Option<String>,
}

/// Everything a run produced, for the report and the summary.
#[derive(Debug)]
pub struct Run {
    pub project: Project,
    pub session: Session,
    pub leap: LeapSeconds,
    pub trajectory: Option<Trajectory>,
    pub rejected_epochs: usize,
    pub marks: Vec<MarkEvent>,
    pub images: Vec<Image>,
    pub exif: Vec<Option<ExifInfo>>,
    pub pairing: Pairing,
    pub rows: Vec<ExposureRow>,
    pub interpolation: Vec<InterpolationDetail>,
    pub attitudes: Vec<Option<AttitudeResult>>,
    pub declinations: Vec<Option<Declination>>,
    pub warnings: Vec<String>,
}

fn load_trajectory(
    project: &Project,
    session: &Session,
    leap: &LeapSeconds,
) -> Result<Option<Trajectory>> {
    Ok(match &project.trajectory {
        TrajectorySource::Rtklib(path) => {
            let text = std::fs::read_to_string(path).map_err(|e| PostError::read(path, e))?;
            Some(parse_pos(&text, path, Some(leap.seconds))?)
        }
        TrajectorySource::Csv(path, map) => {
            let text = std::fs::read_to_string(path).map_err(|e| PostError::read(path, e))?;
            Some(parse_csv(&text, path, map, Some(leap.seconds))?)
        }
        TrajectorySource::Receiver(types) => {
            let name = project
                .sessions
                .iter()
                .map(|p| p.display().to_string())
                .collect::<Vec<_>>()
                .join(", ");
            Some(receiver::from_bestpos(&session.bestpos, types, &name)?)
        }
        TrajectorySource::Markpos => None,
    })
}

/// Run post-processing up to `exposures.csv` and write it into `out_dir`. `progress` is told the stage
/// and how far it is (segments read, exposures done).
pub fn run(
    project_path: &Path,
    out_dir: &Path,
    progress: &mut dyn FnMut(&str, usize, usize),
) -> Result<Run> {
    let project = Project::load(project_path)?;
    let run = process(project, progress)?;
    std::fs::create_dir_all(out_dir).map_err(|e| PostError::write(out_dir, e))?;
    write_exposures(&out_dir.join("exposures.csv"), &run.rows)?;
    let report = super::report::text(&run);
    let report_path = out_dir.join("report.txt");
    std::fs::write(&report_path, report).map_err(|e| PostError::write(&report_path, e))?;
    let summary_path = out_dir.join("summary.json");
    let summary = serde_json::to_string_pretty(&super::report::summary(&run)).unwrap_or_default();
    std::fs::write(&summary_path, summary + "\n")
        .map_err(|e| PostError::write(&summary_path, e))?;
    Ok(run)
}

/// Raw `.gps` byte streams among the sessions are decoded through the replay path (cli.md: "decoded
/// through the replay path") into temporary MCAP files, with the built-in recorder configuration.
/// Returns the segment list to read and the temporary files to remove.
fn replay_raw_streams(segments: &[PathBuf]) -> Result<(Vec<PathBuf>, Vec<PathBuf>)> {
    let mut out = Vec::with_capacity(segments.len());
    let mut temporary = Vec::new();
    for (i, path) in segments.iter().enumerate() {
        if path.extension().is_none_or(|e| e != "gps") {
            out.push(path.clone());
            continue;
        }
        let mcap = std::env::temp_dir().join(format!(
            "packmap-postprocess-{}-{i}.mcap",
            std::process::id()
        ));
        let config = crate::config::Config::default();
        let replayed = crate::replay::replay_file(
            path,
            &mcap,
            &config,
            crate::config::DEFAULT_TOML,
            &mut |_, _| {},
        );
        temporary.push(mcap.clone());
        if let Err(e) = replayed {
            for t in &temporary {
                let _ = std::fs::remove_file(t);
            }
            return Err(PostError::in_file(
                path,
                format!("replaying the byte stream failed: {e}"),
            ));
        }
        out.push(mcap);
    }
    Ok((out, temporary))
}

/// The processing itself, with no output files.
pub fn process(project: Project, progress: &mut dyn FnMut(&str, usize, usize)) -> Result<Run> {
    let (segments, replayed) = replay_raw_streams(&expand_session_paths(&project.sessions)?)?;
    let options = ReadOptions {
        bestpos: matches!(project.trajectory, TrajectorySource::Receiver(_)),
        markpos: matches!(project.trajectory, TrajectorySource::Markpos),
    };
    let total = segments.len();
    let session = read_session(&segments, options, |done| {
        progress("reading segments", done, total)
    });
    for path in &replayed {
        // Our own temporary files; a failure to remove one is harmless.
        let _ = std::fs::remove_file(path);
    }
    let session = session?;
    let leap = leap_seconds(&session);
    let mut warnings: Vec<String> = leap.warning.iter().cloned().collect();
    let mut trajectory = load_trajectory(&project, &session, &leap)?;
    let mut rejected_epochs = 0;
    if let Some(t) = trajectory.as_mut() {
        warnings.extend(t.warnings.iter().cloned());
        if t.source == "rtklib" {
            let accept = project.accept_quality.clone();
            rejected_epochs = t.retain_quality(|q| accept.contains(&q.q()));
        }
    }
    let marks = mark_events(
        &session.marks,
        &project.mark_input,
        project.min_mark_interval_s,
    );
    let images = match &project.images {
        Some(p) => list_images(p)?,
        // No images configured: one photo per mark, named by its number.
        None => marks
            .iter()
            .map(|m| Image {
                photo: format!("mark{:04}", m.number),
                file: PathBuf::new(),
                listed_at: None,
            })
            .collect(),
    };
    let need_exif = matches!(project.match_mode, MatchMode::Exif(_))
        || project.exposure_offset == ExposureOffset::Exif;
    let mut exif: Vec<Option<ExifInfo>> = Vec::with_capacity(images.len());
    for image in &images {
        exif.push(if need_exif || image.file.is_file() {
            Some(read_exif(image)?)
        } else {
            None
        });
    }
    // Zoom: IO is block-invariant (thesis 5.1.3), so a changing focal length is a warning.
    let focal: Vec<f64> = exif
        .iter()
        .flatten()
        .filter_map(|e| e.focal_length_mm)
        .collect();
    if focal.windows(2).any(|w| (w[0] - w[1]).abs() > 1e-6) {
        warnings.push("the EXIF focal length changes between images (zoom): interior orientation is assumed block-invariant".into());
    }
    let names: Vec<String> = images.iter().map(|i| i.photo.clone()).collect();
    let mark_seconds: Vec<f64> = marks.iter().map(|m| m.t.0 as f64 * 1e-9).collect();
    let pairing = match project.match_mode {
        MatchMode::Order => {
            let times: Vec<Option<f64>> = exif
                .iter()
                .map(|e| e.as_ref().and_then(|e| e.camera_time_s))
                .collect();
            let numbers: Vec<u64> = marks.iter().map(|m| m.number).collect();
            matching::by_order(
                &names,
                &times,
                &numbers,
                &mark_seconds,
                project.match_tolerance_s,
            )
            .map_err(|e| PostError::Refused(format!("{}: {e}", project.path.display())))?
        }
        MatchMode::Exif(offset) => {
            let mut times = Vec::with_capacity(images.len());
            for (image, e) in images.iter().zip(&exif) {
                times.push(e.as_ref().and_then(|e| e.camera_time_s).ok_or_else(|| {
                    PostError::InFile {
                        path: image.location(),
                        message: "EXIF DateTimeOriginal is missing, and match = \"exif\" needs it"
                            .into(),
                    }
                })?);
            }
            let bounce: Vec<bool> = marks.iter().map(|m| m.flags.contains(&"bounce")).collect();
            matching::by_time(
                &names,
                &times,
                &mark_seconds,
                &bounce,
                offset,
                project.match_tolerance_s,
            )
            .map_err(|e| PostError::Refused(format!("{}: {e}", project.path.display())))?
        }
    };

    let boresight = boresight_matrix(project.camera.boresight_opk_deg);
    let lever_arm = Vector3::from(project.camera.lever_arm_m);
    let mut rows = Vec::with_capacity(images.len());
    let mut details = Vec::with_capacity(images.len());
    let mut attitudes = Vec::with_capacity(images.len());
    let mut declinations = Vec::with_capacity(images.len());
    // Antenna ECEF per row, for the mapping frame pass below.
    let mut antennas: Vec<Option<Vector3<f64>>> = Vec::with_capacity(images.len());
    let n_images = images.len();
    for (i, image) in images.iter().enumerate() {
        progress("exposures", i + 1, n_images);
        let mut row = ExposureRow {
            photo: image.photo.clone(),
            // The file as the project names it: relative to the project's directory when inside it.
            image: image
                .file
                .strip_prefix(project.path.parent().unwrap_or(Path::new("")))
                .unwrap_or(&image.file)
                .display()
                .to_string(),
            camera: project.camera.id.clone(),
            mark: None,
            time: None,
            position: None,
            attitude: None,
            att_samples: 0,
            flags: Vec::new(),
        };
        let Some(mark_index) = pairing.mark_of_image[i] else {
            row.flags.push("no_mark");
            rows.push(row);
            details.push(InterpolationDetail {
                photo: image.photo.clone(),
                value: None,
                refusal: None,
            });
            attitudes.push(None);
            declinations.push(None);
            antennas.push(None);
            continue;
        };
        let mark = &marks[mark_index];
        row.mark = Some(mark.number);
        row.flags.extend(mark.flags.iter().copied());
        let t = exposure_time(
            mark,
            project.exposure_offset,
            exif[i].as_ref().and_then(|e| e.exposure_s),
            project.camera_delay_s,
        )
        .map_err(|e| PostError::InFile {
            path: image.location(),
            message: e,
        })?;
        row.time = Some(t);

        // Position.
        let mut detail = InterpolationDetail {
            photo: image.photo.clone(),
            value: None,
            refusal: None,
        };
        let (antenna, cov, source, quality) = match &trajectory {
            Some(tr) => match interpolate::interpolate(&tr.epochs, t, &project.interpolation) {
                Ok(v) => {
                    row.flags.extend(v.flags.iter().copied());
                    detail.value = Some(v.clone());
                    (Some(v.position), v.cov, tr.source, v.worst_quality)
                }
                Err(refusal) => {
                    let message = format!(
                        "photo {} (mark {}) at GPS {t}: cannot interpolate {}: {}",
                        image.photo,
                        mark.number,
                        tr.file,
                        refusal.describe(&project.interpolation)
                    );
                    if project.on_gap == OnGap::Error {
                        return Err(PostError::Refused(format!(
                            "{message}; set [postprocess.interpolation] on_gap = \"flag\" in {} to write it as an initial value",
                            project.path.display()
                        )));
                    }
                    row.flags.push(refusal.flag());
                    detail.refusal = Some(message);
                    let fb = interpolate::fallback(&tr.epochs, t, &project.interpolation);
                    let q = fb.as_ref().map_or(Quality::Fix, |v| v.worst_quality);
                    detail.value = fb.clone();
                    (fb.map(|v| v.position), None, tr.source, q)
                }
            },
            None => {
                // markpos: the receiver's own extrapolation to the mark edge; no interpolation.
                let mp = session.markpos.iter().find(|m| {
                    m.mark_number == Some(mark.number)
                        || m.position
                            .time
                            .gps_week
                            .zip(m.position.time.gps_seconds)
                            .and_then(|(w, s)| GpsTime::from_week_seconds(w, s))
                            .is_some_and(|tm| tm.seconds_since(mark.t).abs() < 1e-3)
                });
                match mp {
                    Some(m) => {
                        let b = &m.position;
                        if t != mark.t {
                            row.flags.push("markpos");
                        }
                        let x = super::trajectory::llh_to_ecef(
                            b.latitude_deg,
                            b.longitude_deg,
                            b.height_msl_m + b.undulation_m,
                        );
                        let c_enu = Matrix3::from_diagonal(&Vector3::new(
                            b.longitude_sigma_m.powi(2),
                            b.latitude_sigma_m.powi(2),
                            b.height_sigma_m.powi(2),
                        ));
                        let cov = super::trajectory::enu_cov_to_ecef(
                            b.latitude_deg,
                            b.longitude_deg,
                            &c_enu,
                        );
                        (
                            Some(x),
                            Some(cov),
                            "markpos",
                            receiver::quality_of(&b.position_type),
                        )
                    }
                    None => {
                        row.flags.push("gap");
                        detail.refusal = Some(format!(
                            "photo {}: no /gnss/markpos for mark {}",
                            image.photo, mark.number
                        ));
                        (None, None, "markpos", Quality::Fix)
                    }
                }
            }
        };
        antennas.push(antenna);
        let geodetic = antenna.map(|x| ecef_to_geodetic(&x));
        if let (Some(x), Some(g)) = (antenna, geodetic) {
            let sigma = cov.map(|c| {
                let e = ecef_cov_to_enu(&x, &c);
                (
                    [
                        e[(1, 1)].max(0.0).sqrt(),
                        e[(0, 0)].max(0.0).sqrt(),
                        e[(2, 2)].max(0.0).sqrt(),
                    ],
                    [e[(0, 1)], e[(1, 2)], e[(0, 2)]],
                )
            });
            row.position = Some(RowPosition {
                lat_deg: g.lat_deg,
                lon_deg: g.lon_deg,
                h_m: g.h_m,
                sigma,
                mapping: [0.0; 3],
                source: source.to_string(),
                quality: quality.name(),
            });
        }
        details.push(detail);

        // Attitude.
        let a = attitude::estimate(
            &session.compass,
            t,
            session.first_compass,
            &project.attitude,
        );
        row.flags.extend(a.flags.iter().copied());
        row.att_samples = a.samples;
        let mut declination = None;
        if let Some(v) = a.value {
            let d = match project.declination {
                DeclinationSource::Fixed { deg, sigma_deg } => Declination {
                    deg,
                    sigma_deg,
                    warning: false,
                },
                DeclinationSource::Wmm => {
                    let g = geodetic.ok_or_else(|| {
                        PostError::Refused(format!(
                            "photo {}: the WMM declination needs the antenna position, which is missing; set \
                             [attitude.declination] source = \"fixed\" in {}",
                            image.photo,
                            project.path.display()
                        ))
                    })?;
                    wmm(g.lat_deg, g.lon_deg, g.h_m, t.utc_date(leap.seconds)).map_err(|e| {
                        PostError::Refused(match e {
                            DeclinationError::OutsideModel(..) => format!(
                                "declination: {e}; set [attitude.declination] source = \"fixed\" \
                                 and deg = … in {}",
                                project.path.display()
                            ),
                            DeclinationError::Model { .. } => e.to_string(),
                        })
                    })?
                }
            };
            if d.warning {
                row.flags.push("declination_warning");
            }
            declination = Some(d);
            let azimuth = packmap_drivers::attitude::circular::wrap_360(v.azimuth_deg + d.deg);
            let sigma = [
                v.sigma_deg[0],
                v.sigma_deg[1],
                v.sigma_deg[2].hypot(d.sigma_deg),
            ];
            row.attitude = Some(RowAttitude {
                roll_deg: v.roll_deg,
                pitch_deg: v.pitch_deg,
                azimuth_deg: azimuth,
                sigma_deg: Some(sigma),
                correlation: v.correlation,
                azimuth_true: true,
                declination_deg: d.deg,
                s_declination_deg: d.sigma_deg,
                samples: a.samples,
                omega_phi_kappa_deg: None,
            });
        }
        declinations.push(declination);
        attitudes.push(Some(a));
        let mut seen = Vec::new();
        row.flags.retain(|f| {
            let new = !seen.contains(f);
            seen.push(f);
            new
        });
        rows.push(row);
    }

    // Mapping frame (bundle.md §8): local level at the origin (default: the mean antenna position), or
    // ECEF. The coordinates are informative; `adjust` recomputes them from lat/lon/h.
    let known: Vec<Vector3<f64>> = antennas.iter().flatten().copied().collect();
    let frame = match project.frame {
        MappingFrame::Ecef => None,
        MappingFrame::LocalLevel(Some(o)) => Some(LocalLevel::new(Geodetic {
            lat_deg: o.lat_deg,
            lon_deg: o.lon_deg,
            h_m: o.h_m,
        })),
        MappingFrame::LocalLevel(None) if !known.is_empty() => {
            let mean = known.iter().sum::<Vector3<f64>>() / known.len() as f64;
            Some(LocalLevel::new(ecef_to_geodetic(&mean)))
        }
        MappingFrame::LocalLevel(None) => None,
    };
    for (row, antenna) in rows.iter_mut().zip(&antennas) {
        let Some(x) = antenna else { continue };
        let g = ecef_to_geodetic(x);
        let e_antenna = ecef_to_enu_rotation(g.lat_deg, g.lon_deg);
        let (mapped, r_m_ll) = match &frame {
            Some(f) => (f.to_enu(x), e_antenna * f.rotation.transpose()),
            None => (*x, e_antenna),
        };
        if let Some(p) = row.position.as_mut() {
            p.mapping = [mapped.x, mapped.y, mapped.z];
        }
        if let Some(a) = row.attitude.as_mut() {
            let attitude = TrueAttitude {
                roll_deg: a.roll_deg,
                pitch_deg: a.pitch_deg,
                azimuth_deg: a.azimuth_deg,
                sigma_deg: a.sigma_deg.unwrap_or([0.0; 3]),
            };
            let c = approximate_camera(&attitude, &boresight, &r_m_ll, &mapped, &lever_arm);
            a.omega_phi_kappa_deg = Some([c.opk.omega_deg, c.opk.phi_deg, c.opk.kappa_deg]);
        }
    }
    Ok(Run {
        project,
        session,
        leap,
        trajectory,
        rejected_epochs,
        marks,
        images,
        exif,
        pairing,
        rows,
        interpolation: details,
        attitudes,
        declinations,
        warnings,
    })
}
