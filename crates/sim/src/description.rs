//! URDF descriptions: parse, validate, resolve meshes, and merge a gripper onto an arm.
//!
//! rapier3d-urdf turns a parsed `urdf_rs::Robot` into bodies, colliders and joints, but it
//! indexes links by name without checking them (a joint naming a missing link panics inside
//! it), joins mesh paths to one folder without resolving `package://`, and ignores effort and
//! velocity limits, `<mimic>`, `<dynamics>` and safety controllers. This module checks
//! everything first and reports a typed error naming the element, so that nothing malformed
//! ever reaches the loader; the caller applies limits and mimic couplings itself.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

use nalgebra::Isometry3;
use rapier3d_urdf::urdf_rs::{self, Geometry, JointType, Robot};

use crate::SimError;
use crate::convert::iso_from_urdf;

/// A validated URDF with resolved mesh paths.
#[derive(Clone, Debug)]
pub struct Description {
    /// Where it was read from (for messages).
    pub path: PathBuf,
    /// The parsed robot, mesh filenames rewritten to absolute paths.
    pub robot: Robot,
    /// Things the loader tolerated (missing visual meshes, links given a default mass...).
    pub warnings: Vec<String>,
}

/// Elements of a URDF that this simulator does not model, reported once per load.
pub const IGNORED_ELEMENTS: &str = "<dynamics> damping/friction, <safety_controller>, <calibration>, \
     <transmission>, <gazebo>, visual geometry and materials";

impl Description {
    /// Reads and validates a URDF file. `search_path` lists extra folders used to resolve
    /// `package://NAME/...` mesh paths (each folder is tried as the parent of `NAME`, and the
    /// URDF's own folder and its ancestors are tried too).
    pub fn load(path: &Path, search_path: &[PathBuf]) -> Result<Self, SimError> {
        let text = std::fs::read_to_string(path).map_err(|error| SimError::Io {
            path: path.to_path_buf(),
            error,
        })?;
        Self::from_str(&text, path, search_path)
    }

    /// Parses and validates URDF text; `path` is used for messages and relative mesh paths.
    pub fn from_str(text: &str, path: &Path, search_path: &[PathBuf]) -> Result<Self, SimError> {
        let urdf_err = |element: String, message: String| SimError::Urdf {
            path: path.to_path_buf(),
            element,
            message,
        };
        let robot = urdf_rs::read_from_string(text).map_err(|e| {
            urdf_err(
                "robot".into(),
                format!("not a valid URDF: {}", one_line(&e.to_string())),
            )
        })?;
        let mut description = Self {
            path: path.to_path_buf(),
            robot,
            warnings: Vec::new(),
        };
        description.validate()?;
        let folder = path
            .parent()
            .map(Path::to_path_buf)
            .unwrap_or_else(|| PathBuf::from("."));
        description.resolve_meshes(&folder, search_path)?;
        Ok(description)
    }

    fn err(&self, element: impl Into<String>, message: impl Into<String>) -> SimError {
        SimError::Urdf {
            path: self.path.clone(),
            element: element.into(),
            message: message.into(),
        }
    }

    /// Structure and numbers: unique names, every joint's links exist, one parent per link,
    /// one root, no loop, finite numbers, sane limits and masses, mimic masters exist.
    fn validate(&mut self) -> Result<(), SimError> {
        let links = self.unique_links()?;
        let (joints, parent_of) = self.check_joints(&links)?;
        self.check_mimics(&joints)?;
        self.check_tree(&links, &parent_of)?;
        let warnings = self.check_links()?;
        self.warnings.extend(warnings);
        Ok(())
    }

    /// The link names, each once.
    fn unique_links(&self) -> Result<BTreeSet<&str>, SimError> {
        let mut links = BTreeSet::new();
        for link in &self.robot.links {
            if !links.insert(link.name.as_str()) {
                return Err(self.err(format!("link '{}'", link.name), "duplicate link name"));
            }
        }
        Ok(links)
    }

