//! The undo and redo endpoints over the database's undo stack (`pick::db::undo`): the
//! page's Undo and Redo buttons and its Ctrl+Z / Ctrl+Shift+Z call them.

use axum::Json;
use axum::extract::State;
use serde_json::json;

use super::api::{ApiError, db};
use super::state::Shared;
use crate::pick::db::UndoStatus;

/// `GET /api/undo`: the next undo and redo (`null` when a stack is empty) and the stacks' depths.
pub(crate) async fn status(State(s): State<Shared>) -> Result<Json<UndoStatus>, ApiError> {
    Ok(Json(db(&s)?.undo_status()?))
}

/// `POST /api/undo`: reverts the newest edit; `{"step": {...}, "measurement": m or null, "status":
/// {...}}`. 409 when there is nothing to undo or the measurement changed since.
pub(crate) async fn undo(State(s): State<Shared>) -> Result<Json<serde_json::Value>, ApiError> {
    let mut db = db(&s)?;
    let step = db.undo()?;
    Ok(Json(
        json!({"step": step.step, "measurement": step.measurement, "status": db.undo_status()?}),
    ))
}

/// `POST /api/redo`: re-applies the most recently undone edit (409 when there is none).
pub(crate) async fn redo(State(s): State<Shared>) -> Result<Json<serde_json::Value>, ApiError> {
    let mut db = db(&s)?;
    let step = db.redo()?;
    Ok(Json(
        json!({"step": step.step, "measurement": step.measurement, "status": db.undo_status()?}),
    ))
}
