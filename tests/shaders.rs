//! Every WGSL file in `shaders/` parses and validates with naga (the compiler wgpu uses), and
//! the renderer embeds exactly those files.
#![allow(
    clippy::unwrap_used,
    clippy::panic,
    reason = "tests and benches: unwrap, expect and panic are their assertions, and not every helper is used by every test"
)]

#[test]
fn every_wgsl_file_parses_and_validates() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("shaders");
    let mut names = Vec::new();
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "wgsl") {
            let source = std::fs::read_to_string(&path).unwrap();
            let module = naga::front::wgsl::parse_str(&source)
                .unwrap_or_else(|e| panic!("{}: {}", path.display(), e.emit_to_string(&source)));
            naga::valid::Validator::new(
                naga::valid::ValidationFlags::all(),
                naga::valid::Capabilities::all(),
            )
            .validate(&module)
            .unwrap_or_else(|e| panic!("{}: {e:?}", path.display()));
            let name = path.file_name().unwrap().to_string_lossy().to_string();
            let embedded = semgrasp_render::SHADERS.iter().find(|(n, _)| *n == name);
            assert_eq!(embedded.map(|e| e.1), Some(source.as_str()), "{name} is not the embedded shader");
            names.push(name);
        }
    }
    assert_eq!(names.len(), semgrasp_render::SHADERS.len());
}

#[test]
fn a_broken_shader_is_refused() {
    let bad = "@fragment fn main() -> @location(0) vec4<f32> { return vec3<f32>(1.0); }";
    let module = naga::front::wgsl::parse_str(bad);
    let refused = match module {
        Err(_) => true,
        Ok(m) => {
            naga::valid::Validator::new(naga::valid::ValidationFlags::all(), naga::valid::Capabilities::all())
                .validate(&m)
                .is_err()
        }
    };
    assert!(refused);
}
