//! The modeling app and what it shares with the headless `render` command.
//!
//! [`scene`] turns the object model, annotations, planes, superquadrics and grasps into the
//! renderer's plain draw list; it imports neither egui nor winit, so the CLI uses it too.

pub mod scene;
