//! The rapier world of one check: the free object and the hand fixed at the palm pose.
//!
//! In: the object's prepared shapes and mass properties, optionally the hand at its grasp
//! (DOFs, θ_ref, friction) and the [`Settings`]. Out: a [`World`] ready to step, in the object
//! frame (the object starts at the identity).
//!
//! The hand is one reduced-coordinate multibody rooted at a fixed body (the root link at
//! `palm_pose · palm⁻¹`). A joint no DOF moves (fixed, or held) merges its child into the
//! parent's body. Each DOF drives its first joint through a force-based position motor of
//! stiffness K/m² and damping K·`damping_time`/m² toward `m·θ_ref + offset` (m: the coupling
//! multiplier; the DOF's own stiffness K and θ_ref), its force capped by the DOF's effort limit;
//! the DOF's other joints follow through rapier's multibody DOF couplings, rapier's form of
//! MuJoCo's joint equalities. Links carry their described masses (bodies lighter than
//! [`MIN_BODY_MASS`] are made that heavy with gravity scaled down to their real weight); hand
//! and object collide with each other only.

use crate::ValidateError;
use crate::object::ObjectBody;
use nalgebra::{Isometry3, Point3, UnitQuaternion, Vector3};
use rapier3d_f64::prelude::*;
use semgrasp_core::grasp::hand::kinematics::{joint_motion, link_poses};
use semgrasp_core::grasp::hand::{Hand, JointKind, servo};
use semgrasp_core::grasp::sim::convert;

/// The lightest dynamic hand body (kg); see the module docs.
pub const MIN_BODY_MASS: f64 = 0.005;

/// Solver settings (`docs/validation.md`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Settings {
    /// Time step (s).
    pub dt: f64,
    /// Solver iterations (substeps) per step.
    pub iterations: usize,
    /// Projected Gauss–Seidel passes per solver iteration (`docs/validation.md`: a gripper's
    /// squeeze needs them to converge).
    pub pgs_iterations: usize,
    /// Motor damping as a time constant (s): D = K × this.
    pub damping_time: f64,
    /// rapier's length unit (m): its tolerances scale with it.
    pub length_unit: f64,
    /// Before each test the servos close on the object held fixed for this long (s).
    pub settle: f64,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            dt: 1.0 / 500.0,
            iterations: 8,
            pgs_iterations: 8,
            damping_time: servo::DAMPING_SECONDS,
            length_unit: 0.1,
            settle: 0.2,
        }
    }
}

/// The hand at its grasp.
#[derive(Debug, Clone, Copy)]
pub struct HandAt<'a> {
    /// The hand.
    pub hand: &'a Hand,
    /// Palm pose (object frame).
    pub palm_pose: Isometry3<f64>,
    /// DOF values at the grasp.
    pub dofs: &'a [f64],
    /// The impedance references the DOFs are driven to.
    pub theta_ref: &'a [f64],
    /// Friction coefficient of the hand's links on the object.
    pub friction: f64,
}

/// A world to step.
pub struct World {
    /// rapier's state.
    pub physics: PhysicsWorld,
    /// The object's body.
    pub object: RigidBodyHandle,
}

const HAND: Group = Group::GROUP_1;
const OBJECT: Group = Group::GROUP_2;

fn pose(iso: &Isometry3<f64>) -> Pose {
    convert::pose(iso)
}

/// The rotation taking rapier's joint axis (local x) onto `axis`.
fn align(axis: &Vector3<f64>) -> Isometry3<f64> {
    let r = UnitQuaternion::rotation_between(&Vector3::x(), axis)
        .unwrap_or_else(|| UnitQuaternion::from_axis_angle(&Vector3::z_axis(), std::f64::consts::PI));
    Isometry3::from_parts(nalgebra::Translation3::identity(), r)
}

