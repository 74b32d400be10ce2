//! Undo and redo of the user's edits, on the history table: each history row carries an
//! `undo` state. A user's create, replace, move or delete is `applied` (on the undo stack); undoing it
//! makes it `undone` (on the redo stack) and redoing it `applied` again; a new edit turns every
//! `undone` row into `discarded` (a linear history: the steps undone before it cannot be redone on
//! top of it). Imports are `final`, and an import freezes the rows before it, so undo never reaches
//! behind an import. Undo and redo are themselves written to the history (`final`, `reverts` = the row
//! they reverted), so nothing a user measured is lost.

use rusqlite::{Connection, OptionalExtension, Transaction, params};
use serde::Serialize;

use super::{
    Database, DbError, HISTORY_COLUMNS, Measurement, Origin, Result, get_measurement,
    history_entry, image_id, now_utc, record,
};

pub(super) const APPLIED: &str = "applied";
const UNDONE: &str = "undone";
const DISCARDED: &str = "discarded";
pub(super) const FINAL: &str = "final";

/// Columns added to a history table of an earlier packmap: rows written before them are `final`
/// (they lack the old method and creation time an undo restores).
const ADDED_COLUMNS: [(&str, &str); 4] = [
    ("old_method", "TEXT"),
    ("old_created", "TEXT"),
    ("undo", "TEXT NOT NULL DEFAULT 'final'"),
    ("reverts", "INTEGER"),
];

pub(super) fn migrate(conn: &Connection) -> Result<()> {
    let have: Vec<String> = {
        let mut st = conn.prepare("PRAGMA table_info(history)")?;
        st.query_map([], |r| r.get::<_, String>(1))?
            .collect::<rusqlite::Result<_>>()?
    };
    for (name, kind) in ADDED_COLUMNS {
        if !have.iter().any(|h| h == name) {
            conn.execute_batch(&format!("ALTER TABLE history ADD COLUMN {name} {kind}"))?;
        }
    }
    conn.execute_batch("CREATE INDEX IF NOT EXISTS history_undo ON history (undo, id)")?;
    Ok(())
}

/// A new edit: what was undone can no longer be redone.
pub(super) fn clear_redo(tx: &Transaction<'_>) -> Result<()> {
    tx.execute(
        "UPDATE history SET undo = ?1 WHERE undo = ?2",
        params![DISCARDED, UNDONE],
    )?;
    Ok(())
}

/// An import changes measurements under the user's edits: undo stops at it.
pub(super) fn end_at_import(tx: &Transaction<'_>) -> Result<()> {
    tx.execute(
        "UPDATE history SET undo = ?1 WHERE undo IN (?2, ?3)",
        params![FINAL, APPLIED, UNDONE],
    )?;
    Ok(())
}

/// A position and σ of a measurement, as the history holds it.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Position {
    x: f64,
    y: f64,
    sigma: Option<f64>,
}

/// One history row on the undo or redo stack.
#[derive(Debug, Clone)]
struct Step {
    id: i64,
    at: String,
    action: String,
    measurement: i64,
    image: String,
    point: String,
    old: Option<Position>,
    new: Option<Position>,
    method: String,
    old_method: Option<String>,
    old_created: Option<String>,
}

/// What an undo or redo names: the edit, the photo and the point.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub(crate) struct StepSummary {
    /// The history row of the edit.
    pub(crate) history: i64,
    /// `create`, `replace`, `move` or `delete`.
    pub(crate) action: String,
    pub(crate) measurement: i64,
    pub(crate) image: String,
    pub(crate) point: String,
}

/// The next undo and redo, and how many steps each stack holds.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub(crate) struct UndoStatus {
    pub(crate) undo: Option<StepSummary>,
    pub(crate) redo: Option<StepSummary>,
    pub(crate) undo_depth: usize,
    pub(crate) redo_depth: usize,
}

/// The result of an undo or redo: the step and the measurement as it is now (`None`: deleted).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub(crate) struct UndoStep {
    pub(crate) step: StepSummary,
    pub(crate) measurement: Option<Measurement>,
}

impl Step {
    fn summary(&self) -> StepSummary {
        StepSummary {
            history: self.id,
            action: self.action.clone(),
            measurement: self.measurement,
            image: self.image.clone(),
            point: self.point.clone(),
        }
    }
}

