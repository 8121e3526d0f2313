//! `semgrasp render`: an offscreen picture of an object with its annotations, planes,
//! superquadrics and a planned grasp, written as PNG.
//!
//! In: the object, optional annotation and plan files (`plan --json` output), a view, a size
//! and the overlays. Out: the PNG, and one line on stdout with the adapter and the time.

use anyhow::{Context, bail};
use clap::Args;
use nalgebra::{Isometry3, Matrix3, Rotation3, Translation3, UnitQuaternion, Vector3};
use semgrasp_core::grasp::hand::builtin;
use semgrasp_core::grasp::superquadric::{DecomposeOptions, decompose_mesh};
use semgrasp_core::semantics::{LoadOptions, annotation};
use semgrasp_render::{RenderContext, Renderer, Target, View};
use semgrasp_view::{
    Assets, GraspView, HandMeshes, ObjectView, Show, compose, frame, object_mesh, object_texture,
};
use serde::Deserialize;
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Instant;

/// `semgrasp render` arguments.
#[derive(Debug, Args)]
pub struct RenderArgs {
    /// The object file (default: the embedded mug).
    pub object: Option<PathBuf>,
    /// The PNG to write.
    #[arg(long)]
    pub out: PathBuf,
    /// Annotation file (semantic primitives).
    #[arg(long)]
    pub annotations: Option<PathBuf>,
    /// A plan written by `semgrasp plan --json`.
    #[arg(long)]
    pub plan: Option<PathBuf>,
    /// Which grasp of the plan to show (0: the best).
    #[arg(long, default_value_t = 0)]
    pub grasp: usize,
    /// iso, front, side or top.
    #[arg(long, default_value = "iso")]
    pub view: String,
    /// Image size, WxH.
    #[arg(long, default_value = "1280x720")]
    pub size: String,
    /// Overlays: stable-planes,middle-planes,primitives,superquadrics,contacts,cones,approaches,grid,axes
    /// (approaches: an arrow per grasp of the plan's best 20, ending at its contacts, coloured by ε).
    #[arg(long, default_value = "primitives,contacts,grid,axes")]
    pub show: String,
}

#[derive(Debug, Deserialize)]
struct PlanFile {
    /// The object the plan was made on (its file, or the default object's name).
    #[serde(default)]
    source: Option<String>,
    #[serde(default)]
    friction: Vec<f64>,
    grasps: Vec<PlanGrasp>,
}

#[derive(Debug, Deserialize)]
struct PlanGrasp {
    hand: String,
    palm_pose: [[f64; 4]; 4],
    dofs: Vec<f64>,
    #[serde(default)]
    contacts: Vec<PlanContact>,
    #[serde(default)]
    approach: Option<[f64; 3]>,
    #[serde(default)]
    epsilon: f64,
}

#[derive(Debug, Deserialize)]
struct PlanContact {
    point: [f64; 3],
    normal: [f64; 3],
}

/// The approach arrows of a plan's best grasps (its list is ranked).
fn arrows(grasps: &[PlanGrasp]) -> Vec<semgrasp_view::Arrow> {
    let top = &grasps[..grasps.len().min(20)];
    let best = top.iter().map(|g| g.epsilon).fold(0.0, f64::max);
    top.iter()
        .filter_map(|g| {
            let contacts: Vec<Vector3<f64>> = g.contacts.iter().map(|c| Vector3::from(c.point)).collect();
            let palm = Vector3::new(g.palm_pose[0][3], g.palm_pose[1][3], g.palm_pose[2][3]);
            semgrasp_view::Arrow::of(&contacts, palm, Vector3::from(g.approach?), g.epsilon, best)
        })
        .collect()
}

