//! Broken hand descriptions: clear errors naming the file and the element, never a panic.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    missing_docs,
    reason = "tests and benches: unwrap, expect and panic are their assertions, and not every helper is used by every test"
)]

use semgrasp_core::grasp::hand::urdf::UrdfOptions;
use semgrasp_core::grasp::hand::{builtin, sidecar, urdf};
use std::path::{Path, PathBuf};

fn dir() -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join("hand_bad_input");
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn write(name: &str, text: &str) -> PathBuf {
    let p = dir().join(name);
    std::fs::write(&p, text).unwrap();
    p
}

fn fails_urdf(name: &str, text: &str, want: &[&str]) {
    let p = write(name, text);
    let e = urdf::load(&p, &UrdfOptions::default()).expect_err("must fail").to_string();
    assert!(e.contains(&p.display().to_string()), "{e}");
    for w in want {
        assert!(e.contains(w), "{name}: {e:?} lacks {w:?}");
    }
}

const LINKS: &str = r#"<link name="base"/><link name="a"/><link name="b"/>"#;

fn robot(body: &str) -> String {
    format!(r#"<?xml version="1.0"?><robot name="t">{body}</robot>"#)
}

fn rev(name: &str, parent: &str, child: &str, extra: &str) -> String {
    format!(
        r#"<joint name="{name}" type="revolute"><parent link="{parent}"/><child link="{child}"/><axis xyz="0 0 1"/><limit lower="0" upper="1" effort="1" velocity="1"/>{extra}</joint>"#
    )
}

#[test]
fn urdf_errors_name_the_file_and_element() {
    fails_urdf("notxml.urdf", "<robot><link name=\"a\">", &["not well-formed XML", "line"]);
    fails_urdf(
        "missing_link.urdf",
        &robot(&format!("{LINKS}{}", rev("j1", "base", "nope", ""))),
        &["joint \"j1\"", "child link \"nope\" does not exist"],
    );
    fails_urdf(
        "loop.urdf",
        &robot(&format!(
            "{LINKS}{}{}{}",
            rev("j1", "base", "a", ""),
            rev("j2", "a", "b", ""),
            rev("j3", "b", "a", "")
        )),
        &["link \"a\" already has parent joint"],
    );
    fails_urdf(
        "cycle.urdf",
        &robot(&format!(
            r#"<link name="a"/><link name="b"/>{}{}"#,
            rev("j1", "a", "b", ""),
            rev("j2", "b", "a", "")
        )),
        &["loop"],
    );
    fails_urdf(
        "two_roots.urdf",
        &robot(&format!("{LINKS}{}", rev("j1", "base", "a", ""))),
        &["not one tree", "base", "b"],
    );
    fails_urdf(
        "mimic.urdf",
        &robot(&format!(
            "{LINKS}{}{}",
            rev("j1", "base", "a", ""),
            rev("j2", "a", "b", r#"<mimic joint="ghost"/>"#)
        )),
        &["joint \"j2\"", "unknown joint \"ghost\""],
    );
    fails_urdf(
        "mesh.urdf",
        &robot(&format!(
            r#"<link name="base"><collision><geometry><mesh filename="nowhere.stl"/></geometry></collision></link><link name="a"/>{}"#,
            rev("j1", "base", "a", "")
        )),
        &["link \"base\"", "nowhere.stl", "does not exist"],
    );
    write("flat.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
    fails_urdf(
        "flat_hull.urdf",
        &robot(&format!(
            r#"<link name="base"><collision><geometry><mesh filename="flat.obj"/></geometry></collision></link><link name="a"/>{}"#,
            rev("j1", "base", "a", "")
        )),
        &["link \"base\"", "flat.obj", "degenerate"],
    );
    fails_urdf(
        "axis.urdf",
        &robot(&format!(
            r#"{LINKS}<joint name="j1" type="revolute"><parent link="base"/><child link="a"/><axis xyz="0 0 0"/><limit lower="0" upper="1" effort="1" velocity="1"/></joint>{}"#,
            rev("j2", "a", "b", "")
        )),
        &["joint \"j1\"", "axis has zero length"],
    );
    // Issue 23, row 6: a NaN in an origin used to load (`hand show` printed null poses).
    fails_urdf(
        "nan_origin.urdf",
        &robot(&format!(
            "{LINKS}{}{}",
            rev("j1", "base", "a", r#"<origin xyz="nan 0 0.02" rpy="0 0 0"/>"#),
            rev("j2", "a", "b", "")
        )),
        &["joint \"j1\"", "origin", "not finite"],
    );
    fails_urdf(
        "inf_visual.urdf",
        &robot(&format!(
            r#"<link name="base"><visual><origin xyz="0 0 0" rpy="0 inf 0"/><geometry><box size="0.01 0.01 0.01"/></geometry></visual></link><link name="a"/><link name="b"/>{}{}"#,
            rev("j1", "base", "a", ""),
            rev("j2", "a", "b", "")
        )),
        &["link \"base\" visual", "not finite"],
    );
    fails_urdf("missing.urdf", "", &["not"]);
    let e = urdf::load(&dir().join("no_such.urdf"), &UrdfOptions::default()).unwrap_err().to_string();
    assert!(e.contains("no_such.urdf") && e.contains("cannot read"), "{e}");
}

#[test]
fn sidecar_errors_name_the_sidecar_and_element() {
    let u = write(
        "ok.urdf",
        &robot(&format!("{LINKS}{}{}", rev("j1", "base", "a", ""), rev("j2", "a", "b", ""))),
    );
    let sc = |name: &str, body: &str| -> String {
        let p = write(name, body);
        let e = sidecar::load(&p, &UrdfOptions::default()).expect_err("must fail").to_string();
        assert!(e.contains(name), "{e}");
        e
    };
    let base = |extra: &str| {
        format!(
            r#"{{"name": "t", "side": "right", "urdf": "{}", {extra} "fingers": [{{"name": "f", "links": ["a", "b"]}}], "palm": {{"link": "base", "approach": [0, 0, 1]}}, "closing": {{"j1": 1.0}}, "stiffness": {{"default": 1.0}}, "preshapes": {{"open": {{}}}}}}"#,
            u.display()
        )
    };
    // A valid one loads.
    let good = write("good.json", &base(""));
    let h = sidecar::load(&good, &UrdfOptions::default()).unwrap();
    assert_eq!(h.dofs.len(), 2);
    let e = sc("disagree.json", &base(r#""dofs": ["j1"],"#));
    assert!(e.contains("joint \"j2\"") && e.contains("sidecar disagrees"), "{e}");
    let e = sc("coupling.json", &base(r#""couplings": [{"joint": "j2", "follows": "ghost"}],"#));
    assert!(e.contains("j2") && e.contains("unknown joint \"ghost\""), "{e}");
    let e = sc("fixed_dof.json", &base(r#""dofs": ["nope"],"#));
    assert!(e.contains("sidecar DOF \"nope\"") && e.contains("no such joint"), "{e}");
    let e = sc("badlink.json", &base("").replace(r#"["a", "b"]"#, r#"["a", "zz"]"#));
    assert!(e.contains("finger \"f\"") && e.contains("link \"zz\""), "{e}");
    let e = sc("palm_moves.json", &base("").replace(r#""link": "base""#, r#""link": "b""#));
    assert!(e.contains("palm") && e.contains("moves with joint"), "{e}");
    let e = sc("preshape.json", &base("").replace(r#""open": {}"#, r#""open": {"j1": 5.0}"#));
    assert!(e.contains("preshape \"open\"") && e.contains("outside its limits"), "{e}");
    let e = sc("notjson.json", "{ \"name\": ");
    assert!(e.contains("not a valid sidecar") && e.contains("line"), "{e}");
    // Issue 23, row 17: a description path may not leave for the rest of the file system
    // through the old `data:` prefix or a `search:` path with `..`.
    let escape = |spec: &str| base("").replace(&u.display().to_string(), spec);
    let e = sc("data_escape.json", &escape("data:../../../../etc/hostname"));
    assert!(e.contains("`data:` paths are gone"), "{e}");
    let e = sc("search_escape.json", &escape("search:../../../../etc/hostname"));
    assert!(e.contains("stay inside its folder"), "{e}");
    let e = builtin::load("no_such_hand", &UrdfOptions::default()).unwrap_err().to_string();
    assert!(e.contains("no built-in hand") && e.contains("sah_right"), "{e}");
}
