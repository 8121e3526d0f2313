//! The hand as the simulation sees it: convex link pieces, reach bounds and finger groups.
//!
//! In: a [`Hand`]. Out: [`HandBody`]: one parry convex polyhedron per collision geometry (its
//! hull, in the link frame) with a bounding sphere; for every link, the movable joints on its
//! path with the link's reach from each (a bound on the distance from the joint's axis to any
//! point of the link, valid in every configuration: the sum of the joint-to-joint distances
//! down the chain plus the link's own radius); which DOFs move which links; the closing groups
//! (fingers that share a closing DOF close together); and the link pairs never checked against
//! each other (same finger, parent and child, or overlapping in the home pose or a preshape).

use super::SimError;
use super::climb::Graph;
use super::convert;
use super::distance::Piece;
use super::object::Sphere;
use crate::grasp::hand::kinematics::{joint_path, link_poses};
use crate::grasp::hand::{Hand, JointKind};
use nalgebra::{Isometry3, Point3};
use parry3d_f64::math::{Pose, Vector};
use parry3d_f64::shape::ConvexPolyhedron;

/// One convex collision piece of a link.
#[derive(Debug, Clone)]
pub struct LinkGeom {
    /// The link it belongs to.
    pub link: usize,
    /// Its convex hull in the link frame.
    pub shape: ConvexPolyhedron,
    /// The hull's vertices in the link frame.
    pub points: Vec<Point3<f64>>,
    /// Bounding sphere in the link frame.
    pub sphere: Sphere,
    /// The hull's vertex graph, for pieces with more than [`GRAPH_MIN`] vertices: supports
    /// by climbing instead of scanning.
    pub(super) graph: Option<Graph>,
}

/// Pieces with more vertices than this climb to their supports (fewer are scanned faster).
pub(super) const GRAPH_MIN: usize = 24;

/// The vertex graph [`LinkGeom::graph`] keeps for `shape`.
fn graph_of(shape: &ConvexPolyhedron) -> Option<Graph> {
    (shape.points().len() > GRAPH_MIN).then(|| Graph::of(shape))
}

impl LinkGeom {
    /// Its hull vertices with the link at `pose` (object frame, parry vectors).
    pub fn placed<'g>(&'g self, pose: &'g Isometry3<f64>) -> impl Iterator<Item = Vector> + 'g {
        self.points.iter().map(move |p| convert::point(&(pose * p)))
    }

    /// The piece for distance queries with the link at `pose` (`ppose` the same pose for
    /// parry), its vertices placed there in `world` ([`LinkGeom::placed`]).
    pub fn piece<'p>(&'p self, pose: &'p Isometry3<f64>, ppose: &'p Pose, world: &'p [Vector]) -> Piece<'p> {
        Piece { shape: &self.shape, points: &self.points, pose, ppose, world, graph: self.graph.as_ref() }
    }

    /// Its bounding sphere with the link at `pose`.
    pub fn sphere_at(&self, pose: &Isometry3<f64>) -> Sphere {
        Sphere { center: pose * self.sphere.center, radius: self.sphere.radius }
    }
}

/// Fingers that close together and the DOFs that close them.
#[derive(Debug, Clone, PartialEq)]
pub struct ClosingGroup {
    /// Finger indices (empty for a hand without fingers).
    pub fingers: Vec<usize>,
    /// DOFs with a closing velocity.
    pub dofs: Vec<usize>,
}

/// A hand ready for collision queries.
#[derive(Debug, Clone)]
pub struct HandBody {
    /// All convex pieces.
    pub geoms: Vec<LinkGeom>,
    /// Pieces per link.
    pub link_geoms: Vec<Vec<usize>>,
    /// Per link: its movable joints root first, each with the link's reach from it (m).
    pub reach: Vec<Vec<(usize, f64)>>,
    /// Per link: the DOFs that move it.
    pub link_dofs: Vec<Vec<usize>>,
    /// Per DOF: the links it moves.
    pub dof_links: Vec<Vec<usize>>,
    /// Per link: its finger.
    pub link_finger: Vec<Option<usize>>,
    /// Per DOF: the fingers whose links it moves (ascending).
    pub dof_fingers: Vec<Vec<usize>>,
    /// Closing groups.
    pub groups: Vec<ClosingGroup>,
    /// The same body with its detailed pieces replaced by proxies ([`super::proxy`]) that
    /// contain them: queries advance on it first and finish on this one. `None` when no piece
    /// has more than [`super::proxy::MIN_VERTICES`] vertices.
    pub proxy: Option<Box<HandBody>>,
    /// The hand's first finger pair on one closing DOF ([`pad_pair`]): the DOF and its two
    /// pads, whose contacts conform ([`super::pad`]) and which antipodal candidates straddle.
    pub pad_pair: Option<(usize, [usize; 2])>,
    ignore: Vec<bool>,
    n_links: usize,
}

