//! Tasks in the database: the `tasks` table (name → tags to avoid, tags to touch) that
//! `semgrasp query --task` reads, seeded with the project's three by the schema.
//!
//! In: [`Task`]s. Out: the table's rows, by name.

use super::{Store, StoreError, corrupt};
use rusqlite::params;
use semgrasp_core::grasp::query::tasks::{Task, validate};

impl Store {
    /// Every task, by name.
    pub fn tasks(&self) -> Result<Vec<Task>, StoreError> {
        let mut st = self.conn.prepare("SELECT name, avoid, touch FROM tasks ORDER BY name")?;
        let rows = st.query_map([], |r| {
            Ok((r.get::<_, String>(0)?, r.get::<_, String>(1)?, r.get::<_, String>(2)?))
        })?;
        let mut out = Vec::new();
        for row in rows {
            let (name, avoid, touch) = row?;
            let tags = |column: &str, text: &str| {
                serde_json::from_str::<Vec<String>>(text)
                    .map_err(|e| corrupt(column, format!("task {name:?}: {e}")))
            };
            out.push(Task { avoid: tags("tasks.avoid", &avoid)?, touch: tags("tasks.touch", &touch)?, name });
        }
        Ok(out)
    }

    /// Adds or replaces these tasks (one transaction; the list is checked first).
    pub fn set_tasks(&mut self, tasks: &[Task]) -> Result<(), StoreError> {
        validate(tasks).map_err(|e| StoreError::Invalid(e.to_string()))?;
        let tx = self.conn.transaction()?;
        for t in tasks {
            let json = |v: &Vec<String>| {
                serde_json::to_string(v).map_err(|source| StoreError::Json { what: "task tags", source })
            };
            tx.execute(
                "INSERT OR REPLACE INTO tasks (name, avoid, touch) VALUES (?1, ?2, ?3)",
                params![t.name, json(&t.avoid)?, json(&t.touch)?],
            )?;
        }
        tx.commit()?;
        Ok(())
    }

    /// Removes a task; whether it was there.
    pub fn remove_task(&mut self, name: &str) -> Result<bool, StoreError> {
        Ok(self.conn.execute("DELETE FROM tasks WHERE name = ?1", params![name])? > 0)
    }
}
