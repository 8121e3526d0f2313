//! URDF hands (through urdf-rs): links, joints, limits, `<mimic>`, visual and collision geometry.
//!
//! In: a URDF path. Out: a [`Hand`] whose actuated DOFs are its movable joints without
//! `<mimic>` (a sidecar may change that, [`super::sidecar`]); mimic joints become couplings
//! (chains of mimics composed). Mesh paths resolve relative to the URDF, `package://NAME/...`
//! against the nearest enclosing folder called NAME (or holding NAME's `package.xml`), or
//! beside the URDF. The tree is checked: every joint names existing links, every link has at
//! most one parent, one root, no loops.

use super::HandError;
use super::geometry::{MeshCache, convex_hull_points, urdf_shape as shape};
use super::model::{Coupling, Dof, Geometry, Hand, Joint, JointKind, Link, Side};
use super::urdf_tree::{Tree, tree};
use nalgebra::{Isometry3, Translation3, Unit, UnitQuaternion, Vector3};
use std::collections::HashMap;
use std::path::Path;

pub use super::geometry::resolve_mesh_path;

/// What to load besides kinematics.
#[derive(Debug, Clone, Copy)]
pub struct UrdfOptions {
    /// Load mesh files and build collision hulls.
    pub meshes: bool,
}

impl Default for UrdfOptions {
    fn default() -> Self {
        UrdfOptions { meshes: true }
    }
}

/// An `<origin>`; a NaN or infinite `xyz` or `rpy` is an error naming `element`.
pub(crate) fn pose(
    p: &urdf_rs::Pose,
    file: &Path,
    element: impl Fn() -> String,
) -> Result<Isometry3<f64>, HandError> {
    if p.xyz.iter().chain(p.rpy.iter()).any(|v| !v.is_finite()) {
        return Err(HandError::element(
            file,
            element(),
            format!("origin xyz {:?} rpy {:?} is not finite", p.xyz.0, p.rpy.0),
        ));
    }
    Ok(Isometry3::from_parts(
        Translation3::new(p.xyz[0], p.xyz[1], p.xyz[2]),
        UnitQuaternion::from_euler_angles(p.rpy[0], p.rpy[1], p.rpy[2]),
    ))
}

/// Which joints are actuated DOFs and which follow others, when the URDF does not say.
#[derive(Debug, Clone, Default)]
pub struct KinematicSpec {
    /// The DOFs by joint name; `None`: every movable joint without `<mimic>`.
    pub dofs: Option<Vec<String>>,
    /// Extra couplings `(joint, followed joint, multiplier, offset)`: `joint = m · followed + o`.
    pub couplings: Vec<(String, String, f64, f64)>,
    /// Movable joints held at a value for grasping (e.g. a wrist), by name.
    pub held: Vec<(String, f64)>,
}

/// A link's mass and centre of mass from its `<inertial>`.
fn inertial(
    i: &urdf_rs::Inertial,
    path: &Path,
    link: &str,
) -> Result<(f64, nalgebra::Point3<f64>), HandError> {
    let m = i.mass.value;
    let o = &i.origin.xyz;
    if !(m.is_finite() && m >= 0.0) || o.iter().any(|v| !v.is_finite()) {
        return Err(HandError::element(
            path,
            format!("link {link:?}"),
            format!("inertial mass {m} or origin is not a finite, non-negative value"),
        ));
    }
    Ok((m, nalgebra::Point3::new(o[0], o[1], o[2])))
}

/// Reads a URDF hand.
pub fn load(path: &Path, opts: &UrdfOptions) -> Result<Hand, HandError> {
    load_with(path, opts, &KinematicSpec::default())
}