    /// Every joint: a unique name, links that exist, one parent per link, and its own
    /// numbers ([`Self::check_joint_numbers`]). The joint names, and each child link's
    /// parent joint.
    #[allow(clippy::type_complexity)]
    fn check_joints<'r>(
        &'r self,
        links: &BTreeSet<&str>,
    ) -> Result<(BTreeSet<&'r str>, BTreeMap<&'r str, &'r str>), SimError> {
        let mut joints = BTreeSet::new();
        let mut parent_of: BTreeMap<&str, &str> = BTreeMap::new();
        for joint in &self.robot.joints {
            let el = format!("joint '{}'", joint.name);
            if !joints.insert(joint.name.as_str()) {
                return Err(self.err(el, "duplicate joint name"));
            }
            for (role, link) in [("parent", &joint.parent.link), ("child", &joint.child.link)] {
                if !links.contains(link.as_str()) {
                    return Err(self.err(el, format!("{role} link '{link}' does not exist")));
                }
            }
            if joint.parent.link == joint.child.link {
                return Err(self.err(el, "joins a link to itself (a loop)"));
            }
            if let Some(previous) = parent_of.insert(&joint.child.link, &joint.name) {
                return Err(self.err(
                    el,
                    format!(
                        "link '{}' already has parent joint '{previous}': a URDF must be a tree (a loop)",
                        joint.child.link
                    ),
                ));
            }
            self.check_joint_numbers(&el, joint)?;
        }
        Ok((joints, parent_of))
    }

    /// One joint's numbers: finite, a non-zero axis, sane limits, a supported type.
    fn check_joint_numbers(&self, el: &str, joint: &urdf_rs::Joint) -> Result<(), SimError> {
        let numbers = joint
            .origin
            .xyz
            .0
            .iter()
            .chain(joint.origin.rpy.0.iter())
            .chain(joint.axis.xyz.0.iter())
            .copied()
            .chain([
                joint.limit.lower,
                joint.limit.upper,
                joint.limit.effort,
                joint.limit.velocity,
            ]);
        if numbers.into_iter().any(|x| !x.is_finite()) {
            return Err(self.err(el, "has a non-finite number (origin, axis or limit)"));
        }
        if matches!(
            joint.joint_type,
            JointType::Revolute | JointType::Prismatic | JointType::Continuous
        ) && joint.axis.xyz.0.iter().all(|x| *x == 0.0)
        {
            return Err(self.err(el, "axis is the zero vector"));
        }
        if matches!(joint.joint_type, JointType::Revolute | JointType::Prismatic) {
            if joint.limit.lower > joint.limit.upper {
                return Err(self.err(
                    el,
                    format!(
                        "limit lower {} is above upper {}",
                        joint.limit.lower, joint.limit.upper
                    ),
                ));
            }
            if joint.limit.effort < 0.0 || joint.limit.velocity < 0.0 {
                return Err(self.err(el, "negative effort or velocity limit"));
            }
        }
        if matches!(
            joint.joint_type,
            JointType::Floating | JointType::Planar | JointType::Spherical
        ) {
            return Err(self.err(
                el,
                format!("joint type {:?} is not supported", joint.joint_type),
            ));
        }
        Ok(())
    }

    /// Every `<mimic>` names a joint of this URDF and has finite numbers.
    fn check_mimics(&self, joints: &BTreeSet<&str>) -> Result<(), SimError> {
        for joint in &self.robot.joints {
            if let Some(mimic) = &joint.mimic {
                let el = format!("joint '{}' <mimic>", joint.name);
                if !joints.contains(mimic.joint.as_str()) {
                    return Err(self.err(el, format!("mimics unknown joint '{}'", mimic.joint)));
                }
                let numbers = [mimic.multiplier.unwrap_or(1.0), mimic.offset.unwrap_or(0.0)];
                if numbers.iter().any(|x| !x.is_finite()) {
                    return Err(self.err(el, "has a non-finite multiplier or offset"));
                }
            }
        }
        Ok(())
    }

    /// One root, and every link reaches it (no kinematic loop).
    fn check_tree(
        &self,
        links: &BTreeSet<&str>,
        parent_of: &BTreeMap<&str, &str>,
    ) -> Result<(), SimError> {
        let roots: Vec<&str> = links
            .iter()
            .copied()
            .filter(|l| !parent_of.contains_key(l))
            .collect();
        match roots.as_slice() {
            [_] => {}
            [] => return Err(self.err("robot", "no root link: the joints form a loop")),
            many => {
                return Err(self.err(
                    "robot",
                    format!(
                        "{} root links ({}): the links are not one tree",
                        many.len(),
                        many.join(", ")
                    ),
                ));
            }
        }
        // A tree with one root and one parent per link has no loop, but a cycle that
        // excludes the root would leave links unreachable: walk up from every link.
        for link in links {
            let mut cur = *link;
            let mut steps = 0;
            while let Some(joint) = parent_of.get(cur) {
                let j = self.robot.joints.iter().find(|j| j.name == *joint);
                cur = j.map(|j| j.parent.link.as_str()).unwrap_or(cur);
                steps += 1;
                if steps > links.len() {
                    return Err(self.err(format!("link '{link}'"), "is part of a kinematic loop"));
                }
            }
        }
        Ok(())
    }

    /// Every link's inertial and geometry numbers; the warnings for links given a mass.
    fn check_links(&self) -> Result<Vec<String>, SimError> {
        let mut warnings = Vec::new();
        for link in &self.robot.links {
            let el = format!("link '{}'", link.name);
            let i = &link.inertial;
            let numbers = i
                .origin
                .xyz
                .0
                .iter()
                .chain(i.origin.rpy.0.iter())
                .copied()
                .chain([
                    i.mass.value,
                    i.inertia.ixx,
                    i.inertia.ixy,
                    i.inertia.ixz,
                    i.inertia.iyy,
                    i.inertia.iyz,
                    i.inertia.izz,
                ]);
            if numbers.into_iter().any(|x| !x.is_finite()) {
                return Err(self.err(el, "<inertial> has a non-finite number"));
            }
            if i.mass.value < 0.0
                || i.inertia.ixx < 0.0
                || i.inertia.iyy < 0.0
                || i.inertia.izz < 0.0
            {
                return Err(self.err(el, "<inertial> has a negative mass or inertia"));
            }
            for (kind, origin, geometry) in link
                .collision
                .iter()
                .map(|c| ("<collision>", &c.origin, &c.geometry))
                .chain(
                    link.visual
                        .iter()
                        .map(|v| ("<visual>", &v.origin, &v.geometry)),
                )
            {
                let mut numbers: Vec<f64> = origin
                    .xyz
                    .0
                    .iter()
                    .chain(origin.rpy.0.iter())
                    .copied()
                    .collect();
                match geometry {
                    Geometry::Box { size } => numbers.extend(size.0),
                    Geometry::Cylinder { radius, length }
                    | Geometry::Capsule { radius, length } => numbers.extend([*radius, *length]),
                    Geometry::Sphere { radius } => numbers.push(*radius),
                    Geometry::Mesh { scale, .. } => {
                        numbers.extend(scale.map(|s| s.0).unwrap_or([1.0; 3]))
                    }
                }
                if numbers.iter().any(|x| !x.is_finite()) {
                    return Err(self.err(format!("{el} {kind}"), "has a non-finite number"));
                }
                let sizes_negative = match geometry {
                    Geometry::Box { size } => size.0.iter().any(|x| *x < 0.0),
                    Geometry::Cylinder { radius, length }
                    | Geometry::Capsule { radius, length } => *radius < 0.0 || *length < 0.0,
                    Geometry::Sphere { radius } => *radius < 0.0,
                    Geometry::Mesh { .. } => false,
                };
                if sizes_negative {
                    return Err(self.err(format!("{el} {kind}"), "has a negative size"));
                }
            }
            if i.mass.value == 0.0 && !link.collision.is_empty() {
                warnings.push(format!(
                    "{}: {el} has collision geometry but no mass; it gets {DEFAULT_LINK_MASS_KG} kg",
                    self.path.display()
                ));
            }
        }
        Ok(warnings)
    }

    /// Rewrites every mesh filename to an absolute path. A missing collision mesh is an
    /// error; a missing visual mesh only a warning (this simulator draws collision shapes).
    fn resolve_meshes(&mut self, folder: &Path, search_path: &[PathBuf]) -> Result<(), SimError> {
        let path = self.path.clone();
        let mut warnings = Vec::new();
        for link in &mut self.robot.links {
            for (i, collision) in link.collision.iter_mut().enumerate() {
                if let Geometry::Mesh { filename, .. } = &mut collision.geometry {
                    match resolve_mesh(filename, folder, search_path) {
                        Some(found) => *filename = found.to_string_lossy().into_owned(),
                        None => {
                            return Err(SimError::Urdf {
                                path,
                                element: format!("link '{}' <collision> {}", link.name, i + 1),
                                message: format!("mesh '{filename}' not found"),
                            });
                        }
                    }
                }
            }
            for visual in &mut link.visual {
                if let Geometry::Mesh { filename, .. } = &mut visual.geometry {
                    match resolve_mesh(filename, folder, search_path) {
                        Some(found) => *filename = found.to_string_lossy().into_owned(),
                        None => warnings.push(format!(
                            "{}: link '{}' <visual> mesh '{filename}' not found (visual only: ignored)",
                            path.display(),
                            link.name
                        )),
                    }
                }
            }
        }
        self.warnings.extend(warnings);
        Ok(())
    }

    /// The root link (validation guarantees exactly one).
    pub fn root_link(&self) -> &str {
        let children: BTreeSet<&str> = self
            .robot
            .joints
            .iter()
            .map(|j| j.child.link.as_str())
            .collect();
        self.robot
            .links
            .iter()
            .map(|l| l.name.as_str())
            .find(|l| !children.contains(l))
            .unwrap_or("")
    }

    /// Whether a link of that name exists.
    pub fn has_link(&self, name: &str) -> bool {
        self.robot.links.iter().any(|l| l.name == name)
    }

    /// The pose of every link in the root link's frame with all joints at zero.
    pub fn root_from_links_at_zero(&self) -> BTreeMap<String, Isometry3<f64>> {
        let mut poses = BTreeMap::new();
        poses.insert(self.root_link().to_string(), Isometry3::identity());
        // Joints may be listed in any order: sweep until every child is placed.
        let mut placed = true;
        while placed {
            placed = false;
            for joint in &self.robot.joints {
                if poses.contains_key(&joint.child.link) {
                    continue;
                }
                if let Some(parent) = poses.get(&joint.parent.link) {
                    let child = parent * iso_from_urdf(joint.origin.xyz.0, joint.origin.rpy.0);
                    poses.insert(joint.child.link.clone(), child);
                    placed = true;
                }
            }
        }
        poses
    }

    /// The movable joints (revolute, continuous, prismatic) from the root down to `tip`,
    /// in order.
    pub fn movable_joints_to(&self, tip: &str) -> Vec<&urdf_rs::Joint> {
        let mut chain = Vec::new();
        let mut cur = tip;
        while let Some(joint) = self.robot.joints.iter().find(|j| j.child.link == cur) {
            if joint.joint_type != JointType::Fixed {
                chain.push(joint);
            }
            cur = &joint.parent.link;
        }
        chain.reverse();
        chain
    }

    /// Mounts `gripper`'s root link on this robot's `mount_link` with a fixed joint named
    /// `"{mount_link}-{gripper root}"`. Names must not clash.
    pub fn attach(&mut self, gripper: &Description, mount_link: &str) -> Result<(), SimError> {
        if !self.has_link(mount_link) {
            return Err(self.err(
                format!("link '{mount_link}'"),
                "does not exist: the gripper mounts there",
            ));
        }
        for link in &gripper.robot.links {
            if self.has_link(&link.name) {
                return Err(gripper.err(
                    format!("link '{}'", link.name),
                    format!("name clashes with a link of {}", self.path.display()),
                ));
            }
        }
        for joint in &gripper.robot.joints {
            if self.robot.joints.iter().any(|j| j.name == joint.name) {
                return Err(gripper.err(
                    format!("joint '{}'", joint.name),
                    format!("name clashes with a joint of {}", self.path.display()),
                ));
            }
        }
        let root = gripper.root_link().to_string();
        let mut mount = self
            .robot
            .joints
            .first()
            .cloned()
            .ok_or_else(|| self.err("robot", "has no joints"))?;
        mount.name = format!("{mount_link}-{root}");
        mount.joint_type = JointType::Fixed;
        mount.origin = urdf_rs::Pose::default();
        mount.parent = urdf_rs::LinkName {
            link: mount_link.to_string(),
        };
        mount.child = urdf_rs::LinkName { link: root };
        mount.mimic = None;
        mount.dynamics = None;
        mount.safety_controller = None;
        mount.calibration = None;
        self.robot.links.extend(gripper.robot.links.iter().cloned());
        self.robot
            .joints
            .extend(gripper.robot.joints.iter().cloned());
        self.robot.joints.push(mount);
        self.warnings.extend(gripper.warnings.iter().cloned());
        Ok(())
    }
}

