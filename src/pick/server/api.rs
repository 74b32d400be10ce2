//! The HTTP API of the picker. JSON in and out; every failure is a 4xx (or, for a broken
//! database, 500) with `{"error": "…"}` naming what was expected, never a panic.

use std::collections::BTreeMap;
use std::sync::Arc;

use axum::Json;
use axum::body::Body;
use axum::extract::{Path, Query, State};
use axum::http::{StatusCode, header};
use axum::response::{IntoResponse, Response};
use nalgebra::Vector2;
use serde::{Deserialize, Serialize};
use serde_json::json;

use super::state::{AppState, Photo, Shared};
use crate::imaging::centring::{self, Centre};
use crate::imaging::raster::Gray;
use crate::pick::db::{DbError, Measurement, Method};
use crate::project::geometry;

/// An error response.
#[derive(Debug)]
pub(crate) struct ApiError(pub(crate) StatusCode, pub(crate) String);

impl IntoResponse for ApiError {
    fn into_response(self) -> Response {
        (self.0, Json(json!({ "error": self.1 }))).into_response()
    }
}

impl From<DbError> for ApiError {
    fn from(e: DbError) -> Self {
        let status = match &e {
            DbError::NotFound(_) => StatusCode::NOT_FOUND,
            DbError::Conflict(_) => StatusCode::CONFLICT,
            DbError::Invalid(_) | DbError::Csv(_) => StatusCode::UNPROCESSABLE_ENTITY,
            DbError::Sqlite(_) => StatusCode::INTERNAL_SERVER_ERROR,
        };
        ApiError(status, e.to_string())
    }
}

type ApiResult<T> = Result<T, ApiError>;

fn unprocessable(msg: impl Into<String>) -> ApiError {
    ApiError(StatusCode::UNPROCESSABLE_ENTITY, msg.into())
}

fn photo<'a>(s: &'a AppState, name: &str) -> ApiResult<&'a Photo> {
    s.photo(name)
        .ok_or_else(|| ApiError(StatusCode::NOT_FOUND, format!("image {name:?} not found")))
}

pub(crate) fn db(s: &AppState) -> ApiResult<std::sync::MutexGuard<'_, crate::pick::db::Database>> {
    s.db.lock().map_err(|_| {
        ApiError(
            StatusCode::INTERNAL_SERVER_ERROR,
            "the database lock is poisoned; restart packmap pick".into(),
        )
    })
}

async fn blocking<T: Send + 'static>(
    f: impl FnOnce() -> ApiResult<T> + Send + 'static,
) -> ApiResult<T> {
    tokio::task::spawn_blocking(f).await.map_err(|e| {
        ApiError(
            StatusCode::INTERNAL_SERVER_ERROR,
            format!("worker failed: {e}"),
        )
    })?
}

/// `GET /api/project`: the photos, points and which geometry aids are available.
pub(crate) async fn project(
    State(s): State<Shared>,
    Query(page): Query<PageQuery>,
) -> ApiResult<Json<serde_json::Value>> {
    let (points, next, total) = points_page(&s, &page)?;
    let counts = db(&s)?.measurement_counts()?;
    let images: Vec<serde_json::Value> = s
        .photos
        .iter()
        .map(|p| {
            json!({
                "id": p.id, "name": p.name, "width": p.width, "height": p.height,
                "camera": p.camera.map(|k| s.project.cameras[k].id.clone()),
                "oriented": s.orientations.contains_key(&p.name) && p.camera.is_some(),
                "measurements": counts.get(&p.name).copied().unwrap_or(0),
            })
        })
        .collect();
    Ok(Json(json!({
        "name": s.project.name,
        "images": images,
        "points": points,
        "points_total": total,
        "points_next": next,
        "orientations": s.orientation_source.as_ref().map(|p| p.display().to_string()),
        "object_points": s.object_points_source.as_ref().map(|p| p.display().to_string()),
        "export_path": s.export_path.display().to_string(),
        "database": s.database_path.display().to_string(),
        "default_sigma_px": s.project.image_sigma_px,
        "adjustment": s.adjusted.as_ref().map(|a| json!({
            "source": a.dir.display().to_string(), "sigma0": a.sigma0,
        })),
    })))
}

#[derive(Debug, Deserialize)]
pub(crate) struct AdjustmentQuery {
    pub(crate) image: String,
}

