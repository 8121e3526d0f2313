//! Bench `scale`: big scans. On generated watertight meshes of 125k, 500k, 2M and 8M
//! triangles (a bumpy ellipsoid, 10 × 8 × 6 cm, written as binary PLY: every vertex is on the
//! convex hull, the hardest case for it), `inspect` (read, clean-up, every property) and the
//! planner's object preparation (collision clusters, superquadrics, resting poses), each in a
//! fresh child process that reports its seconds and peak memory (`VmHWM`); then the growth
//! exponent between sizes. Goals: exponent ≤ 1.2; 2M triangles ≤ 5 s and ≤ 600 MB for
//! `inspect`. Then the simulation cost per candidate (SAH, one thread, criterion) on the
//! 2M-triangle object against a 16k-triangle mesh of the same shape: goal ≤ 3×.
//!
//! `SEMGRASP_SCALE_MAX=N` stops the size ladder at N triangles (8M takes a minute and 3 GB).
#![allow(
    missing_docs,
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    reason = "tests and benches: unwrap, expect and panic are their assertions, and not every helper is used by every test"
)]

use criterion::{Criterion, criterion_group};
use semgrasp_core::grasp::hand::builtin;
use semgrasp_core::grasp::planner::{CancelToken, PlanHand, PlanObject, PlanOptions, Problem, plan};
use semgrasp_core::grasp::superquadric::DecomposeOptions;
use semgrasp_core::semantics::{LoadOptions, ObjectModel};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// The size ladder (triangles, approximately).
const SIZES: [usize; 4] = [125_000, 500_000, 2_000_000, 8_000_000];

/// Writes the bumpy ellipsoid with about `triangles` triangles as binary PLY: a UV sphere of
/// `n` rings and `2n` segments (4n² triangles), radius modulated by 2 % so that no two points
/// are placed alike.
fn ellipsoid(triangles: usize, path: &Path) -> usize {
    let n = ((triangles as f64 / 4.0).sqrt().round() as usize).max(4);
    let segs = 2 * n;
    let mut v: Vec<[f32; 3]> = Vec::with_capacity(segs * n + 2);
    for i in 1..n {
        let t = std::f64::consts::PI * i as f64 / n as f64;
        for j in 0..segs {
            let p = std::f64::consts::TAU * j as f64 / segs as f64;
            let r = 1.0 + 0.02 * (5.0 * t).sin() * (3.0 * p).cos();
            v.push([
                (0.05 * r * t.sin() * p.cos()) as f32,
                (0.04 * r * t.sin() * p.sin()) as f32,
                (0.03 * r * t.cos()) as f32,
            ]);
        }
    }
    let (top, bottom) = (v.len() as i32, v.len() as i32 + 1);
    v.push([0.0, 0.0, 0.03]);
    v.push([0.0, 0.0, -0.03]);
    let at = |i: usize, j: usize| (i * segs + j % segs) as i32;
    let mut f: Vec<[i32; 3]> = Vec::with_capacity(2 * segs * n);
    for i in 0..n - 2 {
        for j in 0..segs {
            f.push([at(i, j), at(i + 1, j), at(i + 1, j + 1)]);
            f.push([at(i, j), at(i + 1, j + 1), at(i, j + 1)]);
        }
    }
    for j in 0..segs {
        f.push([top, at(0, j), at(0, j + 1)]);
        f.push([bottom, at(n - 2, j + 1), at(n - 2, j)]);
    }
    let mut w = std::io::BufWriter::new(std::fs::File::create(path).unwrap());
    write!(
        w,
        "ply\nformat binary_little_endian 1.0\nelement vertex {}\nproperty float x\nproperty float y\nproperty float z\nelement face {}\nproperty list uchar int vertex_indices\nend_header\n",
        v.len(),
        f.len()
    )
    .unwrap();
    for p in &v {
        for x in p {
            w.write_all(&x.to_le_bytes()).unwrap();
        }
    }
    for t in &f {
        w.write_all(&[3]).unwrap();
        for x in t {
            w.write_all(&x.to_le_bytes()).unwrap();
        }
    }
    f.len()
}

/// This process's peak resident memory in MB (`VmHWM` of `/proc/self/status`).
fn peak_mb() -> f64 {
    let status = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    status
        .lines()
        .find_map(|l| l.strip_prefix("VmHWM:"))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse::<f64>().ok())
        .map_or(f64::NAN, |kb| kb / 1024.0)
}

fn load(path: &Path) -> ObjectModel {
    ObjectModel::load(path, &LoadOptions { decode_texture: false, ..Default::default() }).unwrap()
}

/// Child mode: `scale --child inspect|prepare FILE` prints `seconds peak_mb`.
fn child(what: &str, path: &Path) {
    let t = Instant::now();
    let model = load(path);
    if what == "prepare" {
        let t = Instant::now();
        let object = PlanObject::new("scale", &model, &DecomposeOptions::default()).unwrap();
        std::hint::black_box(&object);
        println!("{} {}", t.elapsed().as_secs_f64(), peak_mb());
    } else {
        std::hint::black_box(&model);
        println!("{} {}", t.elapsed().as_secs_f64(), peak_mb());
    }
}

