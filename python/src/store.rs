//! `semgrasp._native.Store`: an object database opened read-only, its objects and the robot's
//! query (the same question and answer as `semgrasp query --json`, [`semgrasp_store::ask`]).

use pyo3::prelude::*;
use semgrasp_store::ask::{self, Ask};
use std::path::PathBuf;
use std::sync::Mutex;

/// An open database (read-only).
#[pyclass(frozen, module = "semgrasp._native")]
pub struct Store {
    path: PathBuf,
    store: Mutex<semgrasp_store::Store>,
}

fn db(path: &std::path::Path) -> String {
    format!("database {}", path.display())
}

#[pymethods]
impl Store {
    /// Opens a database read-only (it is never changed).
    #[staticmethod]
    fn open(path: PathBuf) -> PyResult<Store> {
        let store =
            semgrasp_store::Store::open_read_only(&path).map_err(|e| crate::error::with(&db(&path), &e))?;
        Ok(Store { path, store: Mutex::new(store) })
    }

    /// The database's file.
    #[getter]
    fn path(&self) -> PathBuf {
        self.path.clone()
    }

    /// The objects' names.
    fn objects(&self) -> PyResult<Vec<String>> {
        let s = self.store.lock().map_err(|_| crate::error::msg("the database handle is poisoned"))?;
        let list = s.objects().map_err(|e| crate::error::with(&db(&self.path), &e))?;
        Ok(list.into_iter().map(|o| o.name).collect())
    }

    /// The robot's query as JSON text (`query --json`'s): `pose` is `stable:K[:YAW]@X,Y,Z` or a
    /// 4×4 JSON matrix, `scene` the scene file's JSON, `tasks` a task file's JSON.
    #[pyo3(signature = (object, pose, scene, task=None, tasks=None, avoid_tags=Vec::new(), hand=None, side=None,
        limit=10, validated=false, place=None, regrasp=None, no_table=false, explain=false))]
    #[expect(
        clippy::too_many_arguments,
        reason = "the query's options, one keyword each as on the command line"
    )]
    fn query_json(
        &self,
        py: Python<'_>,
        object: String,
        pose: String,
        scene: &str,
        task: Option<String>,
        tasks: Option<&str>,
        avoid_tags: Vec<String>,
        hand: Option<String>,
        side: Option<&str>,
        limit: usize,
        validated: bool,
        place: Option<String>,
        regrasp: Option<[usize; 2]>,
        no_table: bool,
        explain: bool,
    ) -> PyResult<String> {
        let side = side
            .map(|s| {
                semgrasp_core::grasp::hand::Side::from_name(s)
                    .ok_or_else(|| crate::error::msg(format!("side must be left, right or none, not {s:?}")))
            })
            .transpose()?;
        let q = Ask {
            object,
            pose,
            obstacles: ask::scene(scene).map_err(|e| crate::error::with("scene", &e))?,
            task,
            tasks: tasks.map(ask::tasks).transpose().map_err(|e| crate::error::with("tasks", &e))?,
            avoid_tags,
            hand,
            side,
            limit,
            validated,
            place,
            regrasp,
            no_table,
            explain,
        };
        let store = &self.store;
        crate::cancel::run(py, "semgrasp-py-query", |_| {
            let s = store.lock().map_err(|_| crate::error::msg("the database handle is poisoned"))?;
            let asked = ask::ask(&s, &q).map_err(|e| crate::error::with("", &e))?;
            let v = asked.to_json(explain).map_err(|e| crate::error::with("", &e))?;
            serde_json::to_string(&v).map_err(|e| crate::error::msg(e.to_string()))
        })?
    }
}