/// `GET /api/adjustment?image=NAME`: the adjustment's residual of each measurement of the photo and
/// the σ of their points, `{"source", "sigma0", "residuals": {point: …}, "points": {point: …}}`;
/// 404 when the picker was started without `--adjusted`.
pub(crate) async fn adjustment(
    State(s): State<Shared>,
    Query(q): Query<AdjustmentQuery>,
) -> ApiResult<Json<serde_json::Value>> {
    let p = photo(&s, &q.image)?;
    let a = s.adjusted.as_ref().ok_or_else(|| {
        ApiError(
            StatusCode::NOT_FOUND,
            "no adjustment loaded: start packmap pick with --adjusted DIR (the -o directory of packmap adjust)".into(),
        )
    })?;
    Ok(Json(a.of_photo(&p.name)))
}

/// `GET /api/images/{id}/level/{k}`: the photo reduced by 2^k, as PNG (TIFF and large JPEGs are
/// decoded here, so every browser shows them, and a zoomed-out view loads a small level).
pub(crate) async fn level(
    State(s): State<Shared>,
    Path((id, k)): Path<(i64, u32)>,
) -> ApiResult<Response> {
    let p = s
        .photo_by_id(id)
        .ok_or_else(|| ApiError(StatusCode::NOT_FOUND, format!("image {id} not found")))?
        .clone();
    if k > 6 || (p.width >> k) == 0 || (p.height >> k) == 0 {
        return Err(ApiError(
            StatusCode::NOT_FOUND,
            format!("level {k}: expected 0 to 6, and at least one pixel"),
        ));
    }
    let cached = s.levels.lock().ok().and_then(|c| c.get(&(id, k)).cloned());
    let png = match cached {
        Some(b) => b,
        None => {
            let path = p.path.clone();
            let bytes = blocking(move || {
                let img = crate::input::decode_image(&path).map_err(|e| {
                    unprocessable(format!("{}: cannot decode: {e}", path.display()))
                })?;
                let img = if k == 0 {
                    img
                } else {
                    img.resize_exact(
                        p.width >> k,
                        p.height >> k,
                        image::imageops::FilterType::Triangle,
                    )
                };
                let mut out = std::io::Cursor::new(Vec::new());
                img.write_to(&mut out, image::ImageFormat::Png)
                    .map_err(|e| {
                        ApiError(
                            StatusCode::INTERNAL_SERVER_ERROR,
                            format!("encoding PNG: {e}"),
                        )
                    })?;
                Ok(Arc::new(out.into_inner()))
            })
            .await?;
            if let Ok(mut c) = s.levels.lock() {
                c.insert((id, k), bytes.clone());
            }
            bytes
        }
    };
    Response::builder()
        .header(header::CONTENT_TYPE, "image/png")
        .body(Body::from(png.as_ref().clone()))
        .map_err(|e| ApiError(StatusCode::INTERNAL_SERVER_ERROR, e.to_string()))
}

async fn gray(s: &Shared, p: &Photo) -> ApiResult<Arc<Gray>> {
    if let Some(g) = s.grays.lock().ok().and_then(|c| c.get(&p.id).cloned()) {
        return Ok(g);
    }
    let path = p.path.clone();
    let g = blocking(move || {
        let img = crate::input::decode_image(&path)
            .map_err(|e| unprocessable(format!("{}: cannot decode: {e}", path.display())))?;
        Ok(Arc::new(Gray::from_luma8(&img.to_luma8())))
    })
    .await?;
    if let Ok(mut c) = s.grays.lock() {
        c.insert(p.id, g.clone());
    }
    Ok(g)
}

#[derive(Debug, Deserialize)]
pub(crate) struct ImageQuery {
    pub(crate) image: Option<String>,
}