/// Runs this bench binary as a child on `path` and reads back (seconds, peak MB).
fn measure(what: &str, path: &Path) -> (f64, f64) {
    let out = std::process::Command::new(std::env::current_exe().unwrap())
        .args(["--child", what])
        .arg(path)
        .output()
        .unwrap();
    assert!(out.status.success(), "{what} {}: {}", path.display(), String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8_lossy(&out.stdout);
    let mut it = text.split_whitespace().map(|x| x.parse::<f64>().unwrap());
    (it.next().unwrap(), it.next().unwrap())
}

fn dir() -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join("scale");
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn ladder() {
    let max: usize =
        std::env::var("SEMGRASP_SCALE_MAX").ok().and_then(|v| v.parse().ok()).unwrap_or(usize::MAX);
    let mut rows: Vec<(usize, f64, f64, f64, f64)> = Vec::new();
    for &size in SIZES.iter().filter(|&&s| s <= max) {
        let path = dir().join(format!("ellipsoid_{size}.ply"));
        let triangles = ellipsoid(size, &path);
        let (inspect_s, inspect_mb) = measure("inspect", &path);
        let (prepare_s, prepare_mb) = measure("prepare", &path);
        let grow = |now: f64, before: Option<f64>, t0: usize| {
            before.map_or(String::new(), |b| {
                format!(" (exponent {:.2})", (now / b).ln() / (triangles as f64 / t0 as f64).ln())
            })
        };
        let last = rows.last().copied();
        println!(
            "scale {triangles} triangles: inspect {inspect_s:.2} s{} peak {inspect_mb:.0} MB; planner preparation {prepare_s:.2} s{} (peak {prepare_mb:.0} MB with the model)",
            grow(inspect_s, last.map(|r| r.1), last.map_or(1, |r| r.0)),
            grow(prepare_s, last.map(|r| r.3), last.map_or(1, |r| r.0)),
        );
        if triangles > 1_500_000 && triangles < 3_000_000 {
            println!(
                "scale goal at 2M: inspect {inspect_s:.2} s of 5 s ({:.2}x), {inspect_mb:.0} MB of 600 MB ({:.2}x)",
                inspect_s / 5.0,
                inspect_mb / 600.0
            );
        }
        rows.push((triangles, inspect_s, inspect_mb, prepare_s, prepare_mb));
        let _ = std::fs::remove_file(&path);
    }
}

/// The simulation cost per candidate on the 2M-triangle object against the 16k-triangle one.
fn per_candidate(c: &mut Criterion) {
    let hands = vec![PlanHand::new(builtin::load("sah_right", &Default::default()).unwrap()).unwrap()];
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
    let mut g = c.benchmark_group("scale");
    g.sample_size(10);
    let batch = 20;
    let mut per = Vec::new();
    for size in [16_000, 2_000_000] {
        let path = dir().join(format!("ellipsoid_{size}.ply"));
        let triangles = ellipsoid(size, &path);
        let model = load(&path);
        let object = PlanObject::new("scale", &model, &DecomposeOptions::default()).unwrap();
        let options = PlanOptions { candidates: batch, seed: 3, ..Default::default() };
        let run = || {
            let problem =
                Problem { object: &object, hands: &hands, annotations: &[], options: options.clone() };
            pool.install(|| plan(&problem, &CancelToken::new(), |_| {}).unwrap())
        };
        g.bench_function(format!("plan_{batch}_candidates_{triangles}_triangles"), |b| b.iter(run));
        // The ratio from one longer run, as the planner's CPU per candidate (a batch's wall time
        // also holds the run's set-up).
        let long = PlanOptions { candidates: 200, ..options.clone() };
        let problem = Problem { object: &object, hands: &hands, annotations: &[], options: long };
        let r = pool.install(|| plan(&problem, &CancelToken::new(), |_| {}).unwrap());
        let contacts =
            r.grasps.iter().map(|g| g.contacts.len()).sum::<usize>() as f64 / r.grasps.len().max(1) as f64;
        per.push((triangles, r.stats.per_candidate_ms, contacts));
        let _ = std::fs::remove_file(&path);
    }
    g.finish();
    let ((small, a, ca), (big, b, cb)) = (per[0], per[1]);
    println!(
        "scale simulation per candidate (CPU, 200 candidates): {a:.2} ms at {small} triangles ({ca:.0} contacts per kept grasp), \
         {b:.2} ms at {big} ({cb:.0}): ratio {:.1}x (goal ≤ 3x)",
        b / a
    );
}

criterion_group!(benches, per_candidate);

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if let Some(i) = args.iter().position(|a| a == "--child") {
        child(&args[i + 1], Path::new(&args[i + 2]));
        return;
    }
    ladder();
    benches();
    criterion::Criterion::default().configure_from_args().final_summary();
}