/// Reads a URDF hand with a [`KinematicSpec`] (from a sidecar).
pub fn load_with(path: &Path, opts: &UrdfOptions, spec: &KinematicSpec) -> Result<Hand, HandError> {
    let text =
        std::fs::read_to_string(path).map_err(|source| HandError::Io { file: path.to_path_buf(), source })?;
    if let Err(e) = roxmltree::Document::parse(&text) {
        return Err(HandError::format(path, format!("line {}: not well-formed XML: {e}", e.pos().row)));
    }
    let robot = urdf_rs::read_from_string(&text)
        .map_err(|e| HandError::format(path, format!("not a URDF robot: {e}")))?;
    from_robot(&robot, path, opts, spec)
}

fn kind(j: &urdf_rs::Joint, path: &Path) -> Result<JointKind, HandError> {
    Ok(match j.joint_type {
        urdf_rs::JointType::Revolute => JointKind::Revolute,
        urdf_rs::JointType::Continuous => JointKind::Continuous,
        urdf_rs::JointType::Prismatic => JointKind::Prismatic,
        urdf_rs::JointType::Fixed => JointKind::Fixed,
        ref other => {
            return Err(HandError::element(
                path,
                format!("joint {:?}", j.name),
                format!("joint type {other:?} is not supported in a hand"),
            ));
        }
    })
}

/// The joints the sidecar couples and holds: joint → (followed joint, multiplier, offset), and
/// joint → held value.
struct SpecJoints {
    extra: HashMap<usize, (usize, f64, f64)>,
    held: HashMap<usize, f64>,
}

/// The sidecar's couplings and held joints, checked against the URDF.
fn spec_joints(
    robot: &urdf_rs::Robot,
    path: &Path,
    spec: &KinematicSpec,
    tree: &Tree,
) -> Result<SpecJoints, HandError> {
    let mut extra: HashMap<usize, (usize, f64, f64)> = HashMap::new();
    for (joint, follows, m, o) in &spec.couplings {
        let el = format!("sidecar coupling of joint {joint:?}");
        let j = *tree
            .joint_names
            .get(joint.as_str())
            .ok_or_else(|| HandError::element(path, &el, "no such joint in the URDF"))?;
        let f = *tree
            .joint_names
            .get(follows.as_str())
            .ok_or_else(|| HandError::element(path, &el, format!("follows unknown joint {follows:?}")))?;
        if !(m.is_finite() && o.is_finite()) {
            return Err(HandError::element(path, el, "multiplier and offset must be finite"));
        }
        extra.insert(j, (f, *m, *o));
    }
    let mut held: HashMap<usize, f64> = HashMap::new();
    for (joint, v) in &spec.held {
        let el = format!("sidecar held joint {joint:?}");
        let j = *tree
            .joint_names
            .get(joint.as_str())
            .ok_or_else(|| HandError::element(path, &el, "no such joint in the URDF"))?;
        let lim = &robot.joints[j].limit;
        if !v.is_finite()
            || (robot.joints[j].joint_type != urdf_rs::JointType::Continuous
                && (*v < lim.lower || *v > lim.upper))
        {
            return Err(HandError::element(
                path,
                el,
                format!("value {v} is outside the joint's limits {}..{}", lim.lower, lim.upper),
            ));
        }
        held.insert(j, *v);
    }
    Ok(SpecJoints { extra, held })
}

