//! The `inspect` CLI: the documented JSON fields, the default object, and real data.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::needless_range_loop,
    clippy::panic,
    missing_docs,
    reason = "tests and benches: unwrap, expect and panic are their assertions, and not every helper is used by every test"
)]

use serde_json::Value;

#[path = "common/cli.rs"]
mod cli;
use cli::run;

const FIELDS: [&str; 25] = [
    "file",
    "units",
    "input_vertices",
    "input_triangles",
    "vertices",
    "triangles",
    "watertight",
    "volume",
    "hull_volume",
    "mass",
    "mass_source",
    "mass_properties",
    "material",
    "mass_body",
    "center_of_mass",
    "inertia",
    "torque_radius",
    "obb",
    "middle_planes",
    "stable_planes",
    "seconds",
    "texture_seconds",
    "mass_volume",
    "unit_source",
    "warnings",
];

#[test]
fn no_arguments_inspects_the_default_mug() {
    let (code, out, err) = run(&[]);
    assert_eq!(code, 0, "{err}");
    assert!(out.starts_with("builtin:mug"), "{out}");
    assert!(out.contains("watertight   yes"));
}

#[test]
fn json_report_has_the_documented_fields() {
    let (code, out, err) = run(&["inspect", "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: Value = serde_json::from_str(&out).unwrap();
    for f in FIELDS {
        assert!(v.get(f).is_some(), "missing {f}");
    }
    assert_eq!(v["units"], "m");
    assert_eq!(v["mass_source"], "density");
    assert_eq!(v["inertia"].as_array().unwrap().len(), 3);
    let obb = &v["obb"];
    let axes = obb["axes"].as_array().unwrap();
    assert_eq!(axes.len(), 3);
    let h: Vec<f64> = obb["half_extents"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
    assert!(h[0] >= h[1] && h[1] >= h[2]);
    let mp = v["middle_planes"].as_array().unwrap();
    assert_eq!(mp.len(), 3);
    for (plane, axis) in mp.iter().zip(axes) {
        assert_eq!(&plane["normal"], axis);
        assert_eq!(&plane["point"], &obb["center"]);
    }
    for s in v["stable_planes"].as_array().unwrap() {
        for f in ["kind", "normal", "point", "probability", "margin"] {
            assert!(s.get(f).is_some(), "stable plane lacks {f}");
        }
        if s["kind"] == "rolling" {
            assert!(s.get("axis").is_some() && s.get("members").is_some());
        }
    }
    assert!(v["texture_seconds"].is_number());
}

#[test]
fn json_on_an_open_scan_and_a_given_mass() {
    let obj = semgrasp_testdata::require("objects/ycb_005_tomato_soup_can/textured.obj");
    let (code, out, err) =
        run(&["inspect", obj.to_str().unwrap(), "--mass", "0.349", "--no-texture", "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["watertight"], false);
    assert!(v["volume"].is_null());
    assert_eq!(v["mass"], 0.349);
    assert_eq!(v["mass_source"], "given");
    assert!(v["texture_seconds"].is_null());
    assert_eq!(v["input_triangles"], 16384);
    let roll = v["stable_planes"].as_array().unwrap().iter().find(|s| s["kind"] == "rolling").unwrap();
    assert!(roll["axis"][2].as_f64().unwrap().abs() > 0.99);
    // Floats survive a round trip exactly (serde_json float_roundtrip).
    let again: Value = serde_json::from_str(&serde_json::to_string(&v).unwrap()).unwrap();
    assert_eq!(again, v);
}