fn hull(points: &[Point3<f64>], offset: &Isometry3<f64>) -> Option<SharedShape> {
    let pts: Vec<Vector> = points.iter().map(|p| convert::point(&(offset * p))).collect();
    SharedShape::convex_hull(&pts)
}

/// The collision shapes of a check, built once for all its runs: the object's (pieces or
/// mesh, object frame) and each hand link's hulls (link frame).
pub struct Shapes {
    object: Vec<SharedShape>,
    links: Vec<Vec<SharedShape>>,
}

impl Shapes {
    /// The shapes of `object` and, if given, `hand`.
    pub fn new(object: &ObjectBody, hand: Option<&Hand>) -> Result<Shapes, ValidateError> {
        let mut shapes = Vec::new();
        if let Some((v, t)) = &object.mesh {
            let v: Vec<Vector> = v.iter().map(convert::point).collect();
            shapes.push(
                SharedShape::trimesh(v, t.clone())
                    .map_err(|e| ValidateError::Input(format!("the object mesh: {e}")))?,
            );
        } else {
            for piece in &object.pieces {
                shapes.push(hull(piece, &Isometry3::identity()).ok_or_else(|| {
                    ValidateError::Input("a convex piece of the object is degenerate".into())
                })?);
            }
        }
        let links = hand.map_or_else(Vec::new, |h| {
            h.links
                .iter()
                .map(|l| l.convex.iter().filter_map(|pts| hull(pts, &Isometry3::identity())).collect())
                .collect()
        });
        Ok(Shapes { object: shapes, links })
    }
}

/// A collider of no mass (the bodies carry their mass properties).
fn collider(shape: SharedShape, friction: f64, groups: InteractionGroups) -> ColliderBuilder {
    ColliderBuilder::new(shape)
        .mass_properties(MassProperties::new(Vector::ZERO, 0.0, Vector::ZERO))
        .friction(friction)
        .friction_combine_rule(CoefficientCombineRule::Min)
        .restitution(0.0)
        .collision_groups(groups)
}

/// Builds the world: the object alone, or with the hand.
pub fn build(
    object: &ObjectBody,
    hand: Option<&HandAt>,
    gravity: &Vector3<f64>,
    s: &Settings,
) -> Result<World, ValidateError> {
    build_with(&Shapes::new(object, hand.map(|h| h.hand))?, object, hand, gravity, s)
}

/// [`build`] with shapes made beforehand (by [`Shapes::new`] for the same object and hand).
pub fn build_with(
    shapes: &Shapes,
    object: &ObjectBody,
    hand: Option<&HandAt>,
    gravity: &Vector3<f64>,
    s: &Settings,
) -> Result<World, ValidateError> {
    let mut physics = PhysicsWorld::new();
    physics.gravity = convert::vec(gravity);
    let ip = &mut physics.integration_parameters;
    ip.dt = s.dt;
    ip.num_solver_iterations = s.iterations;
    ip.num_internal_pgs_iterations = s.pgs_iterations;
    ip.length_unit = s.length_unit;
    ip.friction_model = FrictionModel::Coulomb;
    // No continuous collision detection: the bodies move little per step, and rapier's sweep of a
    // fast body recomputes its shapes' mass properties every step.
    ip.max_ccd_substeps = 0;
    let friction = hand.map_or(0.5, |h| h.friction);
    let inertia = &object.inertia;
    let m = parry3d_f64::math::Matrix::from_cols(
        Vector::new(inertia[(0, 0)], inertia[(1, 0)], inertia[(2, 0)]),
        Vector::new(inertia[(0, 1)], inertia[(1, 1)], inertia[(2, 1)]),
        Vector::new(inertia[(0, 2)], inertia[(1, 2)], inertia[(2, 2)]),
    );
    let props = MassProperties::with_inertia_matrix(convert::point(&object.center_of_mass), object.mass, m);
    let body = RigidBodyBuilder::dynamic().additional_mass_properties(props).can_sleep(false).build();
    let obj = physics.bodies.insert(body);
    for shape in &shapes.object {
        let c =
            collider(shape.clone(), friction, InteractionGroups::new(OBJECT, HAND, InteractionTestMode::And));
        physics.colliders.insert_with_parent(c.build(), obj, &mut physics.bodies);
    }
    if let Some(h) = hand {
        add_hand(&mut physics, shapes, h, s)?;
    }
    Ok(World { physics, object: obj })
}

