//! Embeds the project's own assets (`assets/` at the workspace root: the SAH, the built-in
//! hands' sidecars) in the library, so a copied binary needs no checkout: writes
//! `$OUT_DIR/assets.rs`, a slice of `(relative path, include_bytes!(…))`, sorted by path.
//! With the `lmi` feature it also links the system OpenBLAS, which clarabel's PSD cone calls
//! for BLAS and LAPACK: where pkg-config knows it (`openblas.pc`: a conda or Homebrew prefix on
//! `PKG_CONFIG_PATH`, Debian's alternatives folder), from there, else by its bare name.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

fn walk(dir: &Path, out: &mut Vec<PathBuf>) -> std::io::Result<()> {
    for entry in std::fs::read_dir(dir)? {
        let path = entry?.path();
        if path.is_dir() {
            walk(&path, out)?;
        } else {
            out.push(path);
        }
    }
    Ok(())
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    #[cfg(feature = "lmi")]
    if pkg_config::Config::new().probe("openblas").is_err() {
        println!("cargo:rustc-link-lib=dylib=openblas");
    }
    let manifest = PathBuf::from(std::env::var("CARGO_MANIFEST_DIR")?);
    let assets = manifest.join("../../assets").canonicalize()?;
    println!("cargo:rerun-if-changed={}", assets.display());
    let mut files = Vec::new();
    walk(&assets, &mut files)?;
    files.sort();
    let mut code = String::from("&[\n");
    for f in &files {
        println!("cargo:rerun-if-changed={}", f.display());
        let rel = f.strip_prefix(&assets)?.to_str().ok_or("asset path is not UTF-8")?.replace('\\', "/");
        writeln!(
            code,
            "    ({rel:?}, include_bytes!({:?}) as &[u8]),",
            f.to_str().ok_or("asset path is not UTF-8")?
        )?;
    }
    code.push_str("]\n");
    std::fs::write(PathBuf::from(std::env::var("OUT_DIR")?).join("assets.rs"), code)?;
    Ok(())
}
