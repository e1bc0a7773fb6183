//! Forward kinematics along one chain of a URDF joint tree, in `f64`, without physics.
//!
//! It owns the walk from a `base` link to a `tip` link through the tree. The walk may go up to a
//! common ancestor and down again (UR's `base` -> `tool0` climbs to `base_link` first); the
//! upward part composes inverse joint transforms. It also owns the joint transform itself:
//! origin `xyz`/`rpy` (fixed-axis roll-pitch-yaw, `R = Rz(y) Ry(p) Rx(r)`), then the motion about
//! or along the normalised `axis`. Fixed joints are composed. Revolute, continuous and prismatic
//! joints are the movable ones and take one value each, in chain order. A `<mimic>` joint takes
//! `multiplier * q_master + offset` of its master, which must be a movable joint on the chain.
//!
//! It knows nothing of rapier, inertias, geometry or limits (values outside `<limit>` are
//! accepted), and it does not support floating, planar or spherical joints on the chain.
//! It is used by the `kin` binary to check a URDF against the DH model, and by tests.

use std::collections::{HashMap, HashSet};
use std::path::{Path, PathBuf};

use nalgebra::{Isometry3, Translation3, Unit, UnitQuaternion, Vector3};
use rapier3d_urdf::urdf_rs;

/// Why a URDF chain could not be built or evaluated.
#[derive(Debug, thiserror::Error)]
pub enum UrdfChainError {
    /// The file could not be read.
    #[error("cannot read URDF {}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The text is not a URDF that urdf-rs can parse.
    #[error("cannot parse URDF {}: {message}", describe(path.as_deref()))]
    Parse {
        /// The file, or `None` for URDF text given directly.
        path: Option<PathBuf>,
        /// urdf-rs's message.
        message: String,
    },
    /// A link named as base or tip does not exist.
    #[error("unknown link '{link}' (links: {known})")]
    UnknownLink {
        /// The name asked for.
        link: String,
        /// The links the URDF has, comma-separated.
        known: String,
    },
    /// A link has two parent joints (or the joints form a loop), so the URDF is not a tree.
    #[error("link '{link}' has more than one parent joint, or the joints form a loop: not a tree")]
    NotATree {
        /// The link with the second parent.
        link: String,
    },
    /// The two links are in different trees of the URDF.
    #[error("no chain between links '{base}' and '{tip}': they have no common ancestor")]
    NoChain {
        /// The base link.
        base: String,
        /// The tip link.
        tip: String,
    },
    /// A joint on the chain is of a kind this module does not evaluate.
    #[error(
        "joint '{joint}' on the chain is {kind}, which is not supported (fixed, revolute, continuous and prismatic are)"
    )]
    UnsupportedJoint {
        /// The joint.
        joint: String,
        /// Its type, e.g. `floating`.
        kind: String,
    },
    /// A movable joint on the chain has a zero axis.
    #[error("joint '{joint}' has a zero axis")]
    ZeroAxis {
        /// The joint.
        joint: String,
    },
    /// A number in a joint on the chain is NaN or infinite.
    #[error("joint '{joint}': {field} is not finite")]
    NonFinite {
        /// The joint.
        joint: String,
        /// Which number, e.g. `origin xyz`.
        field: &'static str,
    },
    /// A mimic joint on the chain follows a joint that is not a movable joint on the chain.
    #[error("joint '{joint}' mimics '{master}', which is not a movable joint on the chain")]
    MimicMasterNotOnChain {
        /// The mimic joint.
        joint: String,
        /// The joint it names as master.
        master: String,
    },
    /// Mimic joints name each other in a loop.
    #[error("joint '{joint}': its mimic masters form a loop")]
    MimicLoop {
        /// A joint in the loop.
        joint: String,
    },
    /// The number of joint values does not match [`UrdfChain::dof`].
    #[error("expected {expected} joint values, got {got}")]
    WrongJointCount {
        /// [`UrdfChain::dof`].
        expected: usize,
        /// The number given.
        got: usize,
    },
    /// A joint value is NaN or infinite.
    #[error("joint value {index} ('{joint}') is not finite: {value}")]
    NonFiniteJointValue {
        /// Index in the value slice.
        index: usize,
        /// The joint it drives.
        joint: String,
        /// The value.
        value: f64,
    },
}