/// The mass given to a link that has collision geometry but no `<inertial>`, so that the
/// multibody's mass matrix stays invertible.
pub const DEFAULT_LINK_MASS_KG: f64 = 0.001;

fn one_line(s: &str) -> String {
    s.split_whitespace().collect::<Vec<_>>().join(" ")
}

/// Resolves a URDF mesh reference: `package://NAME/rest`, `file://path`, absolute or
/// relative to the URDF's folder.
fn resolve_mesh(filename: &str, folder: &Path, search_path: &[PathBuf]) -> Option<PathBuf> {
    if let Some(rest) = filename.strip_prefix("package://") {
        let (package, inner) = rest.split_once('/')?;
        // A package folder is either on the search path or an ancestor of the URDF named
        // like the package; a description folder also commonly holds the meshes itself.
        let mut candidates: Vec<PathBuf> = search_path
            .iter()
            .map(|dir| dir.join(package).join(inner))
            .collect();
        for ancestor in folder.ancestors() {
            if ancestor.file_name().is_some_and(|n| n == package) {
                candidates.push(ancestor.join(inner));
            }
            candidates.push(ancestor.join(package).join(inner));
        }
        candidates.push(folder.join(inner));
        return candidates.into_iter().find(|p| p.is_file());
    }
    let plain = filename.strip_prefix("file://").unwrap_or(filename);
    let path = Path::new(plain);
    let full = if path.is_absolute() {
        path.to_path_buf()
    } else {
        folder.join(path)
    };
    full.is_file().then_some(full)
}

