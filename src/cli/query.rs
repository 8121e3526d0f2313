//! `semgrasp query --db DB --object NAME --pose POSE --scene SCENE.json [--task TAG]
//! [--tasks FILE] [--avoid-tags T,...] [--hand H] [--side S] [--limit K] [--place POSE2]
//! [--regrasp K,L] [--no-table] [--explain] [--json]`: the robot's run-time question.
//!
//! In: the database, the object's pose in the world (a resting pose brings its table), world
//! obstacles, the task (from the database's `tasks` or a task file). Out: the stored grasps
//! whose approach, closing and grasp stay clear of the obstacles (and of the primitives the task
//! avoids, touching those it touches) and whose grip holds under world gravity, best first, with
//! world-frame palm poses, forces, torques and θ_ref; with `--explain`, why the others were not.

use super::hand::matrix;
use anyhow::{Context, bail};
use nalgebra::{Isometry3, Matrix3, Matrix4, Point3, Rotation3, Translation3, UnitQuaternion, Vector3};
use semgrasp_core::grasp::analysis::contact::friction;
use semgrasp_core::grasp::query::tasks::{Task, TaskFile, validate};
use semgrasp_core::grasp::query::{Query, Reason, answer_explained};
use semgrasp_core::grasp::sim::{HandBody, Obstacle};
use semgrasp_core::semantics::annotation::PoseJson;
use semgrasp_core::semantics::primitive::PrimitiveShape;
use semgrasp_store::{ObjectRecord, Store};
use serde::Deserialize;
use std::path::PathBuf;

#[derive(Debug, clap::Args)]
pub struct QueryArgs {
    /// The database file.
    #[arg(long)]
    pub db: PathBuf,
    /// The object's name.
    #[arg(long)]
    pub object: String,
    /// `stable:K[:YAW]@X,Y,Z` (resting on plane K on a table at height Z) or a row-major 4×4
    /// JSON matrix (object → world).
    #[arg(long)]
    pub pose: String,
    /// World obstacles, `{"obstacles": [{"name", "shape", "pose"}]}`.
    #[arg(long)]
    pub scene: PathBuf,
    /// A task from the database's `tasks` (or `--tasks`): by default `pour` avoids `opening`,
    /// `handover` avoids `handle`, `place` avoids `fragile`.
    #[arg(long)]
    pub task: Option<String>,
    /// A task file, `{"tasks": [{"name", "avoid": [tags], "touch": [tags]}]}`, used instead of
    /// the database's tasks.
    #[arg(long)]
    pub tasks: Option<PathBuf>,
    /// More primitive tags to avoid.
    #[arg(long, value_delimiter = ',')]
    pub avoid_tags: Vec<String>,
    /// Only this hand.
    #[arg(long)]
    pub hand: Option<String>,
    /// Only this side (`left`, `right`, `none`).
    #[arg(long)]
    pub side: Option<semgrasp_core::grasp::hand::Side>,
    /// Answers at most.
    #[arg(long, default_value_t = 10)]
    pub limit: usize,
    /// Only grasps whose physics check (`semgrasp validate --db`) passed hold and push.
    #[arg(long)]
    pub validated: bool,
    /// Also free when the object is put down here (same forms as `--pose`).
    #[arg(long)]
    pub place: Option<String>,
    /// Only grasps valid on both stable planes K and L, `K,L`.
    #[arg(long, value_delimiter = ',', num_args = 1)]
    pub regrasp: Option<Vec<usize>>,
    /// No table under a `stable:` pose (the object held up, or the table already in the scene).
    #[arg(long)]
    pub no_table: bool,
    /// Say why each grasp not answered was turned down (every grasp is checked).
    #[arg(long)]
    pub explain: bool,
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
}

/// Reads and checks a task file.
pub fn load_tasks(path: &std::path::Path) -> anyhow::Result<Vec<Task>> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("{}: cannot read the task file", path.display()))?;
    let f: TaskFile = serde_json::from_str(&text).with_context(|| {
        format!("{}: not a task file {{\"tasks\": [{{\"name\", \"avoid\", \"touch\"}}]}}", path.display())
    })?;
    validate(&f.tasks).with_context(|| format!("{}: tasks", path.display()))?;
    Ok(f.tasks)
}