fn describe(path: Option<&Path>) -> String {
    path.map_or_else(|| "text".to_owned(), |p| p.display().to_string())
}

/// Where a movable joint's value comes from: `multiplier * q[index] + offset`.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Source {
    index: usize,
    multiplier: f64,
    offset: f64,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Motion {
    Fixed,
    Revolute {
        axis: Unit<Vector3<f64>>,
        source: Source,
    },
    Prismatic {
        axis: Unit<Vector3<f64>>,
        source: Source,
    },
}

/// One joint of the chain, with the direction it is walked in.
#[derive(Debug, Clone, PartialEq)]
struct Segment {
    /// `parent_from_joint`: the joint frame at zero motion.
    parent_from_joint: Isometry3<f64>,
    motion: Motion,
    /// Walked from child to parent (the part of the chain below the common ancestor on the
    /// base side): contributes `child_from_parent`.
    upward: bool,
}

impl Segment {
    fn parent_from_child(&self, q: &[f64]) -> Isometry3<f64> {
        let value = |s: &Source| s.multiplier * q[s.index] + s.offset;
        match &self.motion {
            Motion::Fixed => self.parent_from_joint,
            Motion::Revolute { axis, source } => {
                self.parent_from_joint * UnitQuaternion::from_axis_angle(axis, value(source))
            }
            Motion::Prismatic { axis, source } => {
                self.parent_from_joint * Translation3::from(axis.into_inner() * value(source))
            }
        }
    }
}

/// The kinematic chain from one link of a URDF to another, ready to evaluate.
#[derive(Debug, Clone, PartialEq)]
pub struct UrdfChain {
    base: String,
    tip: String,
    segments: Vec<Segment>,
    joint_names: Vec<String>,
}

impl UrdfChain {
    /// Reads the URDF file at `path` and builds the chain from link `base` to link `tip`.
    pub fn from_file(
        path: impl AsRef<Path>,
        base: &str,
        tip: &str,
    ) -> Result<Self, UrdfChainError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|source| UrdfChainError::Io {
            path: path.to_owned(),
            source,
        })?;
        let robot = parse(&text).map_err(|message| UrdfChainError::Parse {
            path: Some(path.to_owned()),
            message,
        })?;
        Self::from_robot(&robot, base, tip)
    }

    /// Builds the chain from URDF text.
    pub fn from_urdf_str(text: &str, base: &str, tip: &str) -> Result<Self, UrdfChainError> {
        let robot = parse(text).map_err(|message| UrdfChainError::Parse {
            path: None,
            message,
        })?;
        Self::from_robot(&robot, base, tip)
    }

    /// Builds the chain from an already parsed URDF.
    pub fn from_robot(
        robot: &urdf_rs::Robot,
        base: &str,
        tip: &str,
    ) -> Result<Self, UrdfChainError> {
        check_links_known(robot, base, tip)?;
        let walk = walk_joints(robot, base, tip)?;

        // Movable, non-mimic joints take the input values, in walking order.
        let mut joint_names = Vec::new();
        let mut index_of: HashMap<&str, usize> = HashMap::new();
        for &(i, _) in &walk {
            let j = &robot.joints[i];
            if is_movable(&j.joint_type) && j.mimic.is_none() {
                index_of.insert(j.name.as_str(), joint_names.len());
                joint_names.push(j.name.clone());
            }
        }
        let on_chain: HashMap<&str, usize> = walk
            .iter()
            .map(|&(i, _)| (robot.joints[i].name.as_str(), i))
            .collect();

        let mut segments = Vec::with_capacity(walk.len());
        for &(i, upward) in &walk {
            let j = &robot.joints[i];
            let parent_from_joint = origin(j)?;
            let motion = match j.joint_type {
                urdf_rs::JointType::Fixed => Motion::Fixed,
                urdf_rs::JointType::Revolute
                | urdf_rs::JointType::Continuous
                | urdf_rs::JointType::Prismatic => {
                    let axis = axis(j)?;
                    let source = source(robot, j, &on_chain, &index_of)?;
                    if j.joint_type == urdf_rs::JointType::Prismatic {
                        Motion::Prismatic { axis, source }
                    } else {
                        Motion::Revolute { axis, source }
                    }
                }
                ref other => {
                    return Err(UrdfChainError::UnsupportedJoint {
                        joint: j.name.clone(),
                        kind: format!("{other:?}").to_lowercase(),
                    });
                }
            };
            segments.push(Segment {
                parent_from_joint,
                motion,
                upward,
            });
        }
        Ok(Self {
            base: base.to_owned(),
            tip: tip.to_owned(),
            segments,
            joint_names,
        })
    }

    /// The number of joint values [`UrdfChain::base_from_tip`] takes (movable joints on the
    /// chain, mimic joints excluded).
    pub fn dof(&self) -> usize {
        self.joint_names.len()
    }

    /// The names of the joints the values drive, in chain order from base to tip.
    pub fn joint_names(&self) -> &[String] {
        &self.joint_names
    }

    /// The base link.
    pub fn base(&self) -> &str {
        &self.base
    }

    /// The tip link.
    pub fn tip(&self) -> &str {
        &self.tip
    }

    /// Forward kinematics: the tip link's frame in the base link's frame, for joint values `q`
    /// (radians for revolute/continuous joints, metres for prismatic ones), one per
    /// [`UrdfChain::joint_names`] entry.
    pub fn base_from_tip(&self, q: &[f64]) -> Result<Isometry3<f64>, UrdfChainError> {
        if q.len() != self.dof() {
            return Err(UrdfChainError::WrongJointCount {
                expected: self.dof(),
                got: q.len(),
            });
        }
        if let Some((index, &value)) = q.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(UrdfChainError::NonFiniteJointValue {
                index,
                joint: self.joint_names[index].clone(),
                value,
            });
        }
        Ok(self
            .segments
            .iter()
            .fold(Isometry3::identity(), |base_from_link, segment| {
                let parent_from_child = segment.parent_from_child(q);
                if segment.upward {
                    base_from_link * parent_from_child.inverse()
                } else {
                    base_from_link * parent_from_child
                }
            }))
    }
}

