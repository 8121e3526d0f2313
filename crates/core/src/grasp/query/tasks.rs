//! Tasks as data: what a task asks of a grasp, in primitive tags — the tags whose primitives
//! the hand must keep away from (pouring keeps the opening free) and those a contact must lie
//! on (a handover may ask for the handle to be left to the other hand, a pick for the body to
//! be held).
//!
//! In: a task file (`{"tasks": [{"name", "avoid": [tags], "touch": [tags]}]}`), or the
//! database's `tasks` table. Out: [`Task`]s; [`defaults`] are the three the project ships
//! (`pour` → avoid `opening`, `handover` → avoid `handle`, `place` → avoid `fragile`).

use serde::{Deserialize, Serialize};

/// One task.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Task {
    /// Its name (`--task NAME`).
    pub name: String,
    /// Tags whose primitives no contact may lie in and no link may come near.
    #[serde(default)]
    pub avoid: Vec<String>,
    /// Tags each of which some contact must lie on (in a primitive with the tag).
    #[serde(default)]
    pub touch: Vec<String>,
}

/// A task file.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TaskFile {
    /// The tasks.
    pub tasks: Vec<Task>,
}

/// A task list that cannot be used.
#[derive(Debug, thiserror::Error, PartialEq, Eq)]
pub enum TaskError {
    /// A task without a name, an empty tag, or a name twice.
    #[error("{0}")]
    Invalid(String),
}

/// The three tasks the project ships.
pub fn defaults() -> Vec<Task> {
    [("pour", "opening"), ("handover", "handle"), ("place", "fragile")]
        .iter()
        .map(|(n, t)| Task { name: (*n).into(), avoid: vec![(*t).into()], touch: Vec::new() })
        .collect()
}

/// Checks a task list: names non-empty and distinct, tags non-empty, no tag both avoided and
/// touched.
pub fn validate(tasks: &[Task]) -> Result<(), TaskError> {
    for (i, t) in tasks.iter().enumerate() {
        if t.name.trim().is_empty() {
            return Err(TaskError::Invalid(format!("tasks[{i}] has an empty name")));
        }
        if tasks[..i].iter().any(|u| u.name == t.name) {
            return Err(TaskError::Invalid(format!("task {:?} is given twice", t.name)));
        }
        if let Some(tag) = t.avoid.iter().chain(&t.touch).find(|s| s.trim().is_empty()) {
            return Err(TaskError::Invalid(format!("task {:?} has an empty tag {tag:?}", t.name)));
        }
        if let Some(tag) = t.avoid.iter().find(|a| t.touch.contains(a)) {
            return Err(TaskError::Invalid(format!(
                "task {:?} both avoids and touches the tag {tag:?}",
                t.name
            )));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_defaults_are_the_documented_three_and_valid() {
        let d = defaults();
        assert_eq!(validate(&d), Ok(()));
        let pour = d.iter().find(|t| t.name == "pour").map(|t| t.avoid.clone());
        assert_eq!(pour, Some(vec!["opening".to_string()]));
        assert_eq!(d.len(), 3);
    }

    #[test]
    fn a_task_given_twice_or_avoiding_what_it_touches_is_refused() {
        let t = |n: &str, a: &[&str], c: &[&str]| Task {
            name: n.into(),
            avoid: a.iter().map(|s| s.to_string()).collect(),
            touch: c.iter().map(|s| s.to_string()).collect(),
        };
        assert!(validate(&[t("a", &["x"], &[]), t("a", &[], &[])]).is_err());
        assert!(validate(&[t("a", &["x"], &["x"])]).is_err());
        assert!(validate(&[t("", &[], &[])]).is_err());
        assert!(validate(&[t("a", &[""], &[])]).is_err());
        assert_eq!(validate(&[t("a", &["x"], &["y"])]), Ok(()));
        let f: TaskFile = serde_json::from_str(r#"{"tasks": [{"name": "pick", "touch": ["body"]}]}"#)
            .unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(f.tasks[0].avoid, Vec::<String>::new());
        assert!(serde_json::from_str::<TaskFile>(r#"{"tasks": [{"name": "p", "tuch": []}]}"#).is_err());
    }
}