/// `WxH` to a size.
fn parse_size(s: &str) -> anyhow::Result<(u32, u32)> {
    let parsed =
        s.split_once(['x', 'X']).and_then(|(w, h)| Some((w.parse::<u32>().ok()?, h.parse::<u32>().ok()?)));
    match parsed {
        Some((w, h)) if (1..=8192).contains(&w) && (1..=8192).contains(&h) => Ok((w, h)),
        _ => bail!("--size {s}: expected WxH with each side 1..=8192, e.g. 1280x720"),
    }
}

/// A row-major 4×4 rigid transform to an isometry, refusing anything that is not one.
fn isometry(m: &[[f64; 4]; 4]) -> anyhow::Result<Isometry3<f64>> {
    let r = Matrix3::from_fn(|i, j| m[i][j]);
    if m.iter().flatten().any(|v| !v.is_finite()) {
        bail!("palm_pose has a non-finite entry");
    }
    let ortho = (r.transpose() * r - Matrix3::identity()).abs().max();
    if ortho > 1e-6 || r.determinant() < 0.0 || m[3] != [0.0, 0.0, 0.0, 1.0] {
        bail!("palm_pose is not a rigid transform (rotation off by {ortho:.1e})");
    }
    let rot = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(r));
    Ok(Isometry3::from_parts(Translation3::new(m[0][3], m[1][3], m[2][3]), rot))
}

/// The same object: equal names, or paths to the same file.
fn same_object(a: &str, b: &str) -> bool {
    a == b
        || matches!(
            (std::fs::canonicalize(a), std::fs::canonicalize(b)),
            (Ok(x), Ok(y)) if x == y
        )
}

/// Without a usable `XDG_RUNTIME_DIR` (a headless machine, a container), mesa's Vulkan
/// device-select layer tries to reach a Wayland display while wgpu creates its instance, and
/// libwayland prints "error: XDG_RUNTIME_DIR is invalid or not set" twice on a render that
/// then succeeds. The layer only orders GPUs for windowed programs; the renderer ranks
/// adapters itself. So the command runs itself again with the layer off (`NODEVICE_SELECT`),
/// as an environment variable cannot be set safely in a running program, and exits as that
/// run does.
fn rerun_without_device_select() -> anyhow::Result<()> {
    let runtime_ok =
        std::env::var_os("XDG_RUNTIME_DIR").map(PathBuf::from).is_some_and(|d| d.is_absolute() && d.is_dir());
    if runtime_ok || std::env::var_os("NODEVICE_SELECT").is_some() {
        return Ok(());
    }
    let exe = std::env::current_exe().context("finding the semgrasp executable to run it headless")?;
    let status = std::process::Command::new(exe)
        .args(std::env::args_os().skip(1))
        .env("NODEVICE_SELECT", "1")
        .status()
        .context("running the render without mesa's device-select layer")?;
    std::process::exit(status.code().unwrap_or(1));
}