impl HandBody {
    /// Builds the collision view of `hand`, its proxies through the default cache folder
    /// ([`super::proxy_cache`]).
    pub fn new(hand: &Hand) -> Result<HandBody, SimError> {
        Self::with_proxy_cache(hand, super::proxy_cache::default_dir().as_deref())
    }

    /// Builds the collision view of `hand`, its proxies cached in `cache` (`None`: built).
    pub fn with_proxy_cache(hand: &Hand, cache: Option<&std::path::Path>) -> Result<HandBody, SimError> {
        let n = hand.links.len();
        let mut geoms = Vec::new();
        let mut link_geoms = vec![Vec::new(); n];
        for (li, link) in hand.links.iter().enumerate() {
            for pts in &link.convex {
                let vs: Vec<_> = pts.iter().map(convert::point).collect();
                let shape = ConvexPolyhedron::from_convex_hull(&vs).ok_or_else(|| {
                    SimError::Input(format!(
                        "hand {}: link {:?} has a flat collision hull",
                        hand.name, link.name
                    ))
                })?;
                let points: Vec<Point3<f64>> = shape.points().iter().map(|&v| convert::to_point(v)).collect();
                let sphere = Sphere::around(points.iter());
                link_geoms[li].push(geoms.len());
                geoms.push(LinkGeom { link: li, graph: graph_of(&shape), shape, points, sphere });
            }
        }
        let mut q0 = vec![0.0; hand.dofs.len()];
        hand.clamp(&mut q0);
        let poses = link_poses(hand, &q0);
        let mut reach = Vec::with_capacity(n);
        let mut link_dofs = Vec::with_capacity(n);
        for li in 0..n {
            let path: Vec<usize> =
                joint_path(hand, li).into_iter().filter(|&j| hand.joints[j].moves()).collect();
            let origin = |j: usize| {
                let jt = &hand.joints[j];
                Point3::from((poses[jt.parent] * jt.origin).translation.vector)
            };
            let far = |o: Point3<f64>| {
                link_geoms[li]
                    .iter()
                    .flat_map(|&g: &usize| geoms[g].points.iter())
                    .map(|p| (poses[li] * p - o).norm())
                    .fold(0.0, f64::max)
            };
            let mut r = vec![0.0; path.len()];
            let mut acc = path.last().map_or(0.0, |&j| far(origin(j)));
            for k in (0..path.len()).rev() {
                let jt = &hand.joints[path[k]];
                if jt.kind == JointKind::Prismatic {
                    acc += jt.upper - jt.lower;
                }
                if k + 1 < path.len() {
                    acc += (origin(path[k + 1]) - origin(path[k])).norm();
                }
                r[k] = acc;
            }
            reach.push(path.iter().copied().zip(r).collect::<Vec<_>>());
            let mut dofs: Vec<usize> =
                path.iter().flat_map(|&j| hand.joints[j].coupling.terms.iter().map(|&(k, _)| k)).collect();
            dofs.sort_unstable();
            dofs.dedup();
            link_dofs.push(dofs);
        }
        let mut dof_links = vec![Vec::new(); hand.dofs.len()];
        for (li, ds) in link_dofs.iter().enumerate() {
            for &d in ds {
                dof_links[d].push(li);
            }
        }
        let mut link_finger = vec![None; n];
        for (fi, f) in hand.fingers.iter().enumerate() {
            for &l in &f.links {
                link_finger[l] = Some(fi);
            }
        }
        let dof_fingers = dof_links
            .iter()
            .map(|links| {
                let mut f: Vec<usize> = links.iter().filter_map(|&l| link_finger[l]).collect();
                f.sort_unstable();
                f.dedup();
                f
            })
            .collect();
        let groups = closing_groups(hand, &link_dofs);
        let mut body = HandBody {
            geoms,
            link_geoms,
            reach,
            link_dofs,
            dof_links,
            link_finger,
            dof_fingers,
            groups,
            proxy: None,
            pad_pair: None,
            ignore: vec![false; n * n],
            n_links: n,
        };
        body.ignore_pairs(hand, &q0);
        body.pad_pair = pad_pair(hand, &body);
        body.proxy = body.proxies(cache).map(Box::new);
        Ok(body)
    }

    /// This body with every piece of more than [`MIN_VERTICES`] vertices replaced by its proxy
    /// where one meets the tolerance with a third of the vertices or fewer (built, or read from
    /// the cache folder `cache`); `None` if no piece
    /// is replaced. The ignored pairs are this
    /// body's (the proxies are only queried where this body would be).
    ///
    /// [`MIN_VERTICES`]: super::proxy::MIN_VERTICES
    fn proxies(&self, cache: Option<&std::path::Path>) -> Option<HandBody> {
        let built = super::proxy_cache::proxies(&self.pieces(), cache);
        let mut geoms = self.geoms.clone();
        let mut replaced = false;
        for (g, pts) in geoms.iter_mut().zip(built) {
            let Some(pts) = pts else { continue };
            let vs: Vec<_> = pts.iter().map(convert::point).collect();
            let Some(shape) = ConvexPolyhedron::from_convex_hull(&vs) else { continue };
            let points: Vec<Point3<f64>> = shape.points().iter().map(|&v| convert::to_point(v)).collect();
            let sphere = Sphere::around(points.iter());
            *g = LinkGeom { link: g.link, graph: graph_of(&shape), shape, points, sphere };
            replaced = true;
        }
        replaced.then(|| HandBody { geoms, proxy: None, ..self.clone() })
    }

