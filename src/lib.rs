//! semgrasp: semantic object modeling and automatic grasp planning for multi-fingered hands.
//!
//! The library is layered; dependencies point one way:
//! [`semantics`] (object model, mesh I/O, physical properties, planes) is the foundation that
//! every later layer (grasp simulation, the object database, the renderer and the app) reads.
//! [`render`] is a leaf: it draws a plain draw list with wgpu and knows none of the others.
//! [`data`] finds the shared real-world test data for tests and benches.

pub mod app;
pub mod data;
pub mod grasp;
pub mod render;
pub mod semantics;
pub mod store;
