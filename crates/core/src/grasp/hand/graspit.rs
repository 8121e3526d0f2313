//! GraspIt! robot XML (the DLR Hand II and its kind): DH chains, coupled joint expressions
//! such as `d2*1.047619+90`, and Inventor link geometry, all in millimetres and degrees.
//!
//! In: the robot XML. Out: a [`Hand`] in metres and radians. Each `<chain>` starts at its
//! `<transform>` (translations and `ANGLE AXIS` rotations composed in the order written, each
//! in the frame so far) on the palm; each `<joint>` is a standard DH step Rz(θ)·Tz(d)·Tx(a)·Rx(α)
//! with θ (revolute) or d (prismatic) an expression `[-]dK[*m][±c]` of DOF K. Link files are
//! read from the robot's `iv/` folder; a link's geometry sits in the frame after its last joint
//! (a `Universal` link spans two joints, `Ball` three). DOF limits come from the joint whose
//! expression is plain in that DOF (multiplier 1), in degrees, without the constant offset.

use super::HandError;
use super::geometry::MeshCache;
use super::graspit_links::{LinkData, MM, add_link, link_geometry};
use super::model::{Coupling, Dof, Geometry, Hand, Joint, JointKind, Link, Side};
use super::urdf::UrdfOptions;
use nalgebra::{Isometry3, Translation3, Unit, UnitQuaternion, Vector3};
use std::path::{Path, PathBuf};

/// A parsed joint expression `sign · d[dof] · mult + offset` (offset in the XML's unit).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Expr {
    /// The DOF index.
    pub dof: usize,
    /// The multiplier (sign included).
    pub mult: f64,
    /// The constant.
    pub offset: f64,
}

/// Parses `[-]dK[*m][+c|-c]` (spaces allowed).
pub fn parse_expr(s: &str) -> Option<Expr> {
    let t: String = s.chars().filter(|c| !c.is_whitespace()).collect();
    let (sign, rest) = match t.strip_prefix('-') {
        Some(r) => (-1.0, r),
        None => (1.0, t.strip_prefix('+').unwrap_or(&t)),
    };
    let rest = rest.strip_prefix('d')?;
    let digits = rest.chars().take_while(|c| c.is_ascii_digit()).count();
    let dof: usize = rest[..digits].parse().ok()?;
    let mut rest = &rest[digits..];
    let mut mult = sign;
    if let Some(r) = rest.strip_prefix('*') {
        // A sign right after `*` belongs to the multiplier; the next one starts the offset.
        let end = r.get(1..).and_then(|t| t.find(['+', '-'])).map_or(r.len(), |i| i + 1);
        mult *= r[..end].parse::<f64>().ok()?;
        rest = &r[end..];
    }
    let offset = if rest.is_empty() { 0.0 } else { rest.parse::<f64>().ok()? };
    (mult.is_finite() && offset.is_finite()).then_some(Expr { dof, mult, offset })
}

fn text<'a>(n: roxmltree::Node<'a, 'a>, tag: &str) -> Option<&'a str> {
    n.children().find(|c| c.has_tag_name(tag)).and_then(|c| c.text()).map(str::trim)
}

fn number(n: roxmltree::Node, tag: &str, file: &Path, el: &str) -> Result<f64, HandError> {
    let t = text(n, tag).ok_or_else(|| HandError::element(file, el, format!("missing <{tag}>")))?;
    t.parse::<f64>()
        .ok()
        .filter(|v| v.is_finite())
        .ok_or_else(|| HandError::element(file, el, format!("<{tag}> {t:?} is not a number")))
}

fn vec3(t: &str, file: &Path, el: &str) -> Result<Vector3<f64>, HandError> {
    let v: Vec<f64> = t.split_whitespace().filter_map(|x| x.parse().ok()).collect();
    if v.len() != 3 || v.iter().any(|x| !x.is_finite()) {
        return Err(HandError::element(file, el, format!("{t:?} is not three numbers")));
    }
    Ok(Vector3::new(v[0], v[1], v[2]))
}

