//! A calibration's file and record, beside the campaign that holds its runs. The record
//! is the calibration's own JSON: the store keeps it whole and does not read inside it.

use super::{Result, Store, now};
use rusqlite::{OptionalExtension, params};

#[derive(Clone, Debug, PartialEq)]
pub struct CalibrationRow {
    pub name: String,
    pub file_path: String,
    pub content: String,
    /// `running` until the calibration has its answer and validation, then `done`.
    pub state: String,
    pub record: String,
    pub updated_at: f64,
}

impl Store {
    /// Writes (or replaces) the record of calibration `name`; its campaign must exist.
    pub fn save_calibration(
        &mut self,
        name: &str,
        file_path: &str,
        content: &str,
        done: bool,
        record: &str,
    ) -> Result<()> {
        self.conn
            .execute(
                "INSERT INTO calibrations (name, file_path, content, state, record, updated_at)
                 VALUES (?1, ?2, ?3, ?4, ?5, ?6)
                 ON CONFLICT(name) DO UPDATE SET file_path = ?2, content = ?3, state = ?4,
                     record = ?5, updated_at = ?6",
                params![
                    name,
                    file_path,
                    content,
                    if done { "done" } else { "running" },
                    record,
                    now()
                ],
            )
            .map_err(|e| self.err(e))?;
        Ok(())
    }

    pub fn calibration(&self, name: &str) -> Result<Option<CalibrationRow>> {
        self.conn
            .query_row(
                "SELECT name, file_path, content, state, record, updated_at FROM calibrations WHERE name = ?1",
                [name],
                |r| {
                    Ok(CalibrationRow {
                        name: r.get(0)?,
                        file_path: r.get(1)?,
                        content: r.get(2)?,
                        state: r.get(3)?,
                        record: r.get(4)?,
                        updated_at: r.get(5)?,
                    })
                },
            )
            .optional()
            .map_err(|e| self.err(e))
    }

    /// The calibrations' names.
    pub fn calibrations(&self) -> Result<Vec<String>> {
        let mut stmt = self
            .conn
            .prepare("SELECT name FROM calibrations ORDER BY name")
            .map_err(|e| self.err(e))?;
        let names = stmt
            .query_map([], |r| r.get(0))
            .map_err(|e| self.err(e))?
            .collect::<rusqlite::Result<Vec<String>>>()
            .map_err(|e| self.err(e))?;
        Ok(names)
    }
}
