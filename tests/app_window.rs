//! The app in a real window under Xvfb: started with no arguments on the default object, it
//! draws its first grasps; a screenshot of the X screen (xwd) then shows the textured mug, the
//! hand at a grasp and the grasps' approach arrows, not a blank or error window. Then a planned
//! YCB mug opened from a database, standing on its most probable plane with the stable planes
//! shown: the viewport's screenshot is a golden (tolerance policy: `docs/rendering.md`).
//! The test command installs `xvfb` and `x11-apps`; under `CI` their absence fails the test.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    missing_docs,
    reason = "tests and benches: unwrap, expect and panic are their assertions, and not every helper is used by every test"
)]

#[path = "common/snapshot.rs"]
mod snapshot;

use semgrasp_render::srgb_to_linear;
use std::io::{BufRead, BufReader};
use std::process::{Command, Stdio};
use std::time::Duration;

fn have(tool: &str) -> bool {
    Command::new("sh").args(["-c", &format!("command -v {tool}")]).output().is_ok_and(|o| o.status.success())
}

/// An XWD (X window dump, ZPixmap, 32 bits per pixel) as RGB rows.
fn parse_xwd(d: &[u8]) -> (u32, u32, Vec<[u8; 3]>) {
    let field = |i: usize| u32::from_be_bytes([d[4 * i], d[4 * i + 1], d[4 * i + 2], d[4 * i + 3]]);
    let (header, format, width, height) = (field(0) as usize, field(2), field(4), field(5));
    let (byte_order, bits, bytes_per_line, ncolors) =
        (field(7), field(11), field(12) as usize, field(19) as usize);
    assert_eq!((format, bits), (2, 32), "a 32-bit ZPixmap dump");
    let (rmask, gmask, bmask) = (field(14), field(15), field(16));
    let shift = |m: u32| m.trailing_zeros();
    let data = &d[header + 12 * ncolors..];
    let mut px = Vec::with_capacity((width * height) as usize);
    for y in 0..height as usize {
        for x in 0..width as usize {
            let o = y * bytes_per_line + 4 * x;
            let b = [data[o], data[o + 1], data[o + 2], data[o + 3]];
            let v = if byte_order == 0 { u32::from_le_bytes(b) } else { u32::from_be_bytes(b) };
            px.push([
                ((v & rmask) >> shift(rmask)) as u8,
                ((v & gmask) >> shift(gmask)) as u8,
                ((v & bmask) >> shift(bmask)) as u8,
            ]);
        }
    }
    (width, height, px)
}

/// Whether `p` is `s·c` (lit colour `c`, linear light) for a shade s in [0.3, 1], within 10 levels.
fn lit(p: [u8; 3], c: [u8; 3]) -> bool {
    let to = |v: u8| srgb_to_linear(f32::from(v) / 255.0);
    (0..=70).any(|i| {
        let s = 0.3 + 0.01 * i as f32;
        (0..3).all(|k| {
            let e = semgrasp_render::linear_to_srgb(to(c[k]) * s) * 255.0;
            (e - f32::from(p[k])).abs() <= 10.0
        })
    })
}

/// An X server of its own for the test, stopped (and its lock and socket removed) on drop.
struct Xvfb {
    child: std::process::Child,
    number: u32,
    display: String,
}

