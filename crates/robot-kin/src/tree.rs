//! The link tree of a URDF: unique names, known links, one parent per link, no cycle, and the
//! joint path from a base link down to a tip link.

use std::collections::{HashMap, HashSet};

use crate::error::{ChainEnd, LinkRef, ModelError};

/// Checks the structure of the robot's link graph and returns the indices (into
/// `robot.joints`) of the joints from `base` down to `tip`, in that order.
///
/// Work and memory are linear in the size of the file.
pub(crate) fn path(
    robot: &urdf_rs::Robot,
    base: &str,
    tip: &str,
) -> Result<Vec<usize>, ModelError> {
    let mut links = HashSet::with_capacity(robot.links.len());
    for link in &robot.links {
        if !links.insert(link.name.as_str()) {
            return Err(ModelError::DuplicateLink {
                link: link.name.clone(),
            });
        }
    }
    let mut joint_names = HashSet::with_capacity(robot.joints.len());
    for joint in &robot.joints {
        if !joint_names.insert(joint.name.as_str()) {
            return Err(ModelError::DuplicateJoint {
                joint: joint.name.clone(),
            });
        }
    }
    // parent_joint[child link] = index of the joint whose child it is.
    let mut parent_joint: HashMap<&str, usize> = HashMap::with_capacity(robot.joints.len());
    for (index, joint) in robot.joints.iter().enumerate() {
        for (field, link) in [
            (LinkRef::Parent, &joint.parent.link),
            (LinkRef::Child, &joint.child.link),
        ] {
            if !links.contains(link.as_str()) {
                return Err(ModelError::UnknownLink {
                    joint: joint.name.clone(),
                    field,
                    link: link.clone(),
                });
            }
        }
        if let Some(first) = parent_joint.insert(joint.child.link.as_str(), index) {
            return Err(ModelError::MultipleParents {
                link: joint.child.link.clone(),
                first: robot.joints[first].name.clone(),
                second: joint.name.clone(),
            });
        }
    }
    check_acyclic(robot, &parent_joint)?;
    for (end, link) in [(ChainEnd::Base, base), (ChainEnd::Tip, tip)] {
        if !links.contains(link) {
            return Err(ModelError::LinkNotFound {
                end,
                link: link.to_owned(),
            });
        }
    }
    let mut path = Vec::new();
    let mut link = tip;
    while link != base {
        match parent_joint.get(link) {
            Some(&joint) => {
                path.push(joint);
                link = robot.joints[joint].parent.link.as_str();
            }
            None => {
                return Err(ModelError::NoPath {
                    base: base.to_owned(),
                    tip: tip.to_owned(),
                });
            }
        }
    }
    path.reverse();
    Ok(path)
}

/// Every link reaches a root by following parents (each link has at most one, checked before).
fn check_acyclic(
    robot: &urdf_rs::Robot,
    parent_joint: &HashMap<&str, usize>,
) -> Result<(), ModelError> {
    #[derive(Clone, Copy, PartialEq)]
    enum Mark {
        OnWalk,
        Done,
    }
    let mut marks: HashMap<&str, Mark> = HashMap::with_capacity(robot.links.len());
    let mut walk = Vec::new();
    for start in &robot.links {
        let mut link = start.name.as_str();
        walk.clear();
        loop {
            match marks.get(link) {
                Some(Mark::Done) => break,
                Some(Mark::OnWalk) => {
                    return Err(ModelError::Cycle {
                        link: link.to_owned(),
                    })
                }
                None => {}
            }
            marks.insert(link, Mark::OnWalk);
            walk.push(link);
            match parent_joint.get(link) {
                Some(&joint) => link = robot.joints[joint].parent.link.as_str(),
                None => break,
            }
        }
        for link in &walk {
            marks.insert(link, Mark::Done);
        }
    }
    Ok(())
}