#[cfg(test)]
mod tests {
    use super::*;

    const TWO_LINKS: &str = r#"<robot name="t">
      <link name="a"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
      <link name="b"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
      <joint name="j" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/>
        <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
    </robot>"#;

    fn load(text: &str) -> Result<Description, SimError> {
        Description::from_str(text, Path::new("/tmp/test.urdf"), &[])
    }

    #[test]
    fn valid_tree_loads() {
        let d = load(TWO_LINKS).expect("valid");
        assert_eq!(d.root_link(), "a");
        assert_eq!(d.movable_joints_to("b").len(), 1);
    }

    #[test]
    fn missing_link_is_named() {
        let text = TWO_LINKS.replace(r#"<child link="b"/>"#, r#"<child link="c"/>"#);
        let e = load(&text).expect_err("missing link").to_string();
        assert!(
            e.contains("joint 'j'") && e.contains("'c' does not exist"),
            "{e}"
        );
    }

    #[test]
    fn unparsable_xml_is_one_line() {
        let e = load("<robot name=").expect_err("bad xml").to_string();
        assert!(e.contains("/tmp/test.urdf") && !e.contains('\n'), "{e}");
    }

    #[test]
    fn loop_is_rejected() {
        let text = TWO_LINKS.replace(
            "</robot>",
            r#"<joint name="k" type="fixed"><parent link="b"/><child link="a"/></joint></robot>"#,
        );
        let e = load(&text).expect_err("loop").to_string();
        assert!(e.contains("loop"), "{e}");
    }

    #[test]
    fn non_finite_number_is_rejected() {
        let text = TWO_LINKS.replace(r#"upper="1""#, r#"upper="nan""#);
        let e = load(&text).expect_err("nan").to_string();
        assert!(e.contains("joint 'j'") && e.contains("non-finite"), "{e}");
    }

    #[test]
    fn missing_collision_mesh_is_an_error_and_visual_a_warning() {
        let collision = TWO_LINKS.replace(
            r#"<link name="b">"#,
            r#"<link name="b"><collision><geometry><mesh filename="package://nope/m.stl"/></geometry></collision>"#,
        );
        let e = load(&collision).expect_err("mesh").to_string();
        assert!(e.contains("link 'b'") && e.contains("not found"), "{e}");
        let visual = TWO_LINKS.replace(
            r#"<link name="b">"#,
            r#"<link name="b"><visual><geometry><mesh filename="meshes/m.dae"/></geometry></visual>"#,
        );
        let d = load(&visual).expect("visual mesh only warns");
        assert_eq!(d.warnings.len(), 1);
    }
}

/// Is a link only a frame (no geometry, no mass)?
fn is_empty_link(link: &urdf_rs::Link) -> bool {
    link.collision.is_empty() && link.visual.is_empty() && link.inertial.mass.value == 0.0
}

impl Description {
    /// The robot with every link that hangs on a fixed joint merged into its parent: its
    /// collision and visual elements move to the parent (origins composed) and its inertia is
    /// added to the parent's (parallel-axis rule). The merged link stays as an empty frame, so
    /// the tree and every frame name survive; rapier3d-urdf then drops the empty frames.
    ///
    /// Why: every multibody link costs a 6 x ndofs quadratic form per substep in rapier's
    /// mass-matrix update, the largest single cost of a step; a gripper body rigidly bolted to
    /// the flange need not be a link of its own.
    pub fn merged_fixed_links(&self) -> Robot {
        let mut robot = self.robot.clone();
        loop {
            let Some(j) = robot.joints.iter().position(|j| {
                j.joint_type == JointType::Fixed
                    && robot
                        .links
                        .iter()
                        .any(|l| l.name == j.child.link && !is_empty_link(l))
            }) else {
                return robot;
            };
            let joint = robot.joints[j].clone();
            let parent_from_child = iso_from_urdf(joint.origin.xyz.0, joint.origin.rpy.0);
            let Some(ci) = robot.links.iter().position(|l| l.name == joint.child.link) else {
                return robot;
            };
            let Some(pi) = robot.links.iter().position(|l| l.name == joint.parent.link) else {
                return robot;
            };
            let child = std::mem::replace(
                &mut robot.links[ci],
                urdf_rs::Link {
                    name: joint.child.link.clone(),
                    inertial: urdf_rs::Inertial::default(),
                    visual: Vec::new(),
                    collision: Vec::new(),
                },
            );
            let compose = |origin: &urdf_rs::Pose| {
                pose_to_urdf(&(parent_from_child * iso_from_urdf(origin.xyz.0, origin.rpy.0)))
            };
            let parent = &mut robot.links[pi];
            for mut c in child.collision {
                c.origin = compose(&c.origin);
                parent.collision.push(c);
            }
            for mut v in child.visual {
                v.origin = compose(&v.origin);
                parent.visual.push(v);
            }
            parent.inertial = add_inertials(&parent.inertial, &child.inertial, &parent_from_child);
        }
    }
}

fn pose_to_urdf(iso: &Isometry3<f64>) -> urdf_rs::Pose {
    let t = iso.translation.vector;
    let (r, p, y) = iso.rotation.euler_angles();
    urdf_rs::Pose {
        xyz: urdf_rs::Vec3([t.x, t.y, t.z]),
        rpy: urdf_rs::Vec3([r, p, y]),
    }
}

/// `a` (in the parent frame) plus `b` (in the child frame, `parent_from_child`), as one
/// inertial about the combined centre of mass with axes along the parent frame.
fn add_inertials(
    a: &urdf_rs::Inertial,
    b: &urdf_rs::Inertial,
    parent_from_child: &Isometry3<f64>,
) -> urdf_rs::Inertial {
    use nalgebra::{Matrix3, Vector3};
    let tensor = |i: &urdf_rs::Inertia| {
        Matrix3::new(
            i.ixx, i.ixy, i.ixz, //
            i.ixy, i.iyy, i.iyz, //
            i.ixz, i.iyz, i.izz,
        )
    };
    let parts = [(a, Isometry3::identity()), (b, *parent_from_child)].map(|(inertial, frame)| {
        let pose = frame * iso_from_urdf(inertial.origin.xyz.0, inertial.origin.rpy.0);
        let r = pose.rotation.to_rotation_matrix().into_inner();
        (
            inertial.mass.value,
            pose.translation.vector,
            r * tensor(&inertial.inertia) * r.transpose(),
        )
    });
    let mass: f64 = parts.iter().map(|p| p.0).sum();
    if mass <= 0.0 {
        return a.clone();
    }
    let com: Vector3<f64> = parts.iter().map(|p| p.1 * p.0).sum::<Vector3<f64>>() / mass;
    let mut total = Matrix3::zeros();
    for (m, c, i) in parts {
        let d = c - com;
        total += i + m * (Matrix3::identity() * d.dot(&d) - d * d.transpose());
    }
    urdf_rs::Inertial {
        origin: urdf_rs::Pose {
            xyz: urdf_rs::Vec3([com.x, com.y, com.z]),
            rpy: urdf_rs::Vec3([0.0; 3]),
        },
        mass: urdf_rs::Mass { value: mass },
        inertia: urdf_rs::Inertia {
            ixx: total[(0, 0)],
            ixy: total[(0, 1)],
            ixz: total[(0, 2)],
            iyy: total[(1, 1)],
            iyz: total[(1, 2)],
            izz: total[(2, 2)],
        },
    }
}

#[cfg(test)]
mod merge_tests {
    use super::*;

    #[test]
    fn merging_keeps_mass_com_and_inertia_about_the_com() {
        // Two 1 kg points (tiny inertia) 0.2 m apart on x: combined com in the middle,
        // iyy = izz = 2 * 1 * 0.1^2.
        let text = r#"<robot name="t">
          <link name="a"><inertial><origin xyz="0 0 0"/><mass value="1"/><inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial>
            <collision><geometry><box size="0.1 0.1 0.1"/></geometry></collision></link>
          <link name="b"><inertial><origin xyz="0 0 0"/><mass value="1"/><inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial>
            <collision><geometry><box size="0.1 0.1 0.1"/></geometry></collision></link>
          <joint name="j" type="fixed"><origin xyz="0.2 0 0" rpy="0 0 1.0"/><parent link="a"/><child link="b"/></joint>
        </robot>"#;
        let d = Description::from_str(text, Path::new("/tmp/t.urdf"), &[]).expect("valid");
        let merged = d.merged_fixed_links();
        let a = &merged.links[0];
        assert_eq!(a.collision.len(), 2);
        assert!((a.collision[1].origin.xyz.0[0] - 0.2).abs() < 1e-12);
        assert!((a.collision[1].origin.rpy.0[2] - 1.0).abs() < 1e-12);
        assert!((a.inertial.mass.value - 2.0).abs() < 1e-12);
        assert!((a.inertial.origin.xyz.0[0] - 0.1).abs() < 1e-12);
        assert!((a.inertial.inertia.iyy - 0.02).abs() < 1e-12);
        assert!((a.inertial.inertia.izz - 0.02).abs() < 1e-12);
        assert!(a.inertial.inertia.ixx.abs() < 1e-12);
        assert!(is_empty_link(&merged.links[1]));
    }
}
