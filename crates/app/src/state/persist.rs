//! The app and its object database: open an object from one, save into one, and keep it
//! current (annotations on every change, grasps when a run finishes).
//!
//! In: a database file and an object name. Out: the attached [`StoreLink`], status messages
//! naming the file when the database refuses.

use super::{App, RunState, RunView, StoreLink};
use crate::loaded::{AppError, LoadedObject};
use semgrasp_core::grasp::planner::PlannedGrasp;
use semgrasp_store::Store;
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Instant;

impl App {
    pub(super) fn open_from_store(&mut self, path: PathBuf, name: &str) {
        let result = Store::open(&path)
            .map_err(|e| AppError::Store { path: path.clone(), source: e.into() })
            .and_then(|store| {
                let object = LoadedObject::from_store(&store, &path, name)?;
                let annotations = store
                    .annotations(name)
                    .map_err(|e| AppError::Store { path: path.clone(), source: e.into() })?;
                Ok((store, object, annotations))
            });
        match result {
            Ok((store, object, annotations)) => {
                let (planes, unread) = match store.manual_planes(name) {
                    Ok(p) => (p, None),
                    Err(e) => (Vec::new(), Some(e)),
                };
                self.replace_object(object, annotations, planes, None);
                if let Some(e) = unread {
                    self.status = format!("{}: stable planes not read: {e}", path.display());
                }
                self.store = Some(StoreLink { path, store });
                self.restore_grasps();
            }
            Err(e) => self.status = e.to_string(),
        }
    }

    pub(super) fn save_to_store(&mut self, path: PathBuf) {
        let Some(source) = self.object.source.clone() else {
            self.status = "the embedded mug has no file to store; open a scan first".into();
            return;
        };
        let result = (|| -> Result<(), semgrasp_store::StoreError> {
            let mut store = Store::open(&path)?;
            if store.object_id(&self.object.name).is_err() {
                store.add_object(
                    &self.object.name,
                    &self.object.model,
                    &source,
                    Some(&self.object.plan.decomposition),
                    &self.doc.annotations,
                )?;
            } else {
                store.set_annotations(&self.object.name, &self.doc.annotations)?;
            }
            // The teacher's mass replaces the model's (scaled inertia, same distribution).
            if let Some(m) = self.doc.settings.mass {
                store.set_mass(&self.object.name, m)?;
            }
            store.set_manual_planes(&self.object.name, &self.doc.planes)?;
            self.store = Some(StoreLink { path: path.clone(), store });
            Ok(())
        })();
        match result {
            Ok(()) => {
                self.status = format!("saved {} to {}", self.object.name, path.display());
                self.save_grasps();
            }
            Err(e) => self.status = format!("{}: {e}", path.display()),
        }
    }

    pub(super) fn save_grasps(&mut self) {
        let (Some(link), Some(result)) = (&mut self.store, &self.run.result) else { return };
        // Every planner parameter and the fingerprint `plan --db` gives the same run; the
        // teacher's own stable planes are planning input too (in the constraints, as there).
        let hands: Vec<&semgrasp_core::grasp::hand::Hand> =
            self.hands.hands.iter().map(|h| h.hand.as_ref()).collect();
        let constraints =
            semgrasp_core::semantics::annotation::file_to_json(&self.doc.annotations, &self.doc.planes);
        let mut params = semgrasp_store::fingerprint::run_params(&self.doc.settings.options());
        // Middle planes the teacher moved are planning input too.
        let moved = &self.doc.settings.middle_planes;
        if moved.iter().any(Option::is_some) {
            params["middle_planes"] = moved
                .iter()
                .map(|m| match m {
                    Some(p) => serde_json::json!({"point": <[f64; 3]>::from(p.point), "normal": <[f64; 3]>::from(p.normal)}),
                    None => serde_json::Value::Null,
                })
                .collect();
        }
        let stamped = link.store.object_source_hash(&self.object.name).and_then(|source| {
            let hashes = hands
                .iter()
                .map(|h| semgrasp_store::fingerprint::hand_hash(h))
                .collect::<Result<Vec<_>, _>>()?;
            Ok(semgrasp_store::fingerprint::stamp(params, &source, &constraints, &hashes))
        });
        let params = match stamped {
            Ok(p) => p,
            Err(e) => {
                self.status = format!("{}: grasps not saved: {e}", link.path.display());
                return;
            }
        };
        let run = semgrasp_store::grasps::NewRun {
            params,
            seed: self.doc.settings.options().seed,
            constraints,
            started: semgrasp_store::now(),
            seconds: result.seconds,
            candidates: result.candidates,
            force_closure: result.force_closure,
            stats: serde_json::json!({ "kept": result.grasps.len() }),
        };
        if let Err(e) = link.store.replace_grasps(&self.object.name, &run, &hands, &result.grasps) {
            self.status = format!("{}: grasps not saved: {e}", link.path.display());
        }
    }

    /// Shows the attached database's stored grasps of this object (as the last run left them)
    /// instead of replanning; any edit replans. Grasps of hands not loaded are left out.
    pub fn restore_grasps(&mut self) {
        let Some(link) = &self.store else { return };
        let (gravity, stored) = match link.store.grasps(&self.object.name) {
            Ok(Some((run, grasps))) => (run.gravity(), grasps),
            Ok(None) => return,
            Err(e) => {
                self.status = format!("{}: stored grasps not read: {e}", link.path.display());
                return;
            }
        };
        let grasps: Vec<Arc<PlannedGrasp>> = stored
            .iter()
            .filter_map(|g| {
                let hand = self.hands.hands.iter().position(|h| h.hand.name == g.hand)?;
                g.to_planned(hand, &self.hands.hands[hand].hand, &gravity)
            })
            .map(Arc::new)
            .collect();
        if grasps.is_empty() {
            return;
        }
        let generation = self.worker.cancel();
        self.status = format!("{} stored grasps restored from {}", grasps.len(), link.path.display());
        self.run = RunView {
            generation,
            state: RunState::Done,
            grasps,
            progress: (0, 0, 0),
            result: None,
            asked: Instant::now(),
            first_grasp: None,
            cancelled: self.run.cancelled,
            cancelled_generations: Vec::new(),
        };
    }
}