fn parse(text: &str) -> Result<urdf_rs::Robot, String> {
    urdf_rs::read_from_string(text).map_err(|e| e.to_string())
}

/// Both `base` and `tip` are links of `robot` (named by a `<link>` or a joint).
fn check_links_known(robot: &urdf_rs::Robot, base: &str, tip: &str) -> Result<(), UrdfChainError> {
    let mut links: Vec<&str> = robot.links.iter().map(|l| l.name.as_str()).collect();
    for j in &robot.joints {
        links.push(&j.parent.link);
        links.push(&j.child.link);
    }
    let known: HashSet<&str> = links.iter().copied().collect();
    for link in [base, tip] {
        if !known.contains(link) {
            let mut names: Vec<&str> = robot.links.iter().map(|l| l.name.as_str()).collect();
            names.sort_unstable();
            return Err(UrdfChainError::UnknownLink {
                link: link.to_owned(),
                known: names.join(", "),
            });
        }
    }
    Ok(())
}

/// The joints from `base` to `tip` in walking order, each with whether it is walked upward
/// (from its child to its parent): up from base to the common ancestor, then down to tip.
fn walk_joints(
    robot: &urdf_rs::Robot,
    base: &str,
    tip: &str,
) -> Result<Vec<(usize, bool)>, UrdfChainError> {
    // child link -> index of its parent joint
    let mut parent_joint: HashMap<&str, usize> = HashMap::new();
    for (i, j) in robot.joints.iter().enumerate() {
        if parent_joint.insert(j.child.link.as_str(), i).is_some() {
            return Err(UrdfChainError::NotATree {
                link: j.child.link.clone(),
            });
        }
    }
    // The links from `start` up to its root, each with the joint to its parent (None at the root).
    let ancestors = |start: &str| -> Result<Vec<(String, Option<usize>)>, UrdfChainError> {
        let mut out = Vec::new();
        let mut link = start.to_owned();
        loop {
            if out.len() > robot.joints.len() {
                return Err(UrdfChainError::NotATree { link });
            }
            let joint = parent_joint.get(link.as_str()).copied();
            out.push((link.clone(), joint));
            match joint {
                Some(i) => link = robot.joints[i].parent.link.clone(),
                None => return Ok(out),
            }
        }
    };
    let up = ancestors(base)?;
    let down = ancestors(tip)?;
    let depth_on_tip_side: HashMap<&str, usize> = down
        .iter()
        .enumerate()
        .map(|(depth, (link, _))| (link.as_str(), depth))
        .collect();
    let Some((common_on_base_side, common_on_tip_side)) = up
        .iter()
        .enumerate()
        .find_map(|(d, (link, _))| depth_on_tip_side.get(link.as_str()).map(|&t| (d, t)))
    else {
        return Err(UrdfChainError::NoChain {
            base: base.to_owned(),
            tip: tip.to_owned(),
        });
    };

    // Joints in walking order: up from base to the common ancestor, then down to tip.
    let walk: Vec<(usize, bool)> = up[..common_on_base_side]
        .iter()
        .filter_map(|(_, j)| j.map(|j| (j, true)))
        .chain(
            down[..common_on_tip_side]
                .iter()
                .rev()
                .filter_map(|(_, j)| j.map(|j| (j, false))),
        )
        .collect();
    Ok(walk)
}

