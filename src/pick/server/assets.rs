//! The single-page application, embedded in the binary so the picker works offline and loads
//! nothing from elsewhere (plain JavaScript, no build step, no CDN).

use std::collections::HashMap;

use axum::extract::Query;
use axum::http::header;
use axum::response::IntoResponse;

const INDEX: &str = include_str!("../assets/index.html");
const APP: &str = include_str!("../assets/app.js");
const STYLE: &str = include_str!("../assets/style.css");

/// The page, with the token (which the guard has already checked) in its script and style URLs:
/// the browser fetches those without our header, and every request must carry the token.
pub(crate) async fn index(Query(q): Query<HashMap<String, String>>) -> impl IntoResponse {
    let token: String = q
        .get("token")
        .map(|t| t.chars().filter(char::is_ascii_hexdigit).collect())
        .unwrap_or_default();
    (
        [(header::CONTENT_TYPE, "text/html; charset=utf-8")],
        INDEX.replace("{{TOKEN}}", &token),
    )
}

pub(crate) async fn app() -> impl IntoResponse {
    (
        [(header::CONTENT_TYPE, "text/javascript; charset=utf-8")],
        APP,
    )
}

pub(crate) async fn style() -> impl IntoResponse {
    ([(header::CONTENT_TYPE, "text/css; charset=utf-8")], STYLE)
}