/// A parsed pose and, for a resting pose, its table (a world point on it and its normal, the
/// object → table direction: world −z).
#[derive(Debug, Clone, Copy)]
pub struct Placed {
    /// Object → world.
    pub pose: Isometry3<f64>,
    /// The table of a `stable:` pose.
    pub table: Option<(Point3<f64>, Vector3<f64>)>,
    /// The stable plane of a `stable:` pose.
    pub plane: Option<usize>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ObstacleJson {
    name: String,
    shape: PrimitiveShape,
    pose: PoseJson,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SceneJson {
    obstacles: Vec<ObstacleJson>,
}

/// Parses a pose: `stable:K[:YAW]@X,Y,Z` (the conventions' resting pose) or a 4×4 JSON matrix.
pub fn parse_pose(text: &str, o: &ObjectRecord) -> anyhow::Result<Placed> {
    if let Some(rest) = text.strip_prefix("stable:") {
        let (plane, at) = rest.split_once('@').context("a stable pose is stable:K[:YAW]@X,Y,Z")?;
        let (k, yaw) = match plane.split_once(':') {
            Some((k, y)) => (k, y.parse::<f64>().with_context(|| format!("yaw {y:?} is not a number"))?),
            None => (plane, 0.0),
        };
        let k: usize = k.parse().with_context(|| format!("stable plane {k:?} is not an index"))?;
        let xyz: Vec<f64> = at
            .split(',')
            .map(|v| v.trim().parse::<f64>())
            .collect::<Result<_, _>>()
            .with_context(|| format!("{at:?} is not X,Y,Z"))?;
        if xyz.len() != 3 || !yaw.is_finite() || xyz.iter().any(|v| !v.is_finite()) {
            bail!("a stable pose is stable:K[:YAW]@X,Y,Z with finite numbers");
        }
        // The teacher's edits and added planes count: the indices the grasps' planes use.
        let planes = o.stable_planes()?;
        let p = planes.get(k).with_context(|| no_plane(&o.name, k, planes.len()))?;
        let n = Vector3::from(p.normal);
        let down = -Vector3::z();
        let r1 = UnitQuaternion::rotation_between(&n, &down)
            .unwrap_or_else(|| UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI));
        let r = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw) * r1;
        let at = Vector3::from(xyz.as_slice().try_into().unwrap_or([0.0; 3]));
        let t = at - r * Vector3::from(p.point);
        return Ok(Placed {
            pose: Isometry3::from_parts(Translation3::from(t), r),
            table: Some((at.into(), down)),
            plane: Some(k),
        });
    }
    let m: [[f64; 4]; 4] =
        serde_json::from_str(text).context("a pose is stable:K[:YAW]@X,Y,Z or a 4×4 JSON matrix")?;
    if m.iter().flatten().any(|v| !v.is_finite()) || m[3] != [0.0, 0.0, 0.0, 1.0] {
        bail!("the 4×4 pose must be finite with a last row 0 0 0 1");
    }
    let h = Matrix4::from_fn(|r, c| m[r][c]);
    let rot: Matrix3<f64> = h.fixed_view::<3, 3>(0, 0).into_owned();
    if (rot.transpose() * rot - Matrix3::identity()).norm() > 1e-6 || rot.determinant() < 0.0 {
        bail!("the 4×4 pose's rotation is not a rotation");
    }
    let pose = Isometry3::from_parts(
        Translation3::new(m[0][3], m[1][3], m[2][3]),
        UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(rot)),
    );
    Ok(Placed { pose, table: None, plane: None })
}