impl Xvfb {
    /// None (after saying why) where Xvfb or xwd is missing and not under CI.
    fn start() -> Option<Xvfb> {
        if !have("Xvfb") || !have("xwd") {
            assert!(
                std::env::var_os("CI").is_none(),
                "Xvfb and xwd are needed under CI (packages xvfb, x11-apps)"
            );
            eprintln!("skipping: Xvfb or xwd missing");
            return None;
        }
        // Xvfb picks a display no other server holds and says which on `-displayfd` once it
        // accepts connections: two servers started side by side (this binary's tests) raced
        // for the socket folder when the tests chose the numbers, and one came up without its
        // socket file, so waiting for that file timed out.
        let mut child = Command::new("Xvfb")
            .args(["-displayfd", "1", "-screen", "0", "1400x900x24", "-nolisten", "tcp"])
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        let stdout = child.stdout.take().unwrap();
        let (tx, rx) = std::sync::mpsc::channel();
        std::thread::spawn(move || {
            let mut line = String::new();
            let _ = BufReader::new(stdout).read_line(&mut line);
            let _ = tx.send(line);
        });
        let said = rx.recv_timeout(Duration::from_secs(60));
        let Some(number) = said.ok().and_then(|l| l.trim().parse::<u32>().ok()) else {
            let _ = child.kill();
            let _ = child.wait();
            panic!("Xvfb did not say its display within 60 s");
        };
        let display = format!(":{number}");
        Some(Xvfb { child, number, display })
    }

    /// The screen as (width, height, RGB pixels).
    fn shot(&self) -> (u32, u32, Vec<[u8; 3]>) {
        let shot =
            Command::new("xwd").args(["-root", "-silent", "-display", &self.display]).output().unwrap();
        assert!(shot.status.success());
        parse_xwd(&shot.stdout)
    }

    /// The app on this display with `args` (in folder `cwd`), and its stdout's lines.
    fn app(
        &self,
        args: &[&str],
        cwd: &std::path::Path,
    ) -> (std::process::Child, std::sync::mpsc::Receiver<String>) {
        let mut app = Command::new(env!("CARGO_BIN_EXE_semgrasp"))
            .args(args)
            .current_dir(cwd)
            .env("DISPLAY", &self.display)
            .env_remove("WAYLAND_DISPLAY")
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        let stdout = app.stdout.take().unwrap();
        let (tx, rx) = std::sync::mpsc::channel();
        std::thread::spawn(move || {
            for line in BufReader::new(stdout).lines().map_while(Result::ok) {
                let _ = tx.send(line);
            }
        });
        (app, rx)
    }
}

impl Drop for Xvfb {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
        // Killed, it cannot remove its lock and socket: do it for it.
        let _ = std::fs::remove_file(format!("/tmp/.X{}-lock", self.number));
        let _ = std::fs::remove_file(format!("/tmp/.X11-unix/X{}", self.number));
    }
}

#[test]
fn the_app_window_shows_the_default_mug_and_its_first_grasps() {
    let Some(x) = Xvfb::start() else { return };
    let (mut app, rx) = x.app(&[], std::path::Path::new(env!("CARGO_MANIFEST_DIR")));
    let first = rx.recv_timeout(Duration::from_secs(120));
    // The default mug's label: its blue band and red dots, lit.
    let model = semgrasp_core::semantics::default_object::default_model(&Default::default()).unwrap();
    let tex = &model.texture.as_ref().unwrap().image;
    let mut counts = std::collections::HashMap::<[u8; 3], usize>::new();
    for p in tex.pixels() {
        *counts.entry([p[0], p[1], p[2]]).or_default() += 1;
    }
    let mut palette: Vec<([u8; 3], usize)> = counts.into_iter().collect();
    palette.sort_by_key(|p| (std::cmp::Reverse(p.1), p.0));
    let saturated: Vec<[u8; 3]> = palette
        .iter()
        .map(|p| p.0)
        .filter(|c| c.iter().max().unwrap() - c.iter().min().unwrap() > 80)
        .take(2)
        .collect();
    assert!(!saturated.is_empty());
    // A few more frames, then screenshots. The hand drawn is the best grasp so far, which
    // changes while the planner runs; one of them may hide the label, so up to six shots
    // 0.7 s apart are taken and the first that shows label, hand and approach lines counts.
    let arrow_colours: Vec<[u8; 3]> =
        (25..=50).map(|k| semgrasp_view::palette::quality_srgb(f64::from(k) / 50.0)).collect();
    let mut seen = Vec::new();
    for _ in 0..6 {
        std::thread::sleep(Duration::from_millis(700));
        let (w, h, px) = x.shot();
        assert_eq!((w, h), (1400, 900));
        let mut colours: Vec<[u8; 3]> = px.clone();
        colours.sort_unstable();
        colours.dedup();
        let label = px.iter().filter(|p| saturated.iter().any(|c| lit(**p, *c))).count();
        let hand = px.iter().filter(|p| lit(**p, [165, 170, 180]) || lit(**p, [120, 150, 220])).count();
        // Approach arrows: the quality scale's green half (the best grasps' arrows).
        let approach = px
            .iter()
            .filter(|p| arrow_colours.iter().any(|c| (0..3).all(|k| p[k].abs_diff(c[k]) <= 12)))
            .count();
        seen.push((colours.len(), label, hand, approach));
        if colours.len() > 500 && label > 3000 && hand > 3000 && approach > 30 {
            break;
        }
    }
    let _ = app.kill();
    let _ = app.wait();
    drop(x);
    let first = first.expect("the app printed nothing within 120 s");
    assert!(first.starts_with("first grasps drawn"), "{first}");
    let &(colours, label, hand, approach) = seen.last().unwrap();
    let shots = format!("(colours, label, hand, approach) per shot: {seen:?}");
    assert!(colours > 500, "only {colours} colours: a blank window; {shots}");
    assert!(label > 3000, "{label} pixels of the mug's label colours {saturated:?}; {shots}");
    assert!(hand > 3000, "{hand} pixels of the hand; {shots}");
    assert!(approach > 30, "{approach} pixels of approach arrows; {shots}");
}

