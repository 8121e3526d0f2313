//! `semgrasp open FILE` (and `semgrasp` with no arguments on a display): the modeling app.
//!
//! In: a mesh file, or `--db DB --name NAME`. Out: the window until it is closed.

use anyhow::{Context, bail};
use clap::Args;
use semgrasp_app::shell::{ShellOptions, has_display, run};
use std::path::PathBuf;

/// `semgrasp open` arguments.
#[derive(Debug, Args)]
pub struct OpenArgs {
    /// The scan to open (default: the embedded mug).
    pub object: Option<PathBuf>,
    /// Open an object from this database instead (annotations are saved into it as they change).
    #[arg(long, requires = "name")]
    pub db: Option<PathBuf>,
    /// The object's name in `--db`.
    #[arg(long)]
    pub name: Option<String>,
}

pub fn run_open(args: &OpenArgs) -> anyhow::Result<()> {
    if !has_display() {
        bail!(
            "no display (DISPLAY and WAYLAND_DISPLAY are unset); `semgrasp inspect`, `plan` and `render` work headless"
        );
    }
    if let Some(p) = &args.object
        && !p.exists()
    {
        bail!("{}: no such file", p.display());
    }
    let store = match (&args.db, &args.name) {
        (Some(db), Some(name)) => Some((db.clone(), name.clone())),
        _ => None,
    };
    run(ShellOptions { object: args.object.clone(), store }).context("the modeling app")
}
