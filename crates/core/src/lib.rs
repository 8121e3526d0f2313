//! semgrasp-core: semantic object modeling and grasp planning for multi-fingered hands, with no
//! GPU, GUI or command-line dependency (a robot's query or a batch job links this crate alone).
//!
//! The library is layered; dependencies point one way:
//! [`semantics`] (object model, mesh I/O, physical properties, planes) is the foundation;
//! [`grasp`] (hands, simulation, analysis, superquadrics, the planner and the robot's grasp
//! query) reads it. The database (`semgrasp-store`), the draw lists (`semgrasp-view`), the
//! renderer (`semgrasp-render`, a leaf), the app (`semgrasp-app`) and the `semgrasp` binary are
//! crates of their own on top.

pub mod fnv;
pub mod grasp;
pub mod semantics;