/// `GET /api/measurements[?image=NAME]`.
pub(crate) async fn list(
    State(s): State<Shared>,
    Query(q): Query<ImageQuery>,
) -> ApiResult<Json<Vec<Measurement>>> {
    Ok(Json(db(&s)?.measurements(q.image.as_deref())?))
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct CentreRequest {
    pub(crate) image: String,
    pub(crate) x: f64,
    pub(crate) y: f64,
    /// `light` or `dark`; without it the polarity is read at the click.
    #[serde(default)]
    pub(crate) polarity: Option<centring::Polarity>,
}

fn in_frame(p: &Photo, x: f64, y: f64) -> ApiResult<()> {
    if x.is_finite()
        && y.is_finite()
        && (0.0..=f64::from(p.width)).contains(&x)
        && (0.0..=f64::from(p.height)).contains(&y)
    {
        Ok(())
    } else {
        Err(unprocessable(format!(
            "position ({x}, {y}): expected a point inside the {}×{} image {:?}",
            p.width, p.height, p.name
        )))
    }
}

async fn run_centring(
    s: &Shared,
    p: &Photo,
    (x, y): (f64, f64),
    polarity: Option<centring::Polarity>,
) -> ApiResult<Centre> {
    in_frame(p, x, y)?;
    let g = gray(s, p).await?;
    let opt = centring::Options {
        polarity: polarity.or(s.centring.polarity),
        ..s.centring
    };
    blocking(move || {
        centring::centre(&g, x, y, &opt)
            .map_err(|e| unprocessable(format!("centring refused: {e}")))
    })
    .await
}

/// `POST /api/centre {image, x, y[, polarity]}`: the centre of the target near the click, light or
/// dark (`polarity` forces one), not stored.
pub(crate) async fn centre(
    State(s): State<Shared>,
    Json(r): Json<CentreRequest>,
) -> ApiResult<Json<Centre>> {
    let p = photo(&s, &r.image)?.clone();
    Ok(Json(run_centring(&s, &p, (r.x, r.y), r.polarity).await?))
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct MeasureRequest {
    pub(crate) image: String,
    pub(crate) point: String,
    pub(crate) x: f64,
    pub(crate) y: f64,
    #[serde(default)]
    pub(crate) sigma: Option<f64>,
    /// Centre the target near (x, y) and store its centre instead.
    #[serde(default)]
    pub(crate) centre: bool,
    /// With `centre`: `light` or `dark` targets; without it the polarity is read at the click.
    #[serde(default)]
    pub(crate) polarity: Option<centring::Polarity>,
}

#[derive(Debug, Serialize)]
pub(crate) struct MeasureResponse {
    pub(crate) measurement: Measurement,
    pub(crate) centre: Option<Centre>,
}

/// `POST /api/measurements {image, point, x, y[, sigma][, centre][, polarity]}`: measure (or
/// re-measure) a point.
pub(crate) async fn measure(
    State(s): State<Shared>,
    Json(r): Json<MeasureRequest>,
) -> ApiResult<(StatusCode, Json<MeasureResponse>)> {
    let p = photo(&s, &r.image)?.clone();
    in_frame(&p, r.x, r.y)?;
    let (x, y, sigma, method, c) = if r.centre {
        let c = run_centring(&s, &p, (r.x, r.y), r.polarity).await?;
        // The fit's σ describes the edge noise only; the floor keeps a centred measurement from
        // claiming more than the camera model can deliver.
        let sigma = r
            .sigma
            .unwrap_or_else(|| c.sigma_x.max(c.sigma_y).max(s.sigma_floor_px));
        (c.x, c.y, Some(sigma), Method::Centred, Some(c))
    } else {
        (r.x, r.y, r.sigma, Method::Manual, None)
    };
    let m = db(&s)?.measure(&r.image, &r.point, x, y, sigma, method)?;
    Ok((
        StatusCode::CREATED,
        Json(MeasureResponse {
            measurement: m,
            centre: c,
        }),
    ))
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct MoveRequest {
    pub(crate) x: f64,
    pub(crate) y: f64,
    #[serde(default)]
    pub(crate) sigma: Option<f64>,
}

/// `PUT /api/measurements/{id} {x, y[, sigma]}`: move a measurement by hand.
pub(crate) async fn move_to(
    State(s): State<Shared>,
    Path(id): Path<i64>,
    Json(r): Json<MoveRequest>,
) -> ApiResult<Json<Measurement>> {
    let current = db(&s)?.measurement(id)?;
    if let Some(p) = s.photo(&current.image) {
        in_frame(p, r.x, r.y)?;
    }
    Ok(Json(db(&s)?.move_to(id, r.x, r.y, r.sigma)?))
}

/// `DELETE /api/measurements/{id}`: the deleted measurement (kept in the history).
pub(crate) async fn delete(
    State(s): State<Shared>,
    Path(id): Path<i64>,
) -> ApiResult<Json<Measurement>> {
    Ok(Json(db(&s)?.delete(id)?))
}

#[derive(Debug, Deserialize)]
pub(crate) struct HistoryQuery {
    pub(crate) measurement: Option<i64>,
    pub(crate) limit: Option<usize>,
}

/// `GET /api/history[?measurement=ID][&limit=N]`, newest first.
pub(crate) async fn history(
    State(s): State<Shared>,
    Query(q): Query<HistoryQuery>,
) -> ApiResult<Json<serde_json::Value>> {
    let h = db(&s)?.history(q.measurement, q.limit.unwrap_or(200).min(10_000))?;
    Ok(Json(json!(h)))
}

/// The most points one response carries (`GET /api/project`, `GET /api/points`): a project's point
/// list after a large import must not make one response of 100 MB.
pub(crate) const POINTS_PAGE: usize = 5000;

/// `?offset=N&limit=M` of a paged list (limit at most [`POINTS_PAGE`]). Other parameters are
/// ignored: the page's own URL carries `?token=`.
#[derive(Debug, Default, Deserialize)]
pub(crate) struct PageQuery {
    #[serde(default)]
    pub(crate) offset: usize,
    pub(crate) limit: Option<usize>,
}

/// One page of points, the offset of the next page (`None` at the end) and the total.
fn points_page(
    s: &AppState,
    page: &PageQuery,
) -> ApiResult<(Vec<crate::pick::db::Point>, Option<usize>, usize)> {
    let limit = page.limit.unwrap_or(POINTS_PAGE).clamp(1, POINTS_PAGE);
    let db = db(s)?;
    let total = db.point_count()?;
    let points = db.points_page(page.offset, limit)?;
    let end = page.offset.saturating_add(points.len());
    Ok((points, (end < total).then_some(end), total))
}

/// `GET /api/points[?offset=N&limit=M]`: names and roles (the viewer's autocomplete), paged:
/// `{"points": [...], "next": offset or null, "total": n}`.
pub(crate) async fn points(
    State(s): State<Shared>,
    Query(page): Query<PageQuery>,
) -> ApiResult<Json<serde_json::Value>> {
    let (points, next, total) = points_page(&s, &page)?;
    Ok(Json(
        json!({"points": points, "next": next, "total": total}),
    ))
}

/// `GET /api/export.csv`: the `measurements.csv` text.
pub(crate) async fn export_text(State(s): State<Shared>) -> ApiResult<Response> {
    let text = db(&s)?.export_csv(s.project.image_sigma_px)?;
    Ok(([(header::CONTENT_TYPE, "text/csv; charset=utf-8")], text).into_response())
}

/// `POST /api/export`: writes the project's `measurements.csv` (the `[inputs] measurements` path)
/// for `packmap adjust`. A different file already there is kept as `NAME.bak-N` first.
pub(crate) async fn export_file(State(s): State<Shared>) -> ApiResult<Json<serde_json::Value>> {
    let text = db(&s)?.export_csv(s.project.image_sigma_px)?;
    let rows = text.lines().count().saturating_sub(1);
    let path = s.export_path.clone();
    let backup = blocking(move || {
        let io = |e: std::io::Error| {
            ApiError(
                StatusCode::INTERNAL_SERVER_ERROR,
                format!("{}: cannot write: {e}", path.display()),
            )
        };
        let mut backup = None;
        if let Ok(old) = crate::input::read_to_string(&path)
            && old != text
        {
            let mut n = 1;
            let bak = loop {
                let b = path.with_extension(format!("csv.bak-{n}"));
                if !b.exists() {
                    break b;
                }
                n += 1;
            };
            std::fs::write(&bak, old).map_err(io)?;
            backup = Some(bak.display().to_string());
        }
        // Write beside and rename, so a reader never sees half a file.
        let tmp = path.with_extension("csv.part");
        std::fs::write(&tmp, &text).map_err(io)?;
        std::fs::rename(&tmp, &path).map_err(io)?;
        Ok(backup)
    })
    .await?;
    Ok(Json(json!({
        "path": s.export_path.display().to_string(),
        "rows": rows,
        "backup": backup,
    })))
}

#[derive(Debug, Deserialize)]
pub(crate) struct ImportQuery {
    /// `project`: read the project's `measurements.csv` instead of the request body.
    pub(crate) from: Option<String>,
}

/// `POST /api/import` with a `measurements.csv` as the body, or `?from=project`.
pub(crate) async fn import(
    State(s): State<Shared>,
    Query(q): Query<ImportQuery>,
    body: String,
) -> ApiResult<Json<serde_json::Value>> {
    let (text, name) = match q.from.as_deref() {
        None => (body, "uploaded measurements.csv".to_string()),
        Some("project") => {
            let text = crate::input::read_to_string(&s.export_path).map_err(|e| {
                unprocessable(format!("{}: cannot read: {e}", s.export_path.display()))
            })?;
            (text, s.export_path.display().to_string())
        }
        Some(other) => {
            return Err(ApiError(
                StatusCode::BAD_REQUEST,
                format!("from={other:?}: expected \"project\" or no parameter"),
            ));
        }
    };
    // Parsing and the database work run off the server's one async thread, and the database lock is
    // taken per chunk of rows, so other requests are served between chunks (a 61 MB import would
    // otherwise block every request for minutes).
    let shared = s.clone();
    let summary = blocking(move || {
        let rows = crate::project::measurements_csv::parse(&text, &name)
            .map_err(|e| unprocessable(e.to_string()))?;
        if rows.len() > MAX_IMPORT_ROWS {
            return Err(ApiError(
                StatusCode::PAYLOAD_TOO_LARGE,
                format!(
                    "{name}: {} rows; at most {MAX_IMPORT_ROWS} per import: split the file",
                    rows.len()
                ),
            ));
        }
        let mut total = crate::pick::db::ImportSummary::default();
        for chunk in rows.chunks(IMPORT_CHUNK_ROWS) {
            total.add(db(&shared)?.import_rows(chunk)?);
        }
        Ok(total)
    })
    .await?;
    Ok(Json(json!(summary)))
}

/// The most rows one `POST /api/import` takes: 250,000 measurements are a block of 10,000 photos
/// with 25 targets each.
pub(crate) const MAX_IMPORT_ROWS: usize = 250_000;
/// Rows per database transaction of an import.
const IMPORT_CHUNK_ROWS: usize = 2_000;

#[derive(Debug, Deserialize)]
pub(crate) struct EpipolarQuery {
    pub(crate) image: String,
    pub(crate) x: f64,
    pub(crate) y: f64,
}

fn oriented<'a>(
    s: &'a AppState,
    p: &Photo,
) -> ApiResult<(&'a geometry::Orientation, crate::bundle::camera::Interior)> {
    let o = s.orientations.get(&p.name).ok_or_else(|| {
        unprocessable(format!(
            "image {:?} has no exterior orientation (give an exposures.csv with --exposures)",
            p.name
        ))
    })?;
    let io = s.interior(p).ok_or_else(|| {
        unprocessable(format!(
            "image {:?} has no camera (add [inputs] cameras)",
            p.name
        ))
    })?;
    Ok((o, io))
}

/// `GET /api/epipolar?image=A&x=U&y=V`: the epipolar curves of (U, V) of photo A in every other
/// oriented photo, `{"B": [[[u, v], …], …], …}`.
pub(crate) async fn epipolar(
    State(s): State<Shared>,
    Query(q): Query<EpipolarQuery>,
) -> ApiResult<Json<BTreeMap<String, Vec<Vec<[f64; 2]>>>>> {
    let a = photo(&s, &q.image)?;
    in_frame(a, q.x, q.y)?;
    let (oa, io_a) = oriented(&s, a)?;
    let mut out = BTreeMap::new();
    for b in s.photos.iter().filter(|b| b.name != a.name) {
        let Ok((ob, io_b)) = oriented(&s, b) else {
            continue;
        };
        let lines = geometry::epipolar(
            oa,
            &io_a,
            Vector2::new(q.x, q.y),
            ob,
            &io_b,
            f64::from(b.width),
            f64::from(b.height),
            1.0,
            4.0,
        );
        out.insert(b.name.clone(), lines);
    }
    Ok(Json(out))
}

#[derive(Debug, Deserialize)]
pub(crate) struct BackQuery {
    pub(crate) image: String,
}

#[derive(Debug, Serialize)]
pub(crate) struct BackProjected {
    pub(crate) point: String,
    pub(crate) projected: [f64; 2],
    pub(crate) measured: Option<[f64; 2]>,
    /// measured − projected (px).
    pub(crate) residual: Option<[f64; 2]>,
}

/// `GET /api/backprojection?image=A`: the object points (control or adjusted) projected into A, with
/// the residual vector of each measured one, so blunders stand out.
pub(crate) async fn backprojection(
    State(s): State<Shared>,
    Query(q): Query<BackQuery>,
) -> ApiResult<Json<Vec<BackProjected>>> {
    let p = photo(&s, &q.image)?;
    let (o, io) = oriented(&s, p)?;
    let measured = db(&s)?.measurements(Some(&p.name))?;
    let mut out = Vec::new();
    for (name, x) in &s.object_points {
        let Some(uv) = o.project(&io, x) else {
            continue;
        };
        let margin = 50.0;
        if uv.x < -margin
            || uv.y < -margin
            || uv.x > f64::from(p.width) + margin
            || uv.y > f64::from(p.height) + margin
        {
            continue;
        }
        let m = measured.iter().find(|m| &m.point == name);
        out.push(BackProjected {
            point: name.clone(),
            projected: [uv.x, uv.y],
            measured: m.map(|m| [m.x, m.y]),
            residual: m.map(|m| [m.x - uv.x, m.y - uv.y]),
        });
    }
    Ok(Json(out))
}
