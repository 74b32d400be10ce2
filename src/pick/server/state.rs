//! What the server holds for one run: the project, its photos, the database, the orientations and
//! object points for the geometry aids, and caches of decoded photos and display levels.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

use nalgebra::Vector3;
use sha2::Digest as _;

use crate::bundle::camera::Interior;
use crate::imaging::centring;
use crate::imaging::raster::Gray;
use crate::pick::adjusted::Adjusted;
use crate::pick::db::{Database, DbError, Image};
use crate::project::geometry::Orientation;
use crate::project::navigation::{self, InputError};
use crate::project::read::{CameraFile, Project, ProjectError, image_files};

/// How a run is set up (`packmap pick` flags).
#[derive(Debug, Clone, Default)]
pub struct Settings {
    pub project: PathBuf,
    /// Overrides `[postprocess] images`.
    pub images: Option<PathBuf>,
    /// Overrides `[inputs] exposures`.
    pub exposures: Option<PathBuf>,
    /// Adjusted orientations (an adjustment's `orientations.csv`); they replace the exposures'.
    pub orientations: Option<PathBuf>,
    /// Object points to back-project (an adjustment's `points.csv`); default `[inputs] control`.
    pub points: Option<PathBuf>,
    /// Overrides the database path beside the project file.
    pub database: Option<PathBuf>,
    /// An adjustment's output directory (`packmap adjust -o DIR`): its residuals and point σ are
    /// shown, and its orientations and points are the geometry aids unless given above.
    pub adjusted: Option<PathBuf>,
    /// Smallest σ given to a centred measurement (px): the fit's own σ ignores model errors.
    pub sigma_floor_px: f64,
}

#[derive(Debug, thiserror::Error)]
pub enum LoadError {
    #[error(transparent)]
    Project(#[from] ProjectError),
    #[error(transparent)]
    Input(#[from] InputError),
    #[error(transparent)]
    Adjusted(#[from] crate::pick::adjusted::AdjustedError),
    #[error("{path}: {source}")]
    Database { path: PathBuf, source: DbError },
    #[error("{path}: cannot read the image: {message}")]
    Image { path: PathBuf, message: String },
    #[error(
        "{0}: no photos: the project has no [postprocess] images (a directory or list file); give --images DIR"
    )]
    NoImages(PathBuf),
}

/// One photo of the project.
#[derive(Debug, Clone)]
pub(crate) struct Photo {
    pub id: i64,
    pub(crate) name: String,
    pub(crate) path: PathBuf,
    pub(crate) width: u32,
    pub(crate) height: u32,
    /// Index into the project's cameras.
    pub(crate) camera: Option<usize>,
}

/// Encoded display levels by (image id, level).
pub(crate) type LevelCache = HashMap<(i64, u32), Arc<Vec<u8>>>;

pub struct AppState {
    pub(crate) project: Project,
    pub(crate) photos: Vec<Photo>,
    pub(crate) db: Mutex<Database>,
    pub(crate) orientations: HashMap<String, Orientation>,
    pub(crate) orientation_source: Option<PathBuf>,
    pub(crate) object_points: Vec<(String, Vector3<f64>)>,
    pub(crate) object_points_source: Option<PathBuf>,
    /// The adjustment whose residuals and σ are shown (`None`: the page says there is none).
    pub(crate) adjusted: Option<Adjusted>,
    pub(crate) export_path: PathBuf,
    pub(crate) database_path: PathBuf,
    /// Set by the page's Stop (`POST /api/stop`); the server ends when it is.
    pub(crate) stop: StopSignal,
    pub(crate) centring: centring::Options,
    pub(crate) sigma_floor_px: f64,
    pub(crate) levels: Mutex<LevelCache>,
    pub(crate) grays: Mutex<HashMap<i64, Arc<Gray>>>,
}

/// The request to stop, shared by the page's endpoint and the server's shutdown.
#[derive(Debug, Default, Clone)]
pub(crate) struct StopSignal(Arc<tokio::sync::Notify>);

impl StopSignal {
    pub(crate) fn request(&self) {
        // notify_one keeps the request if the server is not waiting yet.
        self.0.notify_one();
    }