pub fn run(args: &RenderArgs) -> anyhow::Result<()> {
    rerun_without_device_select()?;
    let (width, height) = parse_size(&args.size)?;
    let Some(preset) = View::parse(&args.view) else {
        bail!("--view {}: expected iso, front, side or top", args.view);
    };
    let show = Show::parse(&args.show).map_err(|e| anyhow::anyhow!("--show: {e}"))?;
    let (mut model, name) = super::load_object(args.object.as_deref(), &LoadOptions::default())?;
    let annotations = match &args.annotations {
        Some(p) => {
            let f = annotation::load(p)?;
            // The teacher's stable planes are drawn (and indexed) as the planner uses them.
            let planes = super::planes::checked(&f.planes, &model, p)?;
            let props = &mut model.properties;
            props.stable_planes =
                semgrasp_core::semantics::manual_plane::effective(&props.stable_planes, &planes)?;
            f.primitives
        }
        None => Vec::new(),
    };
    let superquadrics = if show.superquadrics {
        let d = decompose_mesh(&model.mesh, &DecomposeOptions::default())
            .with_context(|| format!("superquadric decomposition of {name}"))?;
        d.parts.into_iter().map(|p| p.sq).collect()
    } else {
        Vec::new()
    };
    let plan = match &args.plan {
        Some(p) => {
            let text = std::fs::read_to_string(p).with_context(|| format!("reading {}", p.display()))?;
            let plan: PlanFile = serde_json::from_str(&text)
                .with_context(|| format!("{}: not a plan written by `semgrasp plan --json`", p.display()))?;
            if args.grasp >= plan.grasps.len() {
                bail!("--grasp {}: {} holds {} grasps", args.grasp, p.display(), plan.grasps.len());
            }
            if let Some(src) = &plan.source
                && !same_object(src, &model.source)
            {
                bail!(
                    "{}: the plan was made on {src}, not on {}: its grasps would be drawn on the wrong object (render {src} with it)",
                    p.display(),
                    model.source
                );
            }
            Some(plan)
        }
        None => None,
    };
    let assets = Assets::default();
    let mut hand_data = None;
    if let (Some(plan), Some(path)) = (&plan, &args.plan) {
        let g = &plan.grasps[args.grasp];
        let hand = builtin::load_in(&g.hand, &Default::default(), super::hand_path())
            .with_context(|| format!("loading hand {}", g.hand))?;
        if g.dofs.len() != hand.dofs.len() {
            bail!(
                "{}: grasp {} has {} DOFs, {} has {}",
                path.display(),
                args.grasp,
                g.dofs.len(),
                hand.name,
                hand.dofs.len()
            );
        }
        let pose =
            isometry(&g.palm_pose).with_context(|| format!("{}: grasp {}", path.display(), args.grasp))?;
        let meshes = HandMeshes::new(&hand, &assets);
        hand_data = Some((hand, meshes, pose));
    }
    let mesh = Arc::new(object_mesh(&model));
    let texture = object_texture(&model).map(Arc::new);
    let mut view = ObjectView {
        model: &model,
        mesh: &mesh,
        texture: texture.as_ref(),
        annotations: &annotations,
        superquadrics: &superquadrics,
        grasps: Vec::new(),
        friction: plan.as_ref().and_then(|p| p.friction.first().copied()).unwrap_or(0.5),
        stable_planes: &model.properties.stable_planes,
        stable_plane: None,
        patches: None,
        middle_planes: &model.properties.middle_planes,
        arrows: match &plan {
            Some(p) if show.approaches => {
                let shape = semgrasp_core::grasp::sim::ObjectShape::new(&model.mesh)
                    .with_context(|| format!("the surface of {name}"))?;
                let reach = model.mesh.diagonal();
                arrows(&p.grasps)
                    .into_iter()
                    .map(|a| a.onto_surface(reach, |o, d, m| shape.ray_hit(o, d, m)))
                    .collect()
            }
            _ => Vec::new(),
        },
        selected_primitive: None,
        show,
    };
    if let (Some(plan), Some((hand, meshes, pose))) = (&plan, &hand_data) {
        let g = &plan.grasps[args.grasp];
        view.grasps.push(GraspView {
            hand,
            meshes,
            palm_pose: *pose,
            dofs: &g.dofs,
            contacts: g.contacts.iter().map(|c| (c.point, c.normal)).collect(),
            index: args.grasp,
            selected: false,
        });
    }
    let started = Instant::now();
    let ctx = RenderContext::headless(semgrasp_render::AdapterChoice::PreferHardware)?;
    let mut renderer = Renderer::new(&ctx);
    let target = Target::new(&ctx, width, height)?;
    let camera = frame(&view, &assets, preset, width as f32 / height as f32);
    let scene = compose(&view, &assets);
    renderer.render(&ctx, &scene, &camera, &target)?;
    let image = target.read(&ctx)?;
    image.save(&args.out).with_context(|| format!("writing {}", args.out.display()))?;
    println!(
        "rendered {name} at {width}×{height} on {} in {:.0} ms → {}",
        ctx.describe(),
        started.elapsed().as_secs_f64() * 1e3,
        args.out.display()
    );
    Ok(())
}
