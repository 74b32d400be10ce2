//! Stopping the picker from its page: the same clean stop as Ctrl-C in the terminal that
//! started it. Every measurement is committed to the database when it is made, so a stop loses
//! nothing; it only ends the server, and `packmap pick` exits.

use std::sync::Arc;

use axum::Json;
use axum::extract::State;
use serde_json::json;

use super::api::Shared;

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

/// `POST /api/stop`: answers, then the server closes its connections and ends.
pub(crate) async fn stop(State(s): State<Shared>) -> Json<serde_json::Value> {
    s.stop.request();
    Json(json!({
        "stopping": true,
        "database": s.database_path.display().to_string(),
        "export_path": s.export_path.display().to_string(),
    }))
}