pub fn run(args: &QueryArgs) -> anyhow::Result<()> {
    let store = Store::open_read_only(&args.db).with_context(|| format!("database {}", args.db.display()))?;
    let o = store.object(&args.object)?;
    let at = parse_pose(&args.pose, &o).context("--pose")?;
    let place = args.place.as_ref().map(|p| parse_pose(p, &o)).transpose().context("--place")?;
    let table = |p: &Placed, what: &str| -> anyhow::Result<Option<Obstacle>> {
        match p.table.filter(|_| !args.no_table) {
            Some((point, normal)) => Ok(Some(Obstacle::half_space(what, point, normal)?)),
            None => Ok(None),
        }
    };
    let obstacles = read_scene(&args.scene)?;
    let tasks = match &args.tasks {
        Some(p) => load_tasks(p)?,
        None => store.tasks()?,
    };
    let mut avoid_tags = args.avoid_tags.clone();
    let mut touch_tags = Vec::new();
    if let Some(t) = &args.task {
        let Some(task) = tasks.iter().find(|k| k.name == *t) else {
            let known: Vec<&str> = tasks.iter().map(|t| t.name.as_str()).collect();
            bail!("unknown --task {t:?} (known: {})", known.join(", "));
        };
        avoid_tags.extend(task.avoid.iter().cloned());
        touch_tags.extend(task.touch.iter().cloned());
    }
    let avoid = o.annotations.iter().filter(|a| avoid_tags.contains(&a.tag)).collect();
    let mut touch = Vec::new();
    for tag in touch_tags {
        let prims: Vec<_> = o.annotations.iter().filter(|a| a.tag == tag).collect();
        if prims.is_empty() {
            bail!(
                "--task {}: it touches the tag {tag:?}, but object {} has no primitive tagged so",
                args.task.as_deref().unwrap_or_default(),
                o.name
            );
        }
        touch.push((tag, prims));
    }
    let Some((_, grasps)) = store.grasps(&args.object)? else {
        bail!("object {} has not been planned (run semgrasp plan --db)", args.object);
    };
    let mut hands = Vec::new();
    for (_, h) in store.grasp_hands(&grasps)? {
        let b = HandBody::new(&h)?;
        hands.push((h, b));
    }
    let mu = match hands.first() {
        Some((h, _)) => friction(&h.material, o.material.as_deref().unwrap_or("plastic")).unwrap_or(0.5),
        None => 0.5,
    };
    let regrasp = match args.regrasp.as_deref() {
        None => None,
        Some(&[k, l]) => {
            let n = o.stable_planes()?.len();
            for p in [k, l] {
                if p >= n {
                    bail!("--regrasp {k},{l}: {}", no_plane(&o.name, p, n));
                }
            }
            Some([k, l])
        }
        Some(other) => bail!("--regrasp needs two stable planes K,L, not {}", other.len()),
    };
    let place = match &place {
        Some(p) => Some((p.pose, table(p, "place table")?)),
        None => None,
    };
    let q = Query {
        pose: at.pose,
        obstacles: &obstacles,
        table: table(&at, "table")?,
        // Only grasps feasible on the plane the object rests on, when it rests on its table.
        plane: at.plane.filter(|_| !args.no_table),
        avoid,
        touch,
        place,
        regrasp,
        hand: args.hand.clone(),
        side: args.side,
        limit: args.limit,
        validated: args.validated,
        explain: args.explain,
        gravity: Vector3::new(0.0, 0.0, -9.81),
        mass: o.mass,
        center_of_mass: o.properties.center_of_mass.into(),
        friction: mu,
        threshold: 1e-4,
    };
    let result = answer_explained(&q, &grasps, &hands);
    let out: Vec<serde_json::Value> = result
        .answers
        .iter()
        .map(|a| {
            let g = &grasps[a.rank];
            serde_json::json!({
                "rank": a.rank, "hand": g.hand, "side": g.side, "preshape": g.preshape, "epsilon": g.epsilon,
                "palm_pose": matrix(&a.palm_pose), "start_palm_pose": matrix(&a.start_pose),
                "approach": <[f64; 3]>::from(at.pose.rotation * g.approach), "dofs": g.dofs, "start_dofs": g.start_dofs,
                "theta_ref": a.theta_ref, "torques": a.torques, "forces": a.forces,
                "resisted_force": a.resisted_force, "resisted_torque": a.resisted_torque,
            })
        })
        .collect();
    let ms = |d: std::time::Duration| d.as_secs_f64() * 1e3;
    if args.json {
        let mut v = serde_json::json!({
            "object": o.name, "stored": grasps.len(), "grasps": out,
            "phases_ms": {"select": ms(result.phases.select), "task": ms(result.phases.avoid),
                "clear": ms(result.phases.clear), "grip": ms(result.phases.grip)},
        });
        if args.explain {
            v["rejected"] = serde_json::to_value(&result.rejected)?;
        }
        println!("{}", serde_json::to_string_pretty(&v)?);
    } else {
        println!("{}: {} of {} stored grasps answer", o.name, result.answers.len(), grasps.len());
        for a in &result.answers {
            let g = &grasps[a.rank];
            println!("  rank {} {} {} epsilon {:.4}", a.rank, g.hand, g.preshape, g.epsilon);
        }
        if args.explain {
            println!("turned down: {}", result.rejected.len());
            for r in &result.rejected {
                println!("  rank {}: {}", r.rank, describe(&r.reason));
            }
        }
    }
    Ok(())
}

/// A reason in words.
fn describe(r: &Reason) -> String {
    match r {
        Reason::Filter { filter } => format!("filtered out ({filter})"),
        Reason::NoHand => "its hand is not in the database".into(),
        Reason::Touch { tag } => format!("no contact on a primitive tagged {tag:?}"),
        Reason::Avoid { primitive, phase: None } => {
            format!("a contact lies in {primitive:?}, which the task avoids")
        }
        Reason::Avoid { primitive, phase: Some(p) } => {
            format!("{p:?} comes near {primitive:?}, which the task avoids")
        }
        Reason::Blocked { obstacle, phase } => format!("{phase:?} blocked by {obstacle:?}"),
        Reason::Place { obstacle, phase } => format!("{phase:?} at the place blocked by {obstacle:?}"),
        Reason::Limit => "clear, but --limit better grasps answered first".into(),
        Reason::Grip { error } => format!("no grip under world gravity: {error}"),
    }
}

/// The scene file's obstacles (world frame).
fn read_scene(path: &std::path::Path) -> anyhow::Result<Vec<Obstacle>> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("{}: cannot read the scene", path.display()))?;
    let scene: SceneJson = serde_json::from_str(&text).with_context(|| {
        format!("{}: not a scene {{\"obstacles\": [{{\"name\", \"shape\", \"pose\"}}]}}", path.display())
    })?;
    scene
        .obstacles
        .iter()
        .enumerate()
        .map(|(i, ob)| {
            let p = ob.pose.to_isometry().map_err(anyhow::Error::from);
            p.and_then(|p| Obstacle::primitive(&ob.name, &ob.shape, &p).map_err(anyhow::Error::from))
                .with_context(|| format!("obstacles[{i}] ({:?})", ob.name))
        })
        .collect::<anyhow::Result<_>>()
        .with_context(|| format!("{}: obstacles", path.display()))
}

/// The error for a stable plane index the object does not have.
fn no_plane(object: &str, k: usize, n: usize) -> String {
    match n {
        0 => format!("object {object} has no stable planes, so there is no stable plane {k}"),
        _ => format!("object {object} has no stable plane {k}: its stable planes are 0 to {}", n - 1),
    }
}