/// A link's place: its body and its frame in that body's frame.
#[derive(Clone, Copy)]
struct Place {
    body: RigidBodyHandle,
    offset: Isometry3<f64>,
}

fn add_hand(
    physics: &mut PhysicsWorld,
    shapes: &Shapes,
    h: &HandAt,
    s: &Settings,
) -> Result<(), ValidateError> {
    let hand = h.hand;
    let n = hand.dofs.len();
    if h.dofs.len() != n || h.theta_ref.len() != n {
        return Err(ValidateError::Input(format!(
            "hand {} has {n} DOFs; the grasp gives {} values and {} references",
            hand.name,
            h.dofs.len(),
            h.theta_ref.len()
        )));
    }
    let root = h.palm_pose * hand.palm.inverse();
    let poses = link_poses(hand, h.dofs);
    let mut place: Vec<Option<Place>> = vec![None; hand.links.len()];
    let base = physics.bodies.insert(RigidBodyBuilder::fixed().pose(pose(&root)).build());
    place[hand.root] = Some(Place { body: base, offset: Isometry3::identity() });
    // Bodies first (so every link knows its body), then the joints between them.
    let mut moving = Vec::new();
    for (ji, j) in hand.joints.iter().enumerate() {
        let parent = place[j.parent]
            .ok_or_else(|| ValidateError::Input(format!("joint {} comes before its parent link", j.name)))?;
        if j.moves() {
            let b = RigidBodyBuilder::dynamic().pose(pose(&(root * poses[j.child]))).can_sleep(false).build();
            place[j.child] = Some(Place { body: physics.bodies.insert(b), offset: Isometry3::identity() });
            moving.push(ji);
        } else {
            let offset = parent.offset * j.origin * joint_motion(j, j.coupling.value(h.dofs));
            place[j.child] = Some(Place { body: parent.body, offset });
        }
    }
    // Colliders and mass per body.
    // Per body: mass, first moment, collision hull points (body frame).
    type Load = (f64, Vector3<f64>, Vec<Point3<f64>>);
    let mut mass: std::collections::HashMap<RigidBodyHandle, Load> = std::collections::HashMap::new();
    for (l, link) in hand.links.iter().enumerate() {
        let Some(p) = place[l] else { continue };
        for shape in shapes.links.get(l).into_iter().flatten() {
            let c = collider(
                shape.clone(),
                h.friction,
                InteractionGroups::new(HAND, OBJECT, InteractionTestMode::And),
            )
            .position(pose(&p.offset));
            physics.colliders.insert_with_parent(c.build(), p.body, &mut physics.bodies);
        }
        let e = mass.entry(p.body).or_insert((0.0, Vector3::zeros(), Vec::new()));
        e.0 += link.mass;
        e.1 += (p.offset * link.center_of_mass).coords * link.mass;
        e.2.extend(link.convex.iter().flatten().map(|q| p.offset * q));
    }
    for (body, (m, moment, pts)) in mass {
        let Some(rb) = physics.bodies.get_mut(body) else { continue };
        if !rb.is_dynamic() {
            continue;
        }
        let com = if m > 0.0 { moment / m } else { Vector3::zeros() };
        let used = m.max(MIN_BODY_MASS);
        // A solid box over the body's hull points, about the centre of mass.
        let (lo, hi) = pts
            .iter()
            .fold((Vector3::repeat(f64::INFINITY), Vector3::repeat(f64::NEG_INFINITY)), |(lo, hi), p| {
                (lo.inf(&p.coords), hi.sup(&p.coords))
            });
        let e = if pts.is_empty() { Vector3::repeat(0.01) } else { (hi - lo).map(|v| v.max(1e-3)) };
        let principal =
            Vector::new(e.y * e.y + e.z * e.z, e.x * e.x + e.z * e.z, e.x * e.x + e.y * e.y) * (used / 12.0);
        rb.set_additional_mass_properties(MassProperties::new(convert::vec(&com), used, principal), false);
        rb.set_gravity_scale(m / used, false);
    }
    add_joints(physics, h, &place, &moving, base, s)
}