/// A `<transform>`: translations (mm), `ANGLE AXIS` rotations (degrees) and rotation matrices,
/// composed in the order written.
fn transform(n: roxmltree::Node, file: &Path, el: &str) -> Result<Isometry3<f64>, HandError> {
    let mut t = Isometry3::identity();
    for c in n.children().filter(|c| c.is_element()) {
        let body = c.text().unwrap_or("").trim();
        let step = match c.tag_name().name() {
            "translation" => Isometry3::from_parts(
                Translation3::from(vec3(body, file, el)? * MM),
                UnitQuaternion::identity(),
            ),
            "rotation" => {
                let mut it = body.split_whitespace();
                let angle: f64 = it
                    .next()
                    .and_then(|a| a.parse().ok())
                    .ok_or_else(|| HandError::element(file, el, format!("rotation {body:?}: no angle")))?;
                let axis = match it.next() {
                    Some("x") | Some("X") => Vector3::x_axis(),
                    Some("y") | Some("Y") => Vector3::y_axis(),
                    Some("z") | Some("Z") => Vector3::z_axis(),
                    _ => {
                        return Err(HandError::element(
                            file,
                            el,
                            format!("rotation {body:?}: axis must be x, y or z"),
                        ));
                    }
                };
                Isometry3::from_parts(
                    Translation3::identity(),
                    UnitQuaternion::from_axis_angle(&axis, angle.to_radians()),
                )
            }
            "rotationMatrix" => {
                let v: Vec<f64> = body.split_whitespace().filter_map(|x| x.parse().ok()).collect();
                if v.len() != 9 {
                    return Err(HandError::element(file, el, "rotationMatrix needs 9 numbers"));
                }
                let m = nalgebra::Matrix3::from_row_slice(&v);
                let r = nalgebra::Rotation3::from_matrix_eps(&m, 1e-9, 100, nalgebra::Rotation3::identity());
                Isometry3::from_parts(Translation3::identity(), UnitQuaternion::from_rotation_matrix(&r))
            }
            other => {
                return Err(HandError::element(file, el, format!("unknown transform element <{other}>")));
            }
        };
        t *= step;
    }
    Ok(t)
}

/// A GraspIt! robot being read: the links and joints so far, and each DOF's limits (from a
/// joint that follows it with multiplier 1) and whether any joint uses it.
struct Builder<'a> {
    path: &'a Path,
    iv_dir: PathBuf,
    opts: &'a UrdfOptions,
    ndofs: usize,
    cache: MeshCache,
    links: Vec<Link>,
    joints: Vec<Joint>,
    limits: Vec<Option<(f64, f64)>>,
    used: Vec<bool>,
}

