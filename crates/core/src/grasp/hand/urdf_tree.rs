//! A URDF's link tree, checked: every joint names existing links, every link has at most one
//! parent, there is one root and no loop. Out: the name indices, each link's parent joint, the
//! root and the joints in tree order, for [`super::urdf`].

use super::HandError;
use std::collections::HashMap;
use std::path::Path;

/// The URDF's link tree: names to indices, each link's parent joint, the root, and the joints
/// in tree order (breadth first from the root).
pub(super) struct Tree<'r> {
    pub(super) link_ix: HashMap<&'r str, usize>,
    pub(super) joint_names: HashMap<&'r str, usize>,
    pub(super) parent_of: Vec<Option<usize>>,
    pub(super) root: usize,
    pub(super) order: Vec<usize>,
}

/// Checks the tree: every joint names existing links, every link has at most one parent, one
/// root, no loops.
pub(super) fn tree<'r>(robot: &'r urdf_rs::Robot, path: &Path) -> Result<Tree<'r>, HandError> {
    let mut link_ix: HashMap<&str, usize> = HashMap::new();
    for (i, l) in robot.links.iter().enumerate() {
        if link_ix.insert(l.name.as_str(), i).is_some() {
            return Err(HandError::element(path, format!("link {:?}", l.name), "defined twice"));
        }
    }
    if robot.links.is_empty() {
        return Err(HandError::format(path, "the robot has no links"));
    }
    let mut parent_of: Vec<Option<usize>> = vec![None; robot.links.len()];
    let mut children: Vec<Vec<usize>> = vec![Vec::new(); robot.links.len()];
    let mut joint_names: HashMap<&str, usize> = HashMap::new();
    for (ji, j) in robot.joints.iter().enumerate() {
        let el = format!("joint {:?}", j.name);
        if joint_names.insert(j.name.as_str(), ji).is_some() {
            return Err(HandError::element(path, el, "defined twice"));
        }
        let p = *link_ix.get(j.parent.link.as_str()).ok_or_else(|| {
            HandError::element(path, &el, format!("parent link {:?} does not exist", j.parent.link))
        })?;
        let c = *link_ix.get(j.child.link.as_str()).ok_or_else(|| {
            HandError::element(path, &el, format!("child link {:?} does not exist", j.child.link))
        })?;
        if let Some(other) = parent_of[c] {
            return Err(HandError::element(
                path,
                el,
                format!("link {:?} already has parent joint {:?}", j.child.link, robot.joints[other].name),
            ));
        }
        parent_of[c] = Some(ji);
        children[p].push(ji);
    }
    let roots: Vec<usize> = (0..robot.links.len()).filter(|&l| parent_of[l].is_none()).collect();
    let root = match roots.as_slice() {
        [r] => *r,
        [] => return Err(HandError::format(path, "the joints form a loop: every link has a parent")),
        many => {
            let names: Vec<&str> = many.iter().map(|&l| robot.links[l].name.as_str()).collect();
            return Err(HandError::format(
                path,
                format!("the links are not one tree: {} have no parent ({})", many.len(), names.join(", ")),
            ));
        }
    };
    let mut order: Vec<usize> = Vec::with_capacity(robot.joints.len());
    let mut queue = vec![root];
    while let Some(l) = queue.pop() {
        for &ji in &children[l] {
            order.push(ji);
            queue.push(link_ix[robot.joints[ji].child.link.as_str()]);
        }
    }
    if order.len() != robot.joints.len() {
        let stray = robot
            .joints
            .iter()
            .enumerate()
            .find(|(i, _)| !order.contains(i))
            .map(|(_, j)| j.name.clone())
            .unwrap_or_default();
        return Err(HandError::element(
            path,
            format!("joint {stray:?}"),
            "is part of a loop, unreachable from the root link",
        ));
    }
    Ok(Tree { link_ix, joint_names, parent_of, root, order })
}