/// The actuated DOFs: the spec's, else movable joints without mimic, in file order; with
/// joint → DOF index.
fn actuated(
    robot: &urdf_rs::Robot,
    path: &Path,
    spec: &KinematicSpec,
    tree: &Tree,
    sj: &SpecJoints,
) -> Result<(Vec<Dof>, HashMap<usize, usize>), HandError> {
    let mut dofs: Vec<Dof> = Vec::new();
    let mut dof_of_joint: HashMap<usize, usize> = HashMap::new();
    let dof_joints: Vec<usize> = match &spec.dofs {
        Some(names) => names
            .iter()
            .map(|n| {
                let j = *tree.joint_names.get(n.as_str()).ok_or_else(|| {
                    HandError::element(path, format!("sidecar DOF {n:?}"), "no such joint in the URDF")
                })?;
                if kind(&robot.joints[j], path)? == JointKind::Fixed {
                    return Err(HandError::element(
                        path,
                        format!("sidecar DOF {n:?}"),
                        "is a fixed joint in the URDF",
                    ));
                }
                Ok(j)
            })
            .collect::<Result<_, HandError>>()?,
        None => (0..robot.joints.len())
            .filter(|&j| {
                robot.joints[j].joint_type != urdf_rs::JointType::Fixed
                    && robot.joints[j].mimic.is_none()
                    && !sj.extra.contains_key(&j)
                    && !sj.held.contains_key(&j)
            })
            .collect(),
    };
    for ji in dof_joints {
        let j = &robot.joints[ji];
        let k = kind(j, path)?;
        let (lo, hi) = if k == JointKind::Continuous {
            (-std::f64::consts::PI, std::f64::consts::PI)
        } else {
            (j.limit.lower, j.limit.upper)
        };
        if !(lo.is_finite() && hi.is_finite() && lo <= hi) {
            return Err(HandError::element(
                path,
                format!("joint {:?}", j.name),
                format!("limits {lo}..{hi} are not a finite range"),
            ));
        }
        dof_of_joint.insert(ji, dofs.len());
        let effort = Some(j.limit.effort).filter(|e| e.is_finite() && *e > 0.0);
        dofs.push(Dof {
            name: j.name.clone(),
            lower: lo,
            upper: hi,
            closing_velocity: 0.0,
            stiffness: 0.0,
            effort,
        });
    }
    Ok((dofs, dof_of_joint))
}

/// Joint `start`'s coupling to the DOFs, composing mimic and sidecar chains.
fn coupling_of(
    robot: &urdf_rs::Robot,
    path: &Path,
    spec: &KinematicSpec,
    (tree, sj, dof_of_joint): (&Tree, &SpecJoints, &HashMap<usize, usize>),
    start: usize,
) -> Result<Coupling, HandError> {
    let (mut mult, mut off, mut cur) = (1.0, 0.0, start);
    for _ in 0..=robot.joints.len() {
        if let Some(&d) = dof_of_joint.get(&cur) {
            return Ok(Coupling { terms: vec![(d, mult)], offset: off });
        }
        let j = &robot.joints[cur];
        if let Some(&v) = sj.held.get(&cur) {
            return Ok(Coupling { terms: Vec::new(), offset: off + mult * v });
        }
        let (target, a, b) = if let Some(&(f, m, o)) = sj.extra.get(&cur) {
            (f, m, o)
        } else if let Some(m) = &j.mimic {
            let target = *tree.joint_names.get(m.joint.as_str()).ok_or_else(|| {
                HandError::element(
                    path,
                    format!("joint {:?}", j.name),
                    format!("mimic refers to unknown joint {:?}", m.joint),
                )
            })?;
            (target, m.multiplier.unwrap_or(1.0), m.offset.unwrap_or(0.0))
        } else if spec.dofs.is_some() && j.joint_type != urdf_rs::JointType::Fixed {
            return Err(HandError::element(
                path,
                format!("joint {:?}", j.name),
                "the sidecar disagrees with the URDF: this movable joint is neither a DOF nor coupled to one",
            ));
        } else {
            return Ok(Coupling::default());
        };
        off += mult * b;
        mult *= a;
        cur = target;
    }
    Err(HandError::element(
        path,
        format!("joint {:?}", robot.joints[start].name),
        "mimic joints form a cycle",
    ))
}