fn position(xy: Option<[f64; 2]>, sigma: Option<f64>) -> Option<Position> {
    xy.map(|[x, y]| Position { x, y, sigma })
}

/// The newest `applied` row (the next undo) or the oldest `undone` one (the next redo).
fn top(conn: &Connection, state: &str) -> Result<Option<Step>> {
    let order = if state == APPLIED { "DESC" } else { "ASC" };
    let sql = format!(
        "SELECT {HISTORY_COLUMNS}, old_method, old_created
         FROM history WHERE undo = ?1 ORDER BY id {order} LIMIT 1"
    );
    Ok(conn
        .query_row(&sql, [state], |r| {
            let e = history_entry(r)?;
            Ok(Step {
                old: position(e.old, e.old_sigma),
                new: position(e.new, e.new_sigma),
                id: e.id,
                at: e.at,
                action: e.action,
                measurement: e.measurement,
                image: e.image,
                point: e.point,
                method: e.method,
                old_method: r.get(13)?,
                old_created: r.get(14)?,
            })
        })
        .optional()?)
}

fn depth(conn: &Connection, state: &str) -> Result<usize> {
    let n: i64 = conn.query_row(
        "SELECT COUNT(*) FROM history WHERE undo = ?1",
        [state],
        |r| r.get(0),
    )?;
    Ok(usize::try_from(n).unwrap_or(0))
}

fn describe(m: Option<&Measurement>) -> String {
    match m {
        Some(m) => format!("at ({}, {}) in {} for point {}", m.x, m.y, m.image, m.point),
        None => "deleted".to_string(),
    }
}

/// Moves the measurement of `step` from `from` to `to` (`None` = absent), refusing when it is not
/// at `from` now (another tab, a script or a second picker changed it), so an undo never overwrites
/// work it does not know about.
fn shift(
    tx: &Transaction<'_>,
    step: &Step,
    verb: &str,
    from: Option<Position>,
    to: Option<(Position, &str, &str)>,
) -> Result<Option<Measurement>> {
    let current = match get_measurement(tx, step.measurement) {
        Ok(m) => Some(m),
        Err(DbError::NotFound(_)) => None,
        Err(e) => return Err(e),
    };
    let as_expected = match (&current, from) {
        (Some(m), Some(p)) => {
            (m.x, m.y, m.sigma) == (p.x, p.y, p.sigma)
                && (&m.image, &m.point) == (&step.image, &step.point)
        }
        (None, None) => true,
        _ => false,
    };
    if !as_expected {
        return Err(DbError::Conflict(format!(
            "cannot {verb} the {} of point {} in {}: the measurement changed since (it is {} now); nothing was changed",
            step.action,
            step.point,
            step.image,
            describe(current.as_ref())
        )));
    }
    let now = now_utc();
    match (&current, to) {
        (Some(_), None) => {
            tx.execute("DELETE FROM measurements WHERE id = ?1", [step.measurement])?;
        }
        (Some(_), Some((p, method, _))) => {
            tx.execute(
                "UPDATE measurements SET x = ?2, y = ?3, sigma = ?4, method = ?5, updated = ?6 WHERE id = ?1",
                params![step.measurement, p.x, p.y, p.sigma, method, now],
            )?;
        }
        (None, Some((p, method, created))) => {
            let img = image_id(tx, &step.image)?;
            let taken: Option<i64> = tx
                .query_row(
                    "SELECT m.id FROM measurements m JOIN points p ON p.id = m.point_id
                     WHERE m.image_id = ?1 AND p.name = ?2",
                    params![img, step.point],
                    |r| r.get(0),
                )
                .optional()?;
            if let Some(other) = taken {
                return Err(DbError::Conflict(format!(
                    "cannot {verb} the {} of point {} in {}: measurement {other} measures that point there now; nothing was changed",
                    step.action, step.point, step.image
                )));
            }
            let pt = super::ensure_point(tx, &step.point)?;
            tx.execute(
                "INSERT INTO measurements (id, image_id, point_id, x, y, sigma, method, created, updated)
                 VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9)",
                params![step.measurement, img, pt, p.x, p.y, p.sigma, method, created, now],
            )?;
        }
        (None, None) => {}
    }
    let after = match to {
        Some(_) => Some(get_measurement(tx, step.measurement)?),
        None => None,
    };
    record(
        tx,
        verb,
        current.as_ref(),
        after.as_ref(),
        Origin::Revert(step.id),
    )?;
    Ok(after)
}