fn is_movable(kind: &urdf_rs::JointType) -> bool {
    matches!(
        kind,
        urdf_rs::JointType::Revolute
            | urdf_rs::JointType::Continuous
            | urdf_rs::JointType::Prismatic
    )
}

fn finite3(
    v: [f64; 3],
    joint: &urdf_rs::Joint,
    field: &'static str,
) -> Result<Vector3<f64>, UrdfChainError> {
    if v.iter().all(|x| x.is_finite()) {
        Ok(Vector3::from(v))
    } else {
        Err(UrdfChainError::NonFinite {
            joint: joint.name.clone(),
            field,
        })
    }
}

fn origin(j: &urdf_rs::Joint) -> Result<Isometry3<f64>, UrdfChainError> {
    let xyz = finite3(j.origin.xyz.0, j, "origin xyz")?;
    let rpy = finite3(j.origin.rpy.0, j, "origin rpy")?;
    // URDF rpy: fixed axes, R = Rz(yaw) Ry(pitch) Rx(roll) -- nalgebra's from_euler_angles.
    Ok(Isometry3::from_parts(
        Translation3::from(xyz),
        UnitQuaternion::from_euler_angles(rpy.x, rpy.y, rpy.z),
    ))
}

fn axis(j: &urdf_rs::Joint) -> Result<Unit<Vector3<f64>>, UrdfChainError> {
    let v = finite3(j.axis.xyz.0, j, "axis xyz")?;
    Unit::try_new(v, 1e-12).ok_or_else(|| UrdfChainError::ZeroAxis {
        joint: j.name.clone(),
    })
}