/// The links with their geometry (meshes and hulls when `opts.meshes`) and inertia.
fn links(
    robot: &urdf_rs::Robot,
    path: &Path,
    opts: &UrdfOptions,
    tree: &Tree,
) -> Result<Vec<Link>, HandError> {
    let new_index: HashMap<usize, usize> = tree.order.iter().enumerate().map(|(n, &o)| (o, n)).collect();
    let mut cache = MeshCache::default();
    let mut links: Vec<Link> = Vec::with_capacity(robot.links.len());
    for (li, l) in robot.links.iter().enumerate() {
        let mut visuals = Vec::new();
        let mut collisions = Vec::new();
        for v in &l.visual {
            if let Some(s) = shape(&v.geometry, path, &l.name, opts.meshes.then_some(&mut cache))? {
                let origin = pose(&v.origin, path, || format!("link {:?} visual", l.name))?;
                visuals.push(Geometry { origin, shape: s });
            }
        }
        for c in &l.collision {
            if let Some(s) = shape(&c.geometry, path, &l.name, opts.meshes.then_some(&mut cache))? {
                let origin = pose(&c.origin, path, || format!("link {:?} collision", l.name))?;
                collisions.push(Geometry { origin, shape: s });
            }
        }
        let convex = if opts.meshes {
            collisions.iter().map(|g| convex_hull_points(g, path, &l.name)).collect::<Result<Vec<_>, _>>()?
        } else {
            Vec::new()
        };
        let (mass, center_of_mass) = inertial(&l.inertial, path, &l.name)?;
        links.push(Link {
            name: l.name.clone(),
            parent_joint: tree.parent_of[li].map(|j| new_index[&j]),
            visuals,
            collisions,
            convex,
            mass,
            center_of_mass,
        });
    }
    Ok(links)
}

/// Builds a hand from a parsed URDF robot, phase by phase: the tree, the sidecar's joints, the
/// actuated DOFs, the links, then the joints in tree order with their couplings.
pub fn from_robot(
    robot: &urdf_rs::Robot,
    path: &Path,
    opts: &UrdfOptions,
    spec: &KinematicSpec,
) -> Result<Hand, HandError> {
    let tree = tree(robot, path)?;
    let sj = spec_joints(robot, path, spec, &tree)?;
    let (dofs, dof_of_joint) = actuated(robot, path, spec, &tree, &sj)?;
    let links = links(robot, path, opts, &tree)?;
    let mut joints = Vec::with_capacity(tree.order.len());
    for &ji in &tree.order {
        let j = &robot.joints[ji];
        let k = kind(j, path)?;
        let axis = Vector3::new(j.axis.xyz[0], j.axis.xyz[1], j.axis.xyz[2]);
        if k != JointKind::Fixed && (axis.norm().is_nan() || axis.norm() <= 1e-12) {
            return Err(HandError::element(path, format!("joint {:?}", j.name), "axis has zero length"));
        }
        let axis = if axis.norm() > 1e-12 { Unit::new_normalize(axis) } else { Vector3::x_axis() };
        let (lower, upper) = match k {
            JointKind::Continuous => (f64::NEG_INFINITY, f64::INFINITY),
            JointKind::Fixed => (0.0, 0.0),
            _ => (j.limit.lower, j.limit.upper),
        };
        let coupling = if k == JointKind::Fixed {
            Coupling::default()
        } else {
            coupling_of(robot, path, spec, (&tree, &sj, &dof_of_joint), ji)?
        };
        joints.push(Joint {
            name: j.name.clone(),
            kind: k,
            parent: tree.link_ix[j.parent.link.as_str()],
            child: tree.link_ix[j.child.link.as_str()],
            origin: pose(&j.origin, path, || format!("joint {:?}", j.name))?,
            axis,
            lower,
            upper,
            coupling,
        });
    }
    Ok(Hand {
        sidecar: None,
        name: robot.name.clone(),
        side: Side::None,
        source: path.to_path_buf(),
        links,
        joints,
        root: tree.root,
        dofs,
        fingers: Vec::new(),
        palm: Isometry3::identity(),
        palm_link: tree.root,
        approach: Vector3::z(),
        palm_center: [0.0; 3],
        preshapes: Vec::new(),
        material: "rubber".into(),
        derived: Vec::new(),
    })
}
