//! Stopping the picker from its page: the same clean stop as Ctrl-C in the terminal that
//! started it. Every measurement is committed to the database when it is made, so a stop loses
//! nothing; it only ends the server, and `packmap pick` exits.

use axum::Json;
use axum::extract::State;
use serde_json::json;

use super::state::Shared;

/// `POST /api/stop`: answers, then the server closes its connections and ends.
pub(crate) async fn stop(State(s): State<Shared>) -> Json<serde_json::Value> {
    s.stop.request();
    Json(json!({
        "stopping": true,
        "database": s.database_path.display().to_string(),
        "export_path": s.export_path.display().to_string(),
    }))
}
