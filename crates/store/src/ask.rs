//! The robot's question put to a database (`semgrasp query`, `semgrasp.Store.query`): one
//! object's stored grasps answered for a pose, world obstacles and a task.
//!
//! In: an open [`Store`], an [`Ask`] (the object, its pose as `stable:K[:YAW]@X,Y,Z` or a
//! 4×4 JSON matrix, obstacles, the task and filters). Out: [`Asked`] — the answers best
//! first, why the others were turned down, and their JSON (`docs/cli.md`, `query --json`).

use crate::{ObjectRecord, Store, StoreError};
use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use semgrasp_core::grasp::analysis::contact::friction;
use semgrasp_core::grasp::hand::{Hand, Side};
use semgrasp_core::grasp::query::tasks::Task;
use semgrasp_core::grasp::query::{Answers, Query, answer_explained};
use semgrasp_core::grasp::sim::{HandBody, Obstacle};
use semgrasp_core::semantics::annotation::PoseJson;
use semgrasp_core::semantics::json::matrix;
use semgrasp_core::semantics::primitive::PrimitiveShape;
use serde::Deserialize;

/// A question that cannot be answered as asked.
#[derive(Debug, thiserror::Error)]
pub enum AskError {
    /// The database failed or lacks what is asked for.
    #[error(transparent)]
    Store(#[from] StoreError),
    /// A bad value: the option (`--pose`, `--task`, ...) and what is wrong with it.
    #[error("{0}")]
    Input(String),
    /// An error in the named context.
    #[error("{context}")]
    Context {
        /// Where (`--pose`, `obstacles[2] ("shelf")`, ...).
        context: String,
        /// What.
        #[source]
        source: Box<dyn std::error::Error + Send + Sync>,
    },
}

fn input(msg: impl Into<String>) -> AskError {
    AskError::Input(msg.into())
}

fn within(context: impl Into<String>, e: impl std::error::Error + Send + Sync + 'static) -> AskError {
    AskError::Context { context: context.into(), source: Box::new(e) }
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

/// The error for a stable plane index the object does not have.
pub fn no_plane(object: &str, k: usize, n: usize) -> String {
    match n {
        0 => format!("object {object} has no stable planes, so there is no stable plane {k}"),
        _ => format!("object {object} has no stable plane {k}: its stable planes are 0 to {}", n - 1),
    }
}

/// Parses a pose: `stable:K[:YAW]@X,Y,Z` (the conventions' resting pose) or a 4×4 JSON matrix.
pub fn parse_pose(text: &str, o: &ObjectRecord) -> Result<Placed, AskError> {
    if let Some(rest) = text.strip_prefix("stable:") {
        let (plane, at) =
            rest.split_once('@').ok_or_else(|| input("a stable pose is stable:K[:YAW]@X,Y,Z"))?;
        let (k, yaw) = match plane.split_once(':') {
            Some((k, y)) => {
                (k, y.parse::<f64>().map_err(|e| within(format!("yaw {y:?} is not a number"), e))?)
            }
            None => (plane, 0.0),
        };
        let k: usize = k.parse().map_err(|e| within(format!("stable plane {k:?} is not an index"), e))?;
        let xyz: Vec<f64> = at
            .split(',')
            .map(|v| v.trim().parse::<f64>())
            .collect::<Result<_, _>>()
            .map_err(|e| within(format!("{at:?} is not X,Y,Z"), e))?;
        if xyz.len() != 3 || !yaw.is_finite() || xyz.iter().any(|v| !v.is_finite()) {
            return Err(input("a stable pose is stable:K[:YAW]@X,Y,Z with finite numbers"));
        }
        // The teacher's edits and added planes count: the indices the grasps' planes use.
        let planes = o.stable_planes()?;
        let p = planes.get(k).ok_or_else(|| input(no_plane(&o.name, k, planes.len())))?;
        let n = Vector3::from(p.normal);
        let down = -Vector3::z();
        let r1 = UnitQuaternion::rotation_between(&n, &down)
            .unwrap_or_else(|| UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI));
        let r = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw) * r1;
        let at = Vector3::new(xyz[0], xyz[1], xyz[2]);
        let t = at - r * Vector3::from(p.point);
        return Ok(Placed {
            pose: Isometry3::from_parts(Translation3::from(t), r),
            table: Some((at.into(), down)),
            plane: Some(k),
        });
    }
    let m: [[f64; 4]; 4] = serde_json::from_str(text)
        .map_err(|e| within("a pose is stable:K[:YAW]@X,Y,Z or a 4×4 JSON matrix", e))?;
    // The pose-matrix rule of every JSON pose (`docs/conventions.md`).
    let pose = PoseJson::Matrix(m).to_isometry().map_err(|e| within("the 4×4 pose", e))?;
    Ok(Placed { pose, table: None, plane: None })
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

/// A scene's obstacles (world frame) from its JSON, `{"obstacles": [{"name", "shape", "pose"}]}`.
pub fn scene(text: &str) -> Result<Vec<Obstacle>, AskError> {
    let scene: SceneJson = serde_json::from_str(text)
        .map_err(|e| within("not a scene {\"obstacles\": [{\"name\", \"shape\", \"pose\"}]}", e))?;
    scene
        .obstacles
        .iter()
        .enumerate()
        .map(|(i, ob)| {
            let at = format!("obstacles[{i}] ({:?})", ob.name);
            let p = ob.pose.to_isometry().map_err(|e| within(at.clone(), e))?;
            Obstacle::primitive(&ob.name, &ob.shape, &p).map_err(|e| within(at, e))
        })
        .collect::<Result<_, _>>()
        .map_err(|e| within("obstacles", e))
}

/// The question.
#[derive(Debug, Clone, Default)]
pub struct Ask {
    /// The object's name.
    pub object: String,
    /// `stable:K[:YAW]@X,Y,Z` or a row-major 4×4 JSON matrix (object → world).
    pub pose: String,
    /// World obstacles.
    pub obstacles: Vec<Obstacle>,
    /// The task's name, looked up in `tasks`.
    pub task: Option<String>,
    /// Tasks to use instead of the database's.
    pub tasks: Option<Vec<Task>>,
    /// More primitive tags to avoid.
    pub avoid_tags: Vec<String>,
    /// Only this hand.
    pub hand: Option<String>,
    /// Only this side.
    pub side: Option<Side>,
    /// Answers at most.
    pub limit: usize,
    /// Only grasps whose physics check passed.
    pub validated: bool,
    /// Also free when the object is put down here (same forms as `pose`).
    pub place: Option<String>,
    /// Only grasps valid on both stable planes.
    pub regrasp: Option<[usize; 2]>,
    /// No table under a `stable:` pose.
    pub no_table: bool,
    /// Say why each grasp not answered was turned down.
    pub explain: bool,
}

/// The answer.
pub struct Asked {
    /// The object.
    pub object: ObjectRecord,
    /// Its stored grasps, best first (answers and rejections index them).
    pub grasps: Vec<semgrasp_core::grasp::stored::StoredGrasp>,
    /// The answers and rejections.
    pub result: Answers,
    /// Where the object is.
    pub at: Placed,
}

/// Puts `ask` to `store`.
pub fn ask(store: &Store, ask: &Ask) -> Result<Asked, AskError> {
    let o = store.object(&ask.object)?;
    let at = parse_pose(&ask.pose, &o).map_err(|e| within("--pose", e))?;
    let place =
        ask.place.as_ref().map(|p| parse_pose(p, &o)).transpose().map_err(|e| within("--place", e))?;
    let table = |p: &Placed, what: &str| -> Result<Option<Obstacle>, AskError> {
        match p.table.filter(|_| !ask.no_table) {
            Some((point, normal)) => {
                Ok(Some(Obstacle::half_space(what, point, normal).map_err(|e| within(what, e))?))
            }
            None => Ok(None),
        }
    };
    let tasks = match &ask.tasks {
        Some(t) => t.clone(),
        None => store.tasks()?,
    };
    let mut avoid_tags = ask.avoid_tags.clone();
    let mut touch_tags = Vec::new();
    if let Some(t) = &ask.task {
        let Some(task) = tasks.iter().find(|k| k.name == *t) else {
            let known: Vec<&str> = tasks.iter().map(|t| t.name.as_str()).collect();
            return Err(input(format!("unknown --task {t:?} (known: {})", known.join(", "))));
        };
        avoid_tags.extend(task.avoid.iter().cloned());
        touch_tags.extend(task.touch.iter().cloned());
    }
    let avoid = o.annotations.iter().filter(|a| avoid_tags.contains(&a.tag)).collect();
    let mut touch = Vec::new();
    for tag in touch_tags {
        let prims: Vec<_> = o.annotations.iter().filter(|a| a.tag == tag).collect();
        if prims.is_empty() {
            return Err(input(format!(
                "--task {}: it touches the tag {tag:?}, but object {} has no primitive tagged so",
                ask.task.as_deref().unwrap_or_default(),
                o.name
            )));
        }
        touch.push((tag, prims));
    }
    let Some((_, grasps)) = store.grasps(&ask.object)? else {
        return Err(input(format!("object {} has not been planned (run semgrasp plan --db)", ask.object)));
    };
    let hands: Vec<(Hand, HandBody)> =
        store.grasp_bodies(&grasps)?.into_iter().map(|(_, h, b)| (h, b)).collect();
    let mu = match hands.first() {
        Some((h, _)) => friction(&h.material, o.material.as_deref().unwrap_or("plastic")).unwrap_or(0.5),
        None => 0.5,
    };
    if let Some([k, l]) = ask.regrasp {
        let n = o.stable_planes()?.len();
        for p in [k, l] {
            if p >= n {
                return Err(input(format!("--regrasp {k},{l}: {}", no_plane(&o.name, p, n))));
            }
        }
    }
    let place = match &place {
        Some(p) => Some((p.pose, table(p, "place table")?)),
        None => None,
    };
    let q = Query {
        pose: at.pose,
        obstacles: &ask.obstacles,
        table: table(&at, "table")?,
        // Only grasps feasible on the plane the object rests on, when it rests on its table.
        plane: at.plane.filter(|_| !ask.no_table),
        avoid,
        touch,
        place,
        regrasp: ask.regrasp,
        hand: ask.hand.clone(),
        side: ask.side,
        limit: ask.limit,
        validated: ask.validated,
        explain: ask.explain,
        gravity: Vector3::new(0.0, 0.0, -9.81),
        mass: o.mass,
        center_of_mass: o.properties.center_of_mass.into(),
        friction: mu,
        threshold: 1e-4,
    };
    let result = answer_explained(&q, &grasps, &hands);
    Ok(Asked { object: o, grasps, result, at })
}

impl Asked {
    /// The answer as `query --json` prints it (`rejected` with `explain`).
    pub fn to_json(&self, explain: bool) -> Result<serde_json::Value, StoreError> {
        let r = &self.result;
        let out: Vec<serde_json::Value> = r
            .answers
            .iter()
            .map(|a| {
                let g = &self.grasps[a.rank];
                serde_json::json!({
                    "rank": a.rank, "hand": g.hand, "side": g.side, "half": g.half.map(|h| h.name()),
                    "preshape": g.preshape, "epsilon": g.epsilon,
                    "palm_pose": matrix(&a.palm_pose), "start_palm_pose": matrix(&a.start_pose),
                    "approach": <[f64; 3]>::from(self.at.pose.rotation * g.approach), "dofs": g.dofs,
                    "start_dofs": g.start_dofs, "theta_ref": a.theta_ref, "torques": a.torques, "forces": a.forces,
                    "resisted_force": a.resisted_force, "resisted_torque": a.resisted_torque,
                })
            })
            .collect();
        let ms = |d: std::time::Duration| d.as_secs_f64() * 1e3;
        let mut v = serde_json::json!({
            "object": self.object.name, "stored": self.grasps.len(), "grasps": out,
            "phases_ms": {"select": ms(r.phases.select), "task": ms(r.phases.avoid),
                "clear": ms(r.phases.clear), "grip": ms(r.phases.grip)},
        });
        if explain {
            v["rejected"] =
                serde_json::to_value(&r.rejected).map_err(|e| StoreError::Invalid(e.to_string()))?;
        }
        Ok(v)
    }
}

/// Tasks from a task file's JSON, `{"tasks": [{"name", "avoid": [tags], "touch": [tags]}]}`,
/// checked.
pub fn tasks(text: &str) -> Result<Vec<Task>, AskError> {
    let f: semgrasp_core::grasp::query::tasks::TaskFile = serde_json::from_str(text)
        .map_err(|e| within("not a task file {\"tasks\": [{\"name\", \"avoid\", \"touch\"}]}", e))?;
    semgrasp_core::grasp::query::tasks::validate(&f.tasks).map_err(|e| within("tasks", e))?;
    Ok(f.tasks)
}
