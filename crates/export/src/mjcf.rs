//! A grasp as a MuJoCo scene (MJCF XML) that `mujoco.MjModel.from_xml_string` loads as is.
//!
//! In: an [`ExportObject`], one [`ExportGrasp`], the gravity. Out: the XML text. The hand is a
//! body tree welded to the world at the grasp's root pose (`palm_pose · palm⁻¹`), one body per
//! link (named after it) placed at its joint's origin, one hinge or slide joint per movable
//! joint (named after it), its collision shapes as geoms (boxes, spheres, cylinders and
//! capsules as such; meshes as their convex hulls, which is what MuJoCo collides) and its visual
//! meshes as geoms that are drawn and never collide; coupled
//! joints follow their DOF's lead joint by joint equalities; every DOF is a position actuator
//! on its lead joint with the hand's stiffness K (and the effort limit as its force range).
//! The object is a free body of its convex pieces with its mass properties. The keyframe
//! `grasp` holds the grasp's joint values and, as actuator targets, θ_ref (`docs/formats.md`).

use crate::{ExportError, ExportGrasp, ExportObject};
use nalgebra::{Isometry3, Point3, Vector3};
use semgrasp_core::grasp::hand::{Hand, JointKind, Shape, servo};
use std::fmt::Write;

/// The torsional friction radius (m) of every geom (MuJoCo `condim` 4): the planner's
/// soft-finger radius.
pub const TORSIONAL_RADIUS: f64 = 0.005;
/// The mass (kg) given to a link its description gives none, so that MuJoCo moves it.
pub const MIN_LINK_MASS: f64 = 1e-3;
/// The scene's time step (s).
pub const TIMESTEP: f64 = 0.002;
/// The equalities' `solref` time constant (s): 2 × [`TIMESTEP`], the stiffest MuJoCo keeps
/// stable, so that a coupled finger follows its lead joint under the grip's load (the default
/// 0.02 s lets a four-bar's far finger lag by tenths of a radian).
pub const EQUALITY_TIME: f64 = 2.0 * TIMESTEP;