impl Builder<'_> {
    /// Adds chain `ci`: its links, and its DH joints from the palm; `line` gives an element's
    /// line for errors.
    fn chain(
        &mut self,
        ci: usize,
        chain: roxmltree::Node,
        line: impl Fn(roxmltree::Node) -> u32,
    ) -> Result<(), HandError> {
        let el = format!("chain {ci} (line {})", line(chain));
        let base = match chain.children().find(|c| c.has_tag_name("transform")) {
            Some(t) => transform(t, self.path, &el)?,
            None => Isometry3::identity(),
        };
        let mut link_files: Vec<(String, usize)> = Vec::new();
        for l in chain.children().filter(|c| c.has_tag_name("link")) {
            let span = match l.attribute("dynamicJointType").unwrap_or("Revolute") {
                "Universal" => 2,
                "Ball" => 3,
                _ => 1,
            };
            link_files.push((l.text().unwrap_or("").trim().to_string(), span));
        }
        let mut origin = base;
        let mut parent = 0usize;
        let chain_joints: Vec<roxmltree::Node> =
            chain.children().filter(|c| c.has_tag_name("joint")).collect();
        let spans: usize = link_files.iter().map(|l| l.1).sum();
        if spans != chain_joints.len() {
            return Err(HandError::element(
                self.path,
                &el,
                format!("its links span {spans} joints but it has {}", chain_joints.len()),
            ));
        }
        let mut last_joint_of_link = Vec::new();
        let mut acc = 0;
        for (name, span) in &link_files {
            acc += span;
            last_joint_of_link.push((acc - 1, name.clone()));
        }
        for (k, jn) in chain_joints.iter().enumerate() {
            let jel = format!("{el} joint {k} (line {})", line(*jn));
            let revolute = jn.attribute("type").unwrap_or("Revolute") != "Prismatic";
            let var_tag = if revolute { "theta" } else { "d" };
            let expr_text = text(*jn, var_tag)
                .ok_or_else(|| HandError::element(self.path, &jel, format!("missing <{var_tag}>")))?;
            let e = parse_expr(expr_text).ok_or_else(|| {
                HandError::element(
                    self.path,
                    &jel,
                    format!("<{var_tag}> {expr_text:?} is not an expression like d2*1.047619+90"),
                )
            })?;
            if e.dof >= self.ndofs {
                return Err(HandError::element(
                    self.path,
                    &jel,
                    format!("{expr_text:?} refers to DOF {} but the robot has {}", e.dof, self.ndofs),
                ));
            }
            self.used[e.dof] = true;
            let (fixed_theta, fixed_d) = if revolute {
                (0.0, number(*jn, "d", self.path, &jel)? * MM)
            } else {
                (number(*jn, "theta", self.path, &jel)?.to_radians(), 0.0)
            };
            let a = number(*jn, "a", self.path, &jel)? * MM;
            let alpha = number(*jn, "alpha", self.path, &jel)?.to_radians();
            let (lo, hi) =
                (number(*jn, "minValue", self.path, &jel)?, number(*jn, "maxValue", self.path, &jel)?);
            let unit = if revolute { std::f64::consts::PI / 180.0 } else { MM };
            if e.mult == 1.0 && self.limits[e.dof].is_none() {
                self.limits[e.dof] = Some((lo * unit, hi * unit));
            }
            let jname = format!("chain{ci}_joint{k}");
            let lname = last_joint_of_link
                .iter()
                .find(|(j, _)| *j == k)
                .map(|(_, f)| f.trim_end_matches(".xml").to_string());
            let child_name = match &lname {
                Some(n) => format!("chain{ci}_{n}"),
                None => format!("chain{ci}_joint{k}_frame"),
            };
            // The joint's motion comes first; the fixed rest of the DH step sits in the child
            // frame's geometry origin and the next joint's origin.
            let rest = Isometry3::from_parts(
                Translation3::new(0.0, 0.0, fixed_d),
                UnitQuaternion::from_axis_angle(&Vector3::z_axis(), fixed_theta),
            ) * Isometry3::from_parts(
                Translation3::new(a, 0.0, 0.0),
                UnitQuaternion::from_axis_angle(&Vector3::x_axis(), alpha),
            );
            let ji = self.joints.len();
            let data = match &lname {
                Some(n) => {
                    let d = link_geometry(
                        &self.iv_dir.join(format!("{n}.xml")),
                        self.path,
                        &child_name,
                        self.opts,
                        &mut self.cache,
                    )?;
                    LinkData {
                        geoms: d
                            .geoms
                            .into_iter()
                            .map(|g| Geometry { origin: rest * g.origin, ..g })
                            .collect(),
                        mass: d.mass,
                        cog: rest * d.cog,
                    }
                }
                None => LinkData { geoms: Vec::new(), mass: 0.0, cog: nalgebra::Point3::origin() },
            };
            let child = add_link(&mut self.links, child_name, Some(ji), data, self.path)?;
            self.joints.push(Joint {
                name: jname,
                kind: if revolute { JointKind::Revolute } else { JointKind::Prismatic },
                parent,
                child,
                origin,
                axis: Unit::new_unchecked(Vector3::z()),
                lower: f64::NEG_INFINITY,
                upper: f64::INFINITY,
                coupling: Coupling { terms: vec![(e.dof, e.mult)], offset: e.offset * unit },
            });
            parent = child;
            origin = rest;
        }
        Ok(())
    }

    /// The DOFs with the limits the chains gave them.
    fn dofs(&self) -> Result<Vec<Dof>, HandError> {
        (0..self.ndofs)
            .map(|k| {
                let (lo, hi) = self.limits[k].ok_or_else(|| {
                    HandError::element(
                        self.path,
                        format!("dof {k}"),
                        if self.used[k] {
                            "no joint uses it with multiplier 1, so it has no limits"
                        } else {
                            "no joint uses it"
                        },
                    )
                })?;
                Ok(Dof {
                    name: format!("d{k}"),
                    lower: lo,
                    upper: hi,
                    closing_velocity: 0.0,
                    stiffness: 0.0,
                    effort: None,
                })
            })
            .collect()
    }
}

