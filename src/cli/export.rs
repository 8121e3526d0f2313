//! `semgrasp export PLAN.json | --db DB --object NAME [--grasp I] --format
//! mjcf|dexgraspnet|bodex|graspit --out PATH [--start]`: grasps in the formats other tools read
//! (`docs/formats.md`).
//!
//! In: a plan's JSON (`plan --json`) or an object's current run in a database; the grasp (all
//! of them for the dataset formats, by default; the first for `mjcf` and `graspit`). Out: the
//! file, written to a temporary name beside `--out` and renamed, so an existing file is replaced
//! only by a complete one.

use super::grasp_sets::{StoredSet, isometry, read_plan};
use anyhow::{Context, bail};
use nalgebra::{Isometry3, Vector3};
use semgrasp_core::grasp::hand::Hand;
use semgrasp_export::{ExportGrasp, ExportObject, dataset, graspit, mjcf};
use semgrasp_store::Store;
use semgrasp_validate::ObjectBody;
use std::path::{Path, PathBuf};

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Format {
    /// A MuJoCo scene: the hand welded at the grasp, the object free, actuators to θ_ref.
    Mjcf,
    /// DexGraspNet's `.npy`: a list of dicts with `qpos` by joint name.
    Dexgraspnet,
    /// BODex's `.npz`: `robot_pose` (grasps × pregrasp/grasp/squeeze × root pose and joints).
    Bodex,
    /// A GraspIt! world XML (GraspIt! hands: the DLR hand and others from a GraspIt! robot XML).
    Graspit,
}

#[derive(Debug, Clone, clap::Args)]
pub struct ExportArgs {
    /// The plan or database object.
    #[command(flatten)]
    pub source: super::validate::GraspSource,
    /// The grasp (its index in the plan, its rank in the database); default: the first for
    /// `mjcf` and `graspit`, every grasp for `dexgraspnet` and `bodex`.
    #[arg(long)]
    pub grasp: Option<usize>,
    /// The format.
    #[arg(long, value_enum)]
    pub format: Format,
    /// The file to write.
    #[arg(long)]
    pub out: PathBuf,
    /// `graspit`: the start pose and preshape (for GraspIt!'s auto-grasp) instead of the grasp.
    #[arg(long)]
    pub start: bool,
}

/// One grasp as read back, owning its vectors.
struct Owned {
    hand: usize,
    palm_pose: Isometry3<f64>,
    start_pose: Isometry3<f64>,
    start_dofs: Vec<f64>,
    dofs: Vec<f64>,
    theta_ref: Vec<f64>,
    friction: f64,
    /// The gravity its grip holds against (a resting pose's for a grasp planned for one).
    gravity: Vector3<f64>,
}

/// What an export reads: the object, its hands and grasps.
struct Source {
    name: String,
    /// The object's file (`builtin:mug` for the default).
    file: String,
    body: ObjectBody,
    hands: Vec<Hand>,
    grasps: Vec<Owned>,
}

fn from_plan(path: &Path) -> anyhow::Result<Source> {
    let name = path.display().to_string();
    let (plan, body, hands) = read_plan(path)?;
    let mut grasps = Vec::new();
    for (i, g) in plan.grasps.iter().enumerate() {
        let k = plan.hands.iter().position(|h| *h == g.hand).with_context(|| {
            format!("{name}: grasp {i} names hand {:?}, not one of the plan's {:?}", g.hand, plan.hands)
        })?;
        let (Some(start), Some(start_dofs)) = (&g.start_palm_pose, &g.start_dofs) else {
            bail!("{name}: grasp {i} has no start_palm_pose and start_dofs");
        };
        grasps.push(Owned {
            hand: k,
            palm_pose: isometry(&g.palm_pose, &format!("{name}: grasp {i}'s palm_pose"))?,
            start_pose: isometry(start, &format!("{name}: grasp {i}'s start_palm_pose"))?,
            start_dofs: start_dofs.clone(),
            dofs: g.dofs.clone(),
            theta_ref: g.theta_ref.clone(),
            friction: *plan
                .friction
                .get(k)
                .with_context(|| format!("{name}: no friction for hand {}", g.hand))?,
            gravity: plan.gravity_of(g),
        });
    }
    Ok(Source {
        name: if plan.object.is_empty() { plan.source.clone() } else { plan.object },
        file: plan.source,
        body,
        hands,
        grasps,
    })
}