#[test]
fn the_real_window_on_a_planned_mug_standing_on_its_plane_matches_its_golden() {
    let Some(x) = Xvfb::start() else { return };
    // The run comes from a database, so the screen does not depend on the planner's timing.
    let dir = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("app-window-golden");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let db = dir.join("mug.db");
    let dbs = db.to_str().unwrap();
    let mesh = semgrasp_testdata::require("objects/ycb_025_mug/textured.obj");
    let semgrasp = |args: &[&str]| {
        let out = Command::new(env!("CARGO_BIN_EXE_semgrasp")).args(args).output().unwrap();
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    };
    semgrasp(&["db", "add", mesh.to_str().unwrap(), "--db", dbs, "--name", "mug"]);
    semgrasp(&[
        "plan",
        "--db",
        dbs,
        "--object",
        "mug",
        "--candidates",
        "300",
        "--stable-planes",
        "--seed",
        "3",
    ]);
    let show = "stable-planes,primitives,contacts,approaches,grid";
    // Opened by a relative path: the top bar shows "mug.db" on any machine.
    let (mut app, rx) =
        x.app(&["open", "--db", "mug.db", "--name", "mug", "--show", show, "--stand", "2"], &dir);
    let first = rx.recv_timeout(Duration::from_secs(120));
    // The first frame is drawn; a few more settle egui's layout.
    std::thread::sleep(Duration::from_millis(1500));
    let (w, _, px) = x.shot();
    let _ = app.kill();
    let _ = app.wait();
    drop(x);
    let first = first.expect("the app printed nothing within 120 s");
    let rect: Vec<u32> = first
        .rsplit_once("viewport ")
        .map(|(_, r)| r.split(' ').map(|v| v.parse().unwrap()).collect())
        .unwrap_or_else(|| panic!("no viewport rect in {first:?}"));
    let [x0, y0, vw, vh] = rect[..] else { panic!("{first}") };
    assert!(vw > 400 && vh > 300, "{first}");
    let img = image::RgbaImage::from_fn(vw, vh, |i, j| {
        let p = px[((y0 + j) * w + x0 + i) as usize];
        image::Rgba([p[0], p[1], p[2], 255])
    });
    snapshot::assert_snapshot("app_window_mug_stand", &img);
    let _ = std::fs::remove_dir_all(&dir);
}
