//! semgrasp: semantic object modeling and automatic grasp planning for multi-fingered hands.
//!
//! The library is layered; dependencies point one way:
//! [`semantics`] (object model, mesh I/O, physical properties, planes) is the foundation that
//! every later layer (grasp simulation, the object database, the renderer and the app) reads.
//! [`data`] finds the shared real-world test data for tests and benches.

pub mod data;
pub mod grasp;
pub mod semantics;
pub mod store;