/// Puts the reverted `step` on the other stack (`state`) and commits the revert.
fn settle(
    tx: Transaction<'_>,
    step: &Step,
    state: &str,
    measurement: Option<Measurement>,
) -> Result<UndoStep> {
    tx.execute(
        "UPDATE history SET undo = ?2 WHERE id = ?1",
        params![step.id, state],
    )?;
    tx.commit()?;
    Ok(UndoStep {
        step: step.summary(),
        measurement,
    })
}

impl Database {
    /// The next undo and redo.
    pub(crate) fn undo_status(&self) -> Result<UndoStatus> {
        Ok(UndoStatus {
            undo: top(&self.conn, APPLIED)?.map(|s| s.summary()),
            redo: top(&self.conn, UNDONE)?.map(|s| s.summary()),
            undo_depth: depth(&self.conn, APPLIED)?,
            redo_depth: depth(&self.conn, UNDONE)?,
        })
    }

    /// Reverts the newest edit: a new measurement is deleted, a moved or replaced one goes back to
    /// its old position, σ and method, a deleted one comes back with its id.
    pub(crate) fn undo(&mut self) -> Result<UndoStep> {
        let tx = self.conn.transaction()?;
        let step = top(&tx, APPLIED)?.ok_or_else(|| {
            DbError::Conflict(
                "nothing to undo: no edit in this database since it was created or last imported"
                    .into(),
            )
        })?;
        let method = step.old_method.as_deref().unwrap_or(&step.method);
        let created = step.old_created.clone().unwrap_or_else(now_utc);
        let to = step.old.map(|p| (p, method, created.as_str()));
        let measurement = shift(&tx, &step, "undo", step.new, to)?;
        settle(tx, &step, UNDONE, measurement)
    }

    /// Re-applies the most recently undone edit.
    pub(crate) fn redo(&mut self) -> Result<UndoStep> {
        let tx = self.conn.transaction()?;
        let step = top(&tx, UNDONE)?
            .ok_or_else(|| DbError::Conflict("nothing to redo: no undone edit".into()))?;
        let to = step
            .new
            .map(|p| (p, step.method.as_str(), step.at.as_str()));
        let measurement = shift(&tx, &step, "redo", step.old, to)?;
        settle(tx, &step, APPLIED, measurement)
    }
}

#[cfg(test)]
mod tests {
    use super::super::{Image, Method};
    use super::*;

    fn db() -> Database {
        let mut db = Database::in_memory().expect("db");
        db.upsert_image(&Image {
            id: 0,
            name: "IMG_1".into(),
            path: None,
            width: Some(400),
            height: Some(300),
            camera: None,
            sha256: None,
        })
        .expect("image");
        db
    }

    fn at(db: &Database) -> Vec<(String, f64, f64, Option<f64>, Method)> {
        db.measurements(None)
            .expect("list")
            .into_iter()
            .map(|m| (m.point, m.x, m.y, m.sigma, m.method))
            .collect()
    }

    #[test]
    fn undo_reverts_create_move_and_delete_and_redo_reapplies() {
        let mut db = db();
        let m = db
            .measure("IMG_1", "7", 10.0, 20.0, Some(0.2), Method::Centred)
            .expect("measure");
        db.move_to(m.id, 11.5, 21.5, None).expect("move");
        db.delete(m.id).expect("delete");
        assert!(at(&db).is_empty());
        // Undo the delete: back with its id, at the moved position, manual (the move made it so).
        let u = db.undo().expect("undo delete");
        assert_eq!(u.step.action, "delete");
        assert_eq!(u.measurement.as_ref().map(|m| m.id), Some(m.id));
        assert_eq!(
            at(&db),
            [("7".into(), 11.5, 21.5, Some(0.2), Method::Manual)]
        );
        // Undo the move: the old position and the old method.
        assert_eq!(db.undo().expect("undo move").step.action, "move");
        assert_eq!(
            at(&db),
            [("7".into(), 10.0, 20.0, Some(0.2), Method::Centred)]
        );
        // Undo the creation: gone.
        let u = db.undo().expect("undo create");
        assert_eq!((u.step.action.as_str(), u.measurement), ("create", None));
        assert!(at(&db).is_empty());
        let e = db.undo().expect_err("empty stack");
        assert!(matches!(e, DbError::Conflict(_)) && e.to_string().contains("nothing to undo"));
        // Redo in order: create, move, delete.
        let s = db.undo_status().expect("status");
        assert_eq!((s.undo_depth, s.redo_depth), (0, 3));
        assert_eq!(s.redo.map(|r| r.action), Some("create".into()));
        db.redo().expect("redo create");
        assert_eq!(
            at(&db),
            [("7".into(), 10.0, 20.0, Some(0.2), Method::Centred)]
        );
        db.redo().expect("redo move");
        assert_eq!(
            at(&db),
            [("7".into(), 11.5, 21.5, Some(0.2), Method::Manual)]
        );
        db.redo().expect("redo delete");
        assert!(at(&db).is_empty());
        let e = db.redo().expect_err("nothing left");
        assert!(e.to_string().contains("nothing to redo"), "{e}");
        // Undo and redo are in the history too.
        let h = db.history(Some(m.id), 20).expect("history");
        let actions: Vec<&str> = h.iter().map(|e| e.action.as_str()).collect();
        assert_eq!(
            actions,
            [
                "redo", "redo", "redo", "undo", "undo", "undo", "delete", "move", "create"
            ]
        );
    }

