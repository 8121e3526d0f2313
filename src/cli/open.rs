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
    /// Overlays to start with, as `render --show` (default: primitives, contacts, approaches,
    /// grid, axes).
    #[arg(long)]
    pub show: Option<String>,
    /// Stand the object on this stable plane at the start (a table under it).
    #[arg(long)]
    pub stand: Option<usize>,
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
    let show = args
        .show
        .as_deref()
        .map(semgrasp_view::Show::parse)
        .transpose()
        .map_err(|e| anyhow::anyhow!("--show: {e}"))?;
    run(ShellOptions { object: args.object.clone(), store, show, stand: args.stand })
        .context("the modeling app")
}