/// Groups of moving joints that must share a multibody: a subtree hanging from the fixed root,
/// merged with every subtree a DOF coupling reaches. Returns each joint's group (by position in
/// `moving`).
fn groups(hand: &Hand, place: &[Option<Place>], moving: &[usize], base: RigidBodyHandle) -> Vec<usize> {
    let mut parent: Vec<usize> = (0..moving.len()).collect();
    fn find(p: &mut [usize], mut i: usize) -> usize {
        while p[i] != i {
            p[i] = p[p[i]];
            i = p[i];
        }
        i
    }
    // The joint that made each body.
    let mut maker: std::collections::HashMap<RigidBodyHandle, usize> = std::collections::HashMap::new();
    for (i, &ji) in moving.iter().enumerate() {
        let j = &hand.joints[ji];
        if let Some(pc) = place[j.child] {
            maker.insert(pc.body, i);
        }
        if let Some(pp) = place[j.parent]
            && pp.body != base
            && let Some(&m) = maker.get(&pp.body)
        {
            let (a, b) = (find(&mut parent, i), find(&mut parent, m));
            parent[a] = b;
        }
    }
    let mut by_dof: std::collections::HashMap<usize, usize> = std::collections::HashMap::new();
    for (i, &ji) in moving.iter().enumerate() {
        for &(k, _) in &hand.joints[ji].coupling.terms {
            if let Some(&other) = by_dof.get(&k) {
                let (a, b) = (find(&mut parent, i), find(&mut parent, other));
                parent[a] = b;
            } else {
                by_dof.insert(k, i);
            }
        }
    }
    (0..moving.len()).map(|i| find(&mut parent, i)).collect()
}