/// The input a movable joint reads: its own index, or its (ultimate) mimic master's.
fn source(
    robot: &urdf_rs::Robot,
    joint: &urdf_rs::Joint,
    on_chain: &HashMap<&str, usize>,
    index_of: &HashMap<&str, usize>,
) -> Result<Source, UrdfChainError> {
    let mut multiplier = 1.0;
    let mut offset = 0.0;
    let mut current = joint;
    for _ in 0..=robot.joints.len() {
        let Some(mimic) = &current.mimic else {
            let index = index_of
                .get(current.name.as_str())
                .copied()
                .ok_or_else(|| UrdfChainError::MimicMasterNotOnChain {
                    joint: joint.name.clone(),
                    master: current.name.clone(),
                })?;
            return Ok(Source {
                index,
                multiplier,
                offset,
            });
        };
        let m = mimic.multiplier.unwrap_or(1.0);
        let o = mimic.offset.unwrap_or(0.0);
        if !(m.is_finite() && o.is_finite()) {
            return Err(UrdfChainError::NonFinite {
                joint: current.name.clone(),
                field: "mimic multiplier or offset",
            });
        }
        // value(current) = m * value(master) + o
        offset += multiplier * o;
        multiplier *= m;
        let master = on_chain
            .get(mimic.joint.as_str())
            .map(|&i| &robot.joints[i])
            .filter(|master| is_movable(&master.joint_type))
            .ok_or_else(|| UrdfChainError::MimicMasterNotOnChain {
                joint: current.name.clone(),
                master: mimic.joint.clone(),
            })?;
        current = master;
    }
    Err(UrdfChainError::MimicLoop {
        joint: joint.name.clone(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::FRAC_PI_2;

    /// Rounding only: the chain composes a handful of exact-ish transforms.
    const TOLERANCE_M: f64 = 1e-12;

    /// A small tree: root -> a (revolute z, 1 m up) -> b (prismatic x) -> c (fixed, rpy);
    /// root -> side (fixed); a -> m (revolute, mimics `ja` with multiplier 2, offset 0.1).
    const TREE: &str = r#"
<robot name="tree">
  <link name="root"/> <link name="a"/> <link name="b"/> <link name="c"/>
  <link name="side"/> <link name="m"/>
  <joint name="ja" type="revolute">
    <parent link="root"/> <child link="a"/>
    <origin xyz="0 0 1" rpy="0 0 0"/> <axis xyz="0 0 2"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
  <joint name="jb" type="prismatic">
    <parent link="a"/> <child link="b"/>
    <origin xyz="0.5 0 0" rpy="0 0 0"/> <axis xyz="1 0 0"/>
    <limit lower="0" upper="1" effort="1" velocity="1"/>
  </joint>
  <joint name="jc" type="fixed">
    <parent link="b"/> <child link="c"/>
    <origin xyz="0 0 0.25" rpy="1.5707963267948966 0 0"/>
  </joint>
  <joint name="jside" type="fixed">
    <parent link="root"/> <child link="side"/>
    <origin xyz="0 2 0" rpy="0 0 3.141592653589793"/>
  </joint>
  <joint name="jm" type="revolute">
    <parent link="a"/> <child link="m"/>
    <origin xyz="0 0 0" rpy="0 0 0"/> <axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
    <mimic joint="ja" multiplier="2" offset="0.1"/>
  </joint>
</robot>"#;

    fn close(a: &Isometry3<f64>, b: &Isometry3<f64>) -> bool {
        (a.translation.vector - b.translation.vector).norm() < TOLERANCE_M
            && a.rotation.angle_to(&b.rotation) < 1e-7
            && (a.rotation.to_rotation_matrix().into_inner()
                - b.rotation.to_rotation_matrix().into_inner())
            .abs()
            .max()
                < TOLERANCE_M
    }

    fn chain(base: &str, tip: &str) -> UrdfChain {
        match UrdfChain::from_urdf_str(TREE, base, tip) {
            Ok(c) => c,
            Err(e) => panic!("{e}"),
        }
    }

    #[test]
    fn downward_chain_composes_origin_then_motion() {
        let c = chain("root", "c");
        assert_eq!(c.dof(), 2);
        assert_eq!(c.joint_names(), ["ja", "jb"]);
        let q = [FRAC_PI_2, 0.3];
        let got = c.base_from_tip(&q).expect("evaluates");
        // ja turns a by 90 deg about z at height 1; b is 0.5 + 0.3 along a's x, i.e. along y.
        let expected = Isometry3::from_parts(
            Translation3::new(0.0, 0.8, 1.25),
            UnitQuaternion::from_euler_angles(0.0, 0.0, FRAC_PI_2)
                * UnitQuaternion::from_euler_angles(FRAC_PI_2, 0.0, 0.0),
        );
        assert!(close(&got, &expected), "{got}");
    }

    #[test]
    fn chains_through_a_common_ancestor_use_the_inverse_upwards() {
        // side -> c climbs to root (inverse of jside), then goes down ja, jb, jc.
        let c = chain("side", "c");
        assert_eq!(c.joint_names(), ["ja", "jb"]);
        let q = [0.4, 0.2];
        let root_from_side = chain("root", "side").base_from_tip(&[]).expect("evaluates");
        let root_from_c = chain("root", "c").base_from_tip(&q).expect("evaluates");
        let expected = root_from_side.inverse() * root_from_c;
        assert!(close(&c.base_from_tip(&q).expect("evaluates"), &expected));
        // And the reverse chain is the inverse, with the joints in walking order.
        let back = chain("c", "side");
        assert_eq!(back.joint_names(), ["jb", "ja"]);
        let got = back.base_from_tip(&[0.2, 0.4]).expect("evaluates");
        assert!(close(&got, &expected.inverse()));
        // A link to itself is the identity.
        assert!(close(
            &chain("b", "b").base_from_tip(&[]).expect("evaluates"),
            &Isometry3::identity()
        ));
    }

    #[test]
    fn mimic_joints_follow_their_master() {
        let c = chain("root", "m");
        assert_eq!(c.joint_names(), ["ja"]);
        let got = c.base_from_tip(&[0.3]).expect("evaluates");
        // ja at 0.3, then jm at 2 * 0.3 + 0.1 = 0.7: 1.0 rad about z in total.
        let expected = Isometry3::from_parts(
            Translation3::new(0.0, 0.0, 1.0),
            UnitQuaternion::from_euler_angles(0.0, 0.0, 1.0),
        );
        assert!(close(&got, &expected), "{got}");
        // From m up to b: the master ja is not on that chain.
        let err = UrdfChain::from_urdf_str(TREE, "m", "b");
        assert!(matches!(
            err,
            Err(UrdfChainError::MimicMasterNotOnChain { .. })
        ));
    }

    #[test]
    fn errors_name_what_is_wrong() {
        let unknown = UrdfChain::from_urdf_str(TREE, "root", "nope").expect_err("must fail");
        assert!(
            unknown.to_string().contains("unknown link 'nope'"),
            "{unknown}"
        );
        let c = chain("root", "c");
        let count = c.base_from_tip(&[1.0]).expect_err("must fail");
        assert_eq!(count.to_string(), "expected 2 joint values, got 1");
        let nan = c.base_from_tip(&[0.0, f64::NAN]).expect_err("must fail");
        assert!(matches!(
            nan,
            UrdfChainError::NonFiniteJointValue { index: 1, .. }
        ));
        let parse = UrdfChain::from_urdf_str("<robot", "a", "b").expect_err("must fail");
        assert!(matches!(parse, UrdfChainError::Parse { path: None, .. }));
        let missing = UrdfChain::from_file("/nonexistent/x.urdf", "a", "b").expect_err("must fail");
        assert!(
            missing.to_string().contains("/nonexistent/x.urdf"),
            "{missing}"
        );

        let two_roots = TREE.replace(
            r#"<parent link="root"/> <child link="side"/>"#,
            r#"<parent link="island"/> <child link="side"/>"#,
        );
        let no_chain = UrdfChain::from_urdf_str(&two_roots, "side", "c").expect_err("must fail");
        assert!(
            matches!(no_chain, UrdfChainError::NoChain { .. }),
            "{no_chain}"
        );

        let nan_origin = TREE.replace(r#"xyz="0.5 0 0""#, r#"xyz="NaN 0 0""#);
        let e = UrdfChain::from_urdf_str(&nan_origin, "root", "c").expect_err("must fail");
        assert!(matches!(e, UrdfChainError::NonFinite { .. }), "{e}");

        let zero_axis = TREE.replace(r#"<axis xyz="1 0 0"/>"#, r#"<axis xyz="0 0 0"/>"#);
        let e = UrdfChain::from_urdf_str(&zero_axis, "root", "c").expect_err("must fail");
        assert!(matches!(e, UrdfChainError::ZeroAxis { .. }), "{e}");

        let floating = TREE.replace(
            r#"name="jb" type="prismatic""#,
            r#"name="jb" type="floating""#,
        );
        let e = UrdfChain::from_urdf_str(&floating, "root", "c").expect_err("must fail");
        assert!(e.to_string().contains("floating"), "{e}");

        let looped = TREE.replace(
            r#"<mimic joint="ja" multiplier="2" offset="0.1"/>"#,
            r#"<mimic joint="jm"/>"#,
        );
        let e = UrdfChain::from_urdf_str(&looped, "root", "m").expect_err("must fail");
        assert!(
            matches!(
                e,
                UrdfChainError::MimicMasterNotOnChain { .. } | UrdfChainError::MimicLoop { .. }
            ),
            "{e}"
        );
    }
}