/// Reads a GraspIt! robot XML: the palm, then each chain's links and DH joints, then the DOFs
/// and the joint limits they imply.
pub fn load(path: &Path, opts: &UrdfOptions) -> Result<Hand, HandError> {
    let body =
        std::fs::read_to_string(path).map_err(|source| HandError::Io { file: path.to_path_buf(), source })?;
    let doc = roxmltree::Document::parse(&body)
        .map_err(|e| HandError::format(path, format!("line {}: not well-formed XML: {e}", e.pos().row)))?;
    let robot = doc.root_element();
    if !robot.has_tag_name("robot") {
        return Err(HandError::format(path, "the root element is not <robot>: not a GraspIt! robot"));
    }
    let dir = path.parent().unwrap_or(Path::new("."));
    let line = |n: roxmltree::Node| doc.text_pos_at(n.range().start).row;
    let ndofs = robot.children().filter(|c| c.has_tag_name("dof")).count();
    let mut b = Builder {
        path,
        iv_dir: dir.join("iv"),
        opts,
        ndofs,
        cache: MeshCache::default(),
        links: Vec::new(),
        joints: Vec::new(),
        limits: vec![None; ndofs],
        used: vec![false; ndofs],
    };
    let palm_file = text(robot, "palm").ok_or_else(|| HandError::element(path, "robot", "no <palm>"))?;
    let palm_geom = link_geometry(&b.iv_dir.join(palm_file), path, "palm", opts, &mut b.cache)?;
    add_link(&mut b.links, "palm".into(), None, palm_geom, path)?;
    for (ci, chain) in robot.children().filter(|c| c.has_tag_name("chain")).enumerate() {
        b.chain(ci, chain, line)?;
    }
    let dofs = b.dofs()?;
    let mut joints = b.joints;
    // Joint limits follow from the DOF limits through the coupling.
    for j in &mut joints {
        let (k, m) = j.coupling.terms[0];
        let (a, b) = (m * dofs[k].lower, m * dofs[k].upper);
        (j.lower, j.upper) = (a.min(b) + j.coupling.offset, a.max(b) + j.coupling.offset);
    }
    let name = robot.attribute("DBName").unwrap_or("graspit_robot").to_string();
    Ok(Hand {
        sidecar: None,
        name,
        side: Side::None,
        source: path.to_path_buf(),
        links: b.links,
        joints,
        root: 0,
        dofs,
        fingers: Vec::new(),
        palm: Isometry3::identity(),
        palm_link: 0,
        approach: Vector3::z(),
        palm_center: [0.0; 3],
        preshapes: Vec::new(),
        material: "rubber".into(),
        derived: Vec::new(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn expressions() {
        assert_eq!(parse_expr("d2*1.047619+90"), Some(Expr { dof: 2, mult: 1.047619, offset: 90.0 }));
        assert_eq!(parse_expr("d0+90"), Some(Expr { dof: 0, mult: 1.0, offset: 90.0 }));
        assert_eq!(parse_expr("-d3"), Some(Expr { dof: 3, mult: -1.0, offset: 0.0 }));
        assert_eq!(parse_expr("d11*-0.5-10"), Some(Expr { dof: 11, mult: -0.5, offset: -10.0 }));
        assert_eq!(parse_expr("x1"), None);
        assert_eq!(parse_expr("d1*"), None);
    }
}