fn add_joints(
    physics: &mut PhysicsWorld,
    h: &HandAt,
    place: &[Option<Place>],
    moving: &[usize],
    base: RigidBodyHandle,
    s: &Settings,
) -> Result<(), ValidateError> {
    let hand = h.hand;
    // One multibody per group, each rooted at its own fixed anchor at the root's pose: rapier's
    // cost per step grows with the cube of a multibody's DOFs, and a hand's fingers are
    // independent chains.
    let group = groups(hand, place, moving, base);
    let root_pose = physics.bodies.get(base).map(|b| *b.position()).unwrap_or_default();
    let mut anchors: std::collections::HashMap<usize, RigidBodyHandle> = std::collections::HashMap::new();
    // The first joint each DOF drives carries its motor.
    let mut primary: Vec<Option<(usize, f64, f64)>> = vec![None; hand.dofs.len()];
    let mut handles = Vec::new();
    for (i, &ji) in moving.iter().enumerate() {
        let j = &hand.joints[ji];
        let [(k, m)] = j.coupling.terms[..] else {
            return Err(ValidateError::Input(format!(
                "joint {} follows {} DOFs; the physics check couples a joint to one DOF",
                j.name,
                j.coupling.terms.len()
            )));
        };
        let (Some(pp), Some(pc)) = (place[j.parent], place[j.child]) else { continue };
        let (locked, axis, spatial) = match j.kind {
            JointKind::Prismatic => (JointAxesMask::LOCKED_PRISMATIC_AXES, JointAxis::LinX, 0),
            _ => (JointAxesMask::LOCKED_REVOLUTE_AXES, JointAxis::AngX, 3),
        };
        let a = align(&j.axis.into_inner());
        let mut b = GenericJointBuilder::new(locked)
            .local_frame1(pose(&(pp.offset * j.origin * a)))
            .local_frame2(pose(&a));
        // Limits on the DOF's first joint only: a joint that follows it through a coupling is
        // where the coupling puts it (a mimic's own URDF limits can exclude the coupled values,
        // as the Robotiq's inner fingers' [0, 0.88] for a multiplier of −1 do).
        if primary[k].is_none() && j.lower.is_finite() && j.upper.is_finite() && j.lower < j.upper {
            b = b.limits(axis, [j.lower, j.upper]);
        }
        let dof = &hand.dofs[k];
        if primary[k].is_none() {
            let (kp, target) = (dof.stiffness / (m * m), m * h.theta_ref[k] + j.coupling.offset);
            b = b.motor_model(axis, MotorModel::ForceBased).motor_position(
                axis,
                target,
                kp,
                kp * s.damping_time,
            );
            if let Some(e) = dof.effort {
                b = b.motor_max_force(axis, e / m.abs());
            }
            primary[k] = Some((ji, m, j.coupling.offset));
        }
        let parent_body = if pp.body == base {
            *anchors
                .entry(group[i])
                .or_insert_with(|| physics.bodies.insert(RigidBodyBuilder::fixed().pose(root_pose).build()))
        } else {
            pp.body
        };
        let handle = physics
            .multibody_joints
            .insert(parent_body, pc.body, b.build(), true)
            .ok_or_else(|| ValidateError::Input(format!("joint {} closes a loop in the hand", j.name)))?;
        handles.push((ji, handle, spatial));
    }
    // Start every joint at its grasp value, then the couplings.
    for &(ji, handle, _) in &handles {
        let q = hand.joints[ji].coupling.value(h.dofs);
        if let Some((mb, link)) = physics.multibody_joints.get_mut(handle)
            && let Some(l) = mb.link_mut(link)
        {
            l.joint.apply_displacement(&[q]);
        }
    }
    for &(ji, handle, spatial) in &handles {
        let j = &hand.joints[ji];
        let [(k, m)] = j.coupling.terms[..] else { continue };
        let Some((pj, pm, poff)) = primary[k] else { continue };
        if pj == ji {
            continue;
        }
        let Some(&(_, ph, pspatial)) = handles.iter().find(|(i, _, _)| *i == pj) else { continue };
        let Some((_, plink)) = physics.multibody_joints.get(ph) else { continue };
        let Some((mb, link)) = physics.multibody_joints.get_mut(handle) else { continue };
        let coeff = m / pm;
        mb.add_dof_coupling(MultibodyDofCoupling {
            link1: plink,
            dof1: 0,
            axis1: pspatial,
            link2: link,
            dof2: 0,
            axis2: spatial,
            coeff,
            offset: j.coupling.offset - coeff * poff,
        });
    }
    // Every joint's armature (reflected rotor inertia), as the MJCF export gives it.
    for &(ji, handle, _) in &handles {
        let [(k, m)] = hand.joints[ji].coupling.terms[..] else { continue };
        let armature = servo::armature(hand.dofs[k].stiffness / (m * m), s.dt);
        if let Some((mb, link)) = physics.multibody_joints.get_mut(handle)
            && let Some(id) = mb.link(link).map(|l| l.assembly_id())
            && let Some(a) = mb.armature_mut().get_mut(id)
        {
            *a += armature;
        }
    }
    for &(_, handle, _) in &handles {
        if let Some((mb, _)) = physics.multibody_joints.get_mut(handle) {
            mb.set_self_contacts_enabled(false);
            mb.forward_kinematics(&physics.bodies, true);
            mb.update_rigid_bodies(&mut physics.bodies, false);
        }
    }
    Ok(())
}