fn from_db(db: &Path, object: &str) -> anyhow::Result<Source> {
    let store = Store::open_read_only(db).with_context(|| format!("database {}", db.display()))?;
    let set = StoredSet::read(&store, object)?;
    let grasps = set
        .grasps
        .iter()
        .map(|g| {
            let (hand, friction) = set.hand_and_friction(g)?;
            Ok(Owned {
                hand,
                palm_pose: g.palm_pose,
                start_pose: g.start_pose,
                start_dofs: g.start_dofs.clone(),
                dofs: g.dofs.clone(),
                theta_ref: g.theta_ref.clone(),
                friction,
                gravity: g.gravity(&set.gravity),
            })
        })
        .collect::<anyhow::Result<_>>()?;
    Ok(Source {
        name: set.object.name.clone(),
        file: set.object.source.clone(),
        hands: set.hands.into_iter().map(|(_, h)| h).collect(),
        body: set.body,
        grasps,
    })
}

/// Writes `bytes` to `out` through a temporary file beside it.
fn write(out: &Path, bytes: &[u8]) -> anyhow::Result<()> {
    let dir = out.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
    if !dir.is_dir() {
        bail!("--out {}: the folder {} does not exist", out.display(), dir.display());
    }
    let tmp = dir.join(format!(
        ".{}.tmp{}",
        out.file_name().map_or("export".into(), |n| n.to_string_lossy().into_owned()),
        std::process::id()
    ));
    std::fs::write(&tmp, bytes).with_context(|| format!("writing {}", tmp.display()))?;
    std::fs::rename(&tmp, out).with_context(|| format!("writing {}", out.display())).inspect_err(|_| {
        let _ = std::fs::remove_file(&tmp);
    })
}

pub fn run(args: &ExportArgs) -> anyhow::Result<()> {
    let src = match (&args.source.plan, &args.source.db, &args.source.object) {
        (_, Some(db), Some(object)) => from_db(db, object)?,
        (Some(p), None, _) => from_plan(p)?,
        _ => bail!("name a plan's JSON, or --db DB --object NAME"),
    };
    if src.grasps.is_empty() {
        bail!("{} has no grasps to export", src.name);
    }
    let single = matches!(args.format, Format::Mjcf | Format::Graspit);
    let chosen: Vec<&Owned> = match args.grasp {
        Some(i) => vec![src.grasps.get(i).with_context(|| {
            format!("--grasp {i}: {} has grasps 0 to {}", src.name, src.grasps.len() - 1)
        })?],
        None if single => vec![&src.grasps[0]],
        None => src.grasps.iter().collect(),
    };
    let grasps: Vec<ExportGrasp> = chosen
        .iter()
        .map(|g| ExportGrasp {
            hand: &src.hands[g.hand],
            palm_pose: g.palm_pose,
            start_pose: g.start_pose,
            start_dofs: &g.start_dofs,
            dofs: &g.dofs,
            theta_ref: &g.theta_ref,
            friction: g.friction,
        })
        .collect();
    let object = ExportObject {
        name: &src.name,
        source: &src.file,
        mass: src.body.mass,
        center_of_mass: src.body.center_of_mass,
        inertia: src.body.inertia,
        pieces: &src.body.pieces,
    };
    let bytes = match args.format {
        Format::Mjcf => mjcf::scene(&object, &grasps[0], &chosen[0].gravity)?.into_bytes(),
        Format::Graspit => graspit::world(&src.file, &grasps[0], args.start)?.into_bytes(),
        Format::Dexgraspnet => dataset::dexgraspnet(&src.file, &grasps)?,
        Format::Bodex => dataset::bodex(&src.file, &grasps)?,
    };
    write(&args.out, &bytes)?;
    println!(
        "{}: {} grasp(s) of {} written as {:?}",
        args.out.display(),
        grasps.len(),
        src.name,
        args.format
    );
    Ok(())
}