    #[test]
    fn a_new_edit_clears_the_redo_stack_and_replace_restores_the_old_sigma() {
        let mut db = db();
        db.measure("IMG_1", "1", 5.0, 6.0, None, Method::Manual)
            .expect("1");
        db.measure("IMG_1", "2", 7.0, 8.0, None, Method::Manual)
            .expect("2");
        db.undo().expect("undo 2");
        db.measure("IMG_1", "3", 9.0, 9.5, None, Method::Manual)
            .expect("3");
        let s = db.undo_status().expect("status");
        assert_eq!((s.undo_depth, s.redo_depth), (2, 0));
        assert!(db.redo().is_err(), "the undone 2 cannot come back over 3");
        // Re-measuring a point replaces it; undo restores the first measurement exactly.
        db.measure("IMG_1", "1", 5.5, 6.5, Some(0.3), Method::Centred)
            .expect("replace 1");
        assert_eq!(db.undo().expect("undo replace").step.action, "replace");
        let first = at(&db);
        assert_eq!(first[0], ("1".into(), 5.0, 6.0, None, Method::Manual));
    }

    #[test]
    fn undo_stops_at_an_import_and_refuses_a_changed_measurement() {
        let mut db = db();
        db.measure("IMG_1", "1", 5.0, 6.0, None, Method::Manual)
            .expect("1");
        db.import_csv("photo,point,x_px,y_px\nIMG_1,2,1,2\n", "m.csv")
            .expect("import");
        let e = db.undo().expect_err("behind an import");
        assert!(e.to_string().contains("nothing to undo"), "{e}");
        // A measurement changed behind the picker's back is not overwritten.
        let m = db
            .measure("IMG_1", "4", 1.0, 1.0, None, Method::Manual)
            .expect("4");
        db.conn
            .execute("UPDATE measurements SET x = 2 WHERE id = ?1", [m.id])
            .expect("outside change");
        let e = db.undo().expect_err("changed");
        assert!(
            e.to_string()
                .contains("cannot undo the create of point 4 in IMG_1: the measurement changed"),
            "{e}"
        );
        assert_eq!(db.measurements(None).expect("list").len(), 3);
    }

    #[test]
    fn an_earlier_history_table_gains_the_undo_columns() {
        let conn = Connection::open_in_memory().expect("db");
        conn.execute_batch(
            "CREATE TABLE history (id INTEGER PRIMARY KEY, at TEXT NOT NULL, action TEXT NOT NULL,
             measurement_id INTEGER NOT NULL, image TEXT NOT NULL, point TEXT NOT NULL,
             old_x REAL, old_y REAL, old_sigma REAL, new_x REAL, new_y REAL, new_sigma REAL,
             method TEXT NOT NULL);
             INSERT INTO history (at, action, measurement_id, image, point, new_x, new_y, method)
             VALUES ('t', 'create', 1, 'IMG_1', '1', 1, 2, 'manual');",
        )
        .expect("old schema");
        let db = Database::init(conn).expect("migrated");
        let s = db.undo_status().expect("status");
        assert_eq!((s.undo_depth, s.redo_depth), (0, 0), "old rows are final");
    }
}