    /// Every piece's hull vertices (link frame), in piece order: what the proxies are built
    /// from ([`super::proxy_cache`]).
    pub fn pieces(&self) -> Vec<&[Point3<f64>]> {
        self.geoms.iter().map(|g| g.points.as_slice()).collect()
    }

    /// Whether links `a` and `b` are never checked against each other.
    pub fn ignored(&self, a: usize, b: usize) -> bool {
        self.ignore[a * self.n_links + b]
    }

    fn ignore_pairs(&mut self, hand: &Hand, q0: &[f64]) {
        let n = self.n_links;
        let set = |a: usize, b: usize, ig: &mut Vec<bool>| {
            ig[a * n + b] = true;
            ig[b * n + a] = true;
        };
        let mut ig = std::mem::take(&mut self.ignore);
        for a in 0..n {
            set(a, a, &mut ig);
            if let Some(j) = hand.links[a].parent_joint {
                set(a, hand.joints[j].parent, &mut ig);
            }
            for b in 0..n {
                if self.link_finger[a].is_some() && self.link_finger[a] == self.link_finger[b] {
                    set(a, b, &mut ig);
                }
            }
        }
        let mut configs = vec![q0.to_vec()];
        configs.extend(hand.preshapes.iter().map(|p| p.dofs.clone()));
        for q in configs {
            let poses = link_poses(hand, &q);
            for (ga, a) in self.geoms.iter().enumerate() {
                for b in &self.geoms[ga + 1..] {
                    if !ig[a.link * n + b.link] && overlap(a, &poses[a.link], b, &poses[b.link]) {
                        set(a.link, b.link, &mut ig);
                    }
                }
            }
        }
        self.ignore = ig;
    }
}

fn overlap(a: &LinkGeom, pa: &Isometry3<f64>, b: &LinkGeom, pb: &Isometry3<f64>) -> bool {
    let (ca, cb) = (pa * a.sphere.center, pb * b.sphere.center);
    if (ca - cb).norm() > a.sphere.radius + b.sphere.radius {
        return false;
    }
    parry3d_f64::query::intersection_test(&convert::pose(pa), &a.shape, &convert::pose(pb), &b.shape)
        .map_or(true, |i| i.intersecting)
}

/// Fingers sharing a closing DOF close together; a hand without fingers is one group.
fn closing_groups(hand: &Hand, link_dofs: &[Vec<usize>]) -> Vec<ClosingGroup> {
    let closing = |d: &usize| hand.dofs[*d].closing_velocity != 0.0;
    if hand.fingers.is_empty() {
        let dofs: Vec<usize> = (0..hand.dofs.len()).filter(closing).collect();
        return if dofs.is_empty() { Vec::new() } else { vec![ClosingGroup { fingers: Vec::new(), dofs }] };
    }
    let mut groups: Vec<ClosingGroup> = Vec::new();
    for (fi, f) in hand.fingers.iter().enumerate() {
        let mut dofs: Vec<usize> =
            f.links.iter().flat_map(|&l| link_dofs[l].iter().copied()).filter(closing).collect();
        dofs.sort_unstable();
        dofs.dedup();
        if dofs.is_empty() {
            continue;
        }
        let mut merged = ClosingGroup { fingers: vec![fi], dofs };
        groups.retain(|g| {
            if g.dofs.iter().any(|d| merged.dofs.contains(d)) {
                merged.fingers.extend(&g.fingers);
                merged.dofs.extend(&g.dofs);
                false
            } else {
                true
            }
        });
        merged.fingers.sort_unstable();
        merged.dofs.sort_unstable();
        merged.dofs.dedup();
        groups.push(merged);
    }
    groups.sort_by_key(|g| g.fingers[0]);
    groups
}

/// The closing DOF and the two pad links of the hand's first finger pair on one DOF: a DOF
/// with a closing velocity that moves links of two fingers; the pads are the last links of
/// those fingers that have collision pieces (the Franka's fingertips, the Robotiq's pads).
fn pad_pair(hand: &Hand, body: &HandBody) -> Option<(usize, [usize; 2])> {
    (0..hand.dofs.len()).filter(|&d| hand.dofs[d].closing_velocity != 0.0).find_map(|d| {
        let pad =
            |f: usize| hand.fingers[f].links.iter().rev().copied().find(|&l| !body.link_geoms[l].is_empty());
        match body.dof_fingers[d][..] {
            [a, b, ..] => Some((d, [pad(a)?, pad(b)?])),
            _ => None,
        }
    })
}