    pub(crate) async fn requested(&self) {
        self.0.notified().await;
    }
}

/// The state the handlers share.
pub(crate) type Shared = Arc<AppState>;

fn sha256_of(path: &Path) -> Result<String, LoadError> {
    let bytes = crate::input::read(path).map_err(|e| LoadError::Image {
        path: path.to_path_buf(),
        message: e.to_string(),
    })?;
    Ok(sha2::Sha256::digest(&bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect())
}

fn camera_for(cameras: &[CameraFile], w: u32, h: u32) -> Option<usize> {
    cameras
        .iter()
        .position(|c| (c.width, c.height) == (w, h))
        .or(if cameras.is_empty() { None } else { Some(0) })
}

impl AppState {
    pub fn load(s: &Settings) -> Result<AppState, LoadError> {
        let project = Project::load(&s.project)?;
        let source = s
            .images
            .clone()
            .or_else(|| project.images.clone())
            .ok_or_else(|| LoadError::NoImages(s.project.clone()))?;
        let files = image_files(&source)?;
        if files.is_empty() {
            return Err(LoadError::NoImages(source));
        }
        let db_path = s
            .database
            .clone()
            .unwrap_or_else(|| project.database_path());
        let db_err = |source| LoadError::Database {
            path: db_path.clone(),
            source,
        };
        // A database created now starts from the project's measurements.csv, so the measurements
        // already made are on screen without an import.
        let new_database = !db_path.exists();
        let mut db = Database::open(&db_path).map_err(db_err)?;
        let mut photos = Vec::new();
        for (name, path) in files {
            let (width, height) = image::image_dimensions(&path).map_err(|e| LoadError::Image {
                path: path.clone(),
                message: e.to_string(),
            })?;
            let camera = camera_for(&project.cameras, width, height);
            let id = db
                .upsert_image(&Image {
                    id: 0,
                    name: name.clone(),
                    path: Some(path.display().to_string()),
                    width: Some(width),
                    height: Some(height),
                    camera: camera.map(|k| project.cameras[k].id.clone()),
                    sha256: Some(sha256_of(&path)?),
                })
                .map_err(db_err)?;
            photos.push(Photo {
                id,
                name,
                path,
                width,
                height,
                camera,
            });
        }
        if let Some(control) = project.control.as_ref().filter(|p| p.is_file()) {
            for (point, role) in navigation::read_roles(control)? {
                db.set_point_role(&point, &role).map_err(db_err)?;
            }
        }
        let exposures = s
            .exposures
            .clone()
            .or_else(|| project.exposures.clone().filter(|p| p.is_file()));
        let mut orientations = HashMap::new();
        let mut frame = project.frame_or(None);
        if let Some(path) = &exposures {
            let (rows, exposures_frame) = navigation::read_exposures(path, &project)?;
            frame = exposures_frame;
            for (o, _) in rows {
                orientations.insert(o.photo.clone(), o);
            }
        }
        let mut orientation_source = exposures.filter(|_| !orientations.is_empty());
        let adjusted = s.adjusted.as_deref().map(Adjusted::read).transpose()?;
        // An adjustment's own orientations and points are the better geometry aids, unless the
        // flags name others.
        let from_adjustment = |name: &str| {
            s.adjusted
                .as_ref()
                .map(|d| d.join(name))
                .filter(|p| p.is_file())
        };
        let adjusted_orientations = s
            .orientations
            .clone()
            .or_else(|| from_adjustment("orientations.csv"));
        if let Some(path) = &adjusted_orientations {
            for o in navigation::read_orientations(path, &frame)? {
                orientations.insert(o.photo.clone(), o);
            }
            orientation_source = Some(path.clone());
        }
        let points_path = s
            .points
            .clone()
            .or_else(|| from_adjustment("points.csv"))
            .or_else(|| project.control.clone().filter(|p| p.is_file()));
        let object_points = match &points_path {
            // The project's control file, through the control reader; any other is a points.csv.
            Some(p) if Some(p) == project.control.as_ref() => navigation::read_control(p, &frame)?
                .into_iter()
                .map(|(name, x, _)| (name, x))
                .collect(),
            Some(p) => navigation::read_points(p, &frame)?,
            None => Vec::new(),
        };
        let export_path = project
            .measurements
            .clone()
            .unwrap_or_else(|| project.dir.join("measurements.csv"));
        if new_database && export_path.is_file() {
            let csv_err = |source| LoadError::Database {
                path: export_path.clone(),
                source,
            };
            let text = crate::input::read_to_string(&export_path).map_err(|e| {
                csv_err(crate::pick::db::DbError::Invalid(format!(
                    "cannot read: {e}"
                )))
            })?;
            db.import_csv(&text, &export_path.display().to_string())
                .map_err(csv_err)?;
        }
        Ok(AppState {
            photos,
            db: Mutex::new(db),
            orientation_source,
            orientations,
            object_points,
            object_points_source: points_path,
            adjusted,
            export_path,
            database_path: db_path,
            stop: StopSignal::default(),
            centring: centring::Options::default(),
            sigma_floor_px: s.sigma_floor_px,
            levels: Mutex::new(HashMap::new()),
            grays: Mutex::new(HashMap::new()),
            project,
        })
    }

    pub(crate) fn photo(&self, name: &str) -> Option<&Photo> {
        self.photos.iter().find(|p| p.name == name)
    }

    pub(crate) fn photo_by_id(&self, id: i64) -> Option<&Photo> {
        self.photos.iter().find(|p| p.id == id)
    }

    /// The interior orientation of a photo's camera.
    pub(crate) fn interior(&self, p: &Photo) -> Option<Interior> {
        p.camera.map(|k| self.project.cameras[k].interior)
    }
}