/// The attributes of every joint equality (see [`EQUALITY_TIME`]; `solimp` as MuJoCo
/// Menagerie's Robotiq 2F-85 gives its linkage).
fn equality_attributes() -> String {
    format!(r#"solref="{EQUALITY_TIME} 1" solimp="0.95 0.99 0.001""#)
}

/// Numbers as Rust prints them: the shortest text that reads back to the same `f64`.
fn nums(v: impl IntoIterator<Item = f64>) -> String {
    v.into_iter().map(|x| format!("{x}")).collect::<Vec<_>>().join(" ")
}

fn esc(s: &str) -> String {
    s.replace('&', "&amp;").replace('"', "&quot;").replace('<', "&lt;").replace('>', "&gt;")
}

fn placement(p: &Isometry3<f64>) -> String {
    let (t, q) = (p.translation.vector, p.rotation.quaternion());
    format!(r#"pos="{}" quat="{}""#, nums([t.x, t.y, t.z]), nums([q.w, q.i, q.j, q.k]))
}

/// A DOF's lead joint: the joint of the DOF's name that follows it alone, else the first such
/// joint; with its multiplier and offset (joint = offset + multiplier · DOF).
fn leads(hand: &Hand) -> Vec<Option<(usize, f64, f64)>> {
    (0..hand.dofs.len())
        .map(|k| {
            let alone = |j: &&semgrasp_core::grasp::hand::Joint| {
                j.kind != JointKind::Fixed && j.coupling.terms.len() == 1 && j.coupling.terms[0].0 == k
            };
            let named = hand.joints.iter().filter(alone).find(|j| j.name == hand.dofs[k].name);
            let first = hand.joints.iter().find(alone);
            named.or(first).and_then(|j| {
                let i = hand.joint_index(&j.name)?;
                Some((i, j.coupling.terms[0].1, j.coupling.offset))
            })
        })
        .collect()
}

/// A solid box's diagonal inertia about its centre for the link's convex points' extent.
fn box_inertia(mass: f64, points: &[Point3<f64>]) -> [f64; 3] {
    let (mut lo, mut hi) = (Vector3::repeat(f64::INFINITY), Vector3::repeat(f64::NEG_INFINITY));
    for p in points {
        lo = lo.inf(&p.coords);
        hi = hi.sup(&p.coords);
    }
    let e = if points.is_empty() { Vector3::repeat(0.01) } else { hi - lo };
    let i = |a: f64, b: f64| (mass / 12.0 * (a * a + b * b)).max(1e-9);
    [i(e.y, e.z), i(e.x, e.z), i(e.x, e.y)]
}

struct Writer<'a> {
    hand: &'a Hand,
    grasp: &'a ExportGrasp<'a>,
    assets: String,
    bodies: String,
    qpos: Vec<f64>,
    friction: String,
    /// Each DOF's lead joint ([`leads`]).
    leads: Vec<Option<(usize, f64, f64)>>,
}

impl Writer<'_> {
    fn geoms(&mut self, link: usize, indent: &str) {
        let hand = self.hand;
        let l = &hand.links[link];
        for (i, g) in l.collisions.iter().enumerate() {
            let common = format!(r#"contype="1" conaffinity="2" friction="{}""#, self.friction);
            let at = placement(&g.origin);
            let name = esc(&format!("{}_{i}", l.name));
            let line = match &g.shape {
                Shape::Box { half_extents: h } => {
                    format!(
                        r#"<geom name="{name}" type="box" size="{}" {at} {common}/>"#,
                        nums([h.x, h.y, h.z])
                    )
                }
                Shape::Sphere { radius } => {
                    format!(r#"<geom name="{name}" type="sphere" size="{radius}" {at} {common}/>"#)
                }
                Shape::Cylinder { radius, half_height } => {
                    format!(
                        r#"<geom name="{name}" type="cylinder" size="{radius} {half_height}" {at} {common}/>"#
                    )
                }
                Shape::Capsule { radius, half_height } => {
                    format!(
                        r#"<geom name="{name}" type="capsule" size="{radius} {half_height}" {at} {common}/>"#
                    )
                }
                Shape::Mesh { .. } => {
                    // The convex hull (link frame) MuJoCo would collide anyway.
                    let Some(hull) = l.convex.get(i).filter(|h| h.len() >= 4) else { continue };
                    let v = nums(hull.iter().flat_map(|p| [p.x, p.y, p.z]));
                    writeln!(self.assets, r#"    <mesh name="{name}" vertex="{v}" inertia="shell"/>"#).ok();
                    format!(r#"<geom name="{name}" type="mesh" mesh="{name}" {common}/>"#)
                }
            };
            writeln!(self.bodies, "{indent}{line}").ok();
        }
        // The link's own meshes, drawn (group 1) and never collided.
        for (i, g) in l.visuals.iter().enumerate() {
            let Shape::Mesh { mesh, .. } = &g.shape else { continue };
            if mesh.triangles.is_empty() {
                continue;
            }
            let name = esc(&format!("{}_visual_{i}", l.name));
            let v = nums(mesh.positions.iter().flat_map(|p| [p.x, p.y, p.z]));
            let f = mesh.triangles.iter().flatten().map(ToString::to_string).collect::<Vec<_>>().join(" ");
            writeln!(self.assets, r#"    <mesh name="{name}" vertex="{v}" face="{f}" inertia="shell"/>"#)
                .ok();
            writeln!(
                self.bodies,
                r#"{indent}<geom name="{name}" type="mesh" mesh="{name}" {} contype="0" conaffinity="0" group="1"/>"#,
                placement(&g.origin)
            )
            .ok();
        }
    }

    fn body(&mut self, link: usize, pose: &Isometry3<f64>, depth: usize) {
        let indent = "  ".repeat(depth + 2);
        let hand = self.hand;
        let l = &hand.links[link];
        writeln!(self.bodies, r#"{indent}<body name="{}" {}>"#, esc(&l.name), placement(pose)).ok();
        let inner = format!("{indent}  ");
        if let Some((ji, j)) =
            l.parent_joint.map(|j| (j, &hand.joints[j])).filter(|(_, j)| j.kind != JointKind::Fixed)
        {
            let kind = if j.kind == JointKind::Prismatic { "slide" } else { "hinge" };
            // A joint that follows its DOF's lead joint has no range of its own: the equality
            // places it, and a mimic's own URDF limits can exclude the coupled values (the
            // Robotiq's inner fingers' [0, 0.88] for a multiplier of −1), where MuJoCo's limit
            // would fight the coupling and open the grip.
            let follower =
                matches!(j.coupling.terms.as_slice(), [(k, _)] if self.leads[*k].map(|l| l.0) != Some(ji));
            let range = match j.kind {
                JointKind::Continuous => String::new(),
                _ if follower => String::new(),
                _ => format!(r#" range="{}""#, nums([j.lower.min(j.upper), j.upper.max(j.lower)])),
            };
            let stiffness = match j.coupling.terms.as_slice() {
                [(k, m)] => hand.dofs[*k].stiffness / (m * m),
                _ => 0.0,
            };
            // The physics check's servo (`docs/validation.md`).
            let damping = servo::DAMPING_SECONDS * stiffness;
            let armature = servo::armature(stiffness, TIMESTEP);
            let a = j.axis.into_inner();
            writeln!(
                self.bodies,
                r#"{inner}<joint name="{}" type="{kind}" axis="{}"{range} damping="{damping}" armature="{armature}"/>"#,
                esc(&j.name),
                nums([a.x, a.y, a.z])
            )
            .ok();
            self.qpos.push(j.coupling.value(self.grasp.dofs));
        }
        let mass = if l.mass > 0.0 { l.mass } else { MIN_LINK_MASS };
        let points: Vec<Point3<f64>> = l.convex.iter().flatten().copied().collect();
        let c = l.center_of_mass;
        writeln!(
            self.bodies,
            r#"{inner}<inertial pos="{}" mass="{mass}" diaginertia="{}"/>"#,
            nums([c.x, c.y, c.z]),
            nums(box_inertia(mass, &points))
        )
        .ok();
        self.geoms(link, &inner);
        for j in hand.joints.iter().filter(|j| j.parent == link) {
            self.body(j.child, &j.origin, depth + 1);
        }
        writeln!(self.bodies, "{indent}</body>").ok();
    }
}

/// The MJCF scene of `grasp` on `object` under `gravity` (object frame = MuJoCo's world).
pub fn scene(
    object: &ExportObject<'_>,
    grasp: &ExportGrasp<'_>,
    gravity: &Vector3<f64>,
) -> Result<String, ExportError> {
    grasp.check()?;
    let hand = grasp.hand;
    if !(object.mass.is_finite() && object.mass > 0.0) {
        return Err(ExportError::Input(format!(
            "the object's mass {} is not a positive number of kg",
            object.mass
        )));
    }
    if object.pieces.is_empty() {
        return Err(ExportError::Input("the object has no convex pieces".into()));
    }
    let friction = nums([grasp.friction, grasp.friction * TORSIONAL_RADIUS, 1e-4]);
    let leads = leads(hand);
    let mut w = Writer {
        hand,
        grasp,
        assets: String::new(),
        bodies: String::new(),
        qpos: Vec::new(),
        friction,
        leads,
    };
    w.body(hand.root, &grasp.root(), 0);
    // Couplings: every other movable joint follows its DOF's lead joint.
    let mut equality = String::new();
    let eq = equality_attributes();
    for (i, j) in hand.joints.iter().enumerate().filter(|(_, j)| j.kind != JointKind::Fixed) {
        match j.coupling.terms.as_slice() {
            [] => {
                writeln!(
                    equality,
                    r#"    <joint joint1="{}" polycoef="{} 0 0 0 0" {eq}/>"#,
                    esc(&j.name),
                    j.coupling.offset
                )
                .ok();
            }
            [(k, m)] => {
                let Some((lead, ml, cl)) = w.leads[*k] else { continue };
                if lead != i {
                    let c0 = j.coupling.offset - m * cl / ml;
                    writeln!(
                        equality,
                        r#"    <joint joint1="{}" joint2="{}" polycoef="{} 0 0 0" {eq}/>"#,
                        esc(&j.name),
                        esc(&hand.joints[lead].name),
                        nums([c0, m / ml])
                    )
                    .ok();
                }
            }
            _ => {
                return Err(ExportError::Unsupported(format!(
                    "joint {} of hand {} follows several DOFs, which MJCF joint equalities cannot say",
                    j.name, hand.name
                )));
            }
        }
    }
    let mut actuators = String::new();
    let mut ctrl = Vec::new();
    for (k, d) in hand.dofs.iter().enumerate() {
        let Some((lead, m, c)) = w.leads[k] else {
            return Err(ExportError::Unsupported(format!(
                "DOF {} of hand {} moves no joint on its own, so no actuator can drive it",
                d.name, hand.name
            )));
        };
        // The control range holds θ_ref, which lies beyond the joint's limit where the grip
        // presses harder than the limit's deflection gives (MuJoCo clamps a control to it).
        let target = c + m * grasp.theta_ref[k];
        let (a, b) = (c + m * d.lower, c + m * d.upper);
        let (a, b) = (a.min(b).min(target), a.max(b).max(target));
        let force = d
            .effort
            .map_or(String::new(), |e| format!(r#" forcerange="{}""#, nums([-e / m.abs(), e / m.abs()])));
        writeln!(
            actuators,
            r#"    <position name="{}" joint="{}" kp="{}" ctrlrange="{}"{force}/>"#,
            esc(&d.name),
            esc(&hand.joints[lead].name),
            d.stiffness / (m * m),
            nums([a, b])
        )
        .ok();
        ctrl.push(target);
    }
    let body = if hand.link_index("object").is_some() { "semgrasp_object" } else { "object" };
    let mut pieces = String::new();
    for (i, piece) in object.pieces.iter().enumerate().filter(|(_, p)| p.len() >= 4) {
        let v = nums(piece.iter().flat_map(|p| [p.x, p.y, p.z]));
        writeln!(w.assets, r#"    <mesh name="object_piece_{i}" vertex="{v}" inertia="shell"/>"#).ok();
        writeln!(
            pieces,
            r#"      <geom name="object_piece_{i}" type="mesh" mesh="object_piece_{i}" contype="2" conaffinity="1" friction="{}"/>"#,
            w.friction
        )
        .ok();
    }
    let (c, i) = (object.center_of_mass, object.inertia);
    let mut qpos = w.qpos;
    qpos.extend([0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0]);
    let mut out = String::new();
    writeln!(out, r#"<mujoco model="{}">"#, esc(&format!("semgrasp {} {}", object.name, hand.name))).ok();
    writeln!(
        out,
        "  <!-- semgrasp export: {} with {}, the object frame as the world (docs/formats.md) -->",
        esc(object.source),
        esc(&hand.name)
    )
    .ok();
    writeln!(out, r#"  <compiler angle="radian" autolimits="true"/>"#).ok();
    writeln!(
        out,
        r#"  <option timestep="{TIMESTEP}" gravity="{}" cone="elliptic" impratio="10" integrator="implicitfast"/>"#,
        nums([gravity.x, gravity.y, gravity.z])
    )
    .ok();
    writeln!(out, r#"  <default><geom condim="4"/></default>"#).ok();
    writeln!(out, "  <asset>\n{}  </asset>", w.assets).ok();
    writeln!(out, "  <worldbody>\n{}", w.bodies).ok();
    writeln!(out, r#"    <body name="{body}">"#).ok();
    writeln!(out, r#"      <freejoint name="{body}"/>"#).ok();
    writeln!(
        out,
        r#"      <inertial pos="{}" mass="{}" fullinertia="{}"/>"#,
        nums([c.x, c.y, c.z]),
        object.mass,
        nums([i[(0, 0)], i[(1, 1)], i[(2, 2)], i[(0, 1)], i[(0, 2)], i[(1, 2)]])
    )
    .ok();
    writeln!(out, "{pieces}    </body>\n  </worldbody>").ok();
    if !equality.is_empty() {
        writeln!(out, "  <equality>\n{equality}  </equality>").ok();
    }
    writeln!(out, "  <actuator>\n{actuators}  </actuator>").ok();
    writeln!(
        out,
        "  <keyframe>\n    <key name=\"grasp\" qpos=\"{}\" ctrl=\"{}\"/>\n  </keyframe>",
        nums(qpos),
        nums(ctrl)
    )
    .ok();
    writeln!(out, "</mujoco>").ok();
    Ok(out)
}
