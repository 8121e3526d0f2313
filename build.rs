//! Links the system BLAS/LAPACK (OpenBLAS) for clarabel's PSD cone when the `lmi` feature is on.
fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    if std::env::var_os("CARGO_FEATURE_LMI").is_some() {
        println!("cargo:rustc-link-lib=dylib=openblas");
    }
}
