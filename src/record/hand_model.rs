//! The hand model for drawing: URDF links, their visuals, and a small URDF forward kinematics.
//!
//! Lengths here are metres (the URDF's unit). Joint angles come from a [`JointVector`]: a URDF
//! joint named `<axis name>_joint` (for example `f1_proximal_joint`) follows that SDH axis, a
//! joint with `<mimic>` follows its leader (`q = multiplier * q_leader + offset`; this is how
//! the base axis 0 turns both finger bases, mirrored by the opposite joint axes), and any other
//! movable joint stays at 0.

use crate::hand::{Axis, JointVector};
use crate::mesh::{StlError, read_stl};
use nalgebra::{Isometry3, Translation3, Unit, UnitQuaternion, Vector3};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use thiserror::Error;

/// Translation from the URDF palm frame (`sdh_palm_link`) to the paper's world frame, metres.
///
/// The axes are the same (x toward f2, z along the stretched fingers, thumb at +y); the world
/// origin is f1's proximal joint axis, which sits at palm (-0.033, -0.01905, 0.0335) when the
/// base axis is at 90 deg (the URDF header; `sim::model` uses the same numbers in mm).
pub const WORLD_FROM_PALM_M: [f64; 3] = [0.033, 0.01905, -0.0335];

/// Why the URDF cannot be used.
#[derive(Debug, Error)]
pub enum ModelError {
    /// The URDF file could not be read or parsed.
    #[error("cannot load URDF {path}: {source}", path = path.display())]
    Urdf {
        /// The URDF file.
        path: PathBuf,
        /// The parser's error.
        source: urdf_rs::UrdfError,
    },
    /// A joint names a link the URDF does not define.
    #[error("URDF {path}: joint {joint} refers to the unknown link {link}", path = path.display())]
    UnknownLink {
        /// The URDF file.
        path: PathBuf,
        /// The joint.
        joint: String,
        /// The missing link.
        link: String,
    },
    /// A mimic joint follows a joint the URDF does not define.
    #[error("URDF {path}: joint {joint} mimics the unknown joint {leader}", path = path.display())]
    UnknownMimicLeader {
        /// The URDF file.
        path: PathBuf,
        /// The mimic joint.
        joint: String,
        /// The missing leader.
        leader: String,
    },
    /// The links do not form a single tree.
    #[error(
        "URDF {path}: the links do not form one tree ({roots} root links, {links} links)",
        path = path.display()
    )]
    NotATree {
        /// The URDF file.
        path: PathBuf,
        /// Links that are no joint's child.
        roots: usize,
        /// All links.
        links: usize,
    },
    /// A mesh file name that cannot be resolved to a local file.
    #[error("URDF {path}: mesh {filename} is not a local file name", path = path.display())]
    MeshName {
        /// The URDF file.
        path: PathBuf,
        /// The mesh file name as written.
        filename: String,
    },
    /// A mesh file could not be read.
    #[error(transparent)]
    Mesh(#[from] StlError),
}

/// A visual's geometry, metres, in the visual's own frame (URDF conventions: cylinders and
/// capsules along z, centred).
#[derive(Debug, Clone, PartialEq)]
pub enum VisualShape {
    /// A box with these half sizes.
    Box {
        /// Half sizes (x, y, z), m.
        half_sizes_m: [f32; 3],
    },
    /// A cylinder along z.
    Cylinder {
        /// Radius, m.
        radius_m: f32,
        /// Length, m.
        length_m: f32,
    },
    /// A capsule along z (length without the caps).
    Capsule {
        /// Radius, m.
        radius_m: f32,
        /// Length of the cylindrical part, m.
        length_m: f32,
    },
    /// A sphere.
    Sphere {
        /// Radius, m.
        radius_m: f32,
    },
    /// A triangle mesh (already scaled), three corners per triangle.
    Mesh {
        /// The mesh file.
        file: PathBuf,
        /// Triangles, m.
        triangles_m: Vec<[[f32; 3]; 3]>,
    },
}

/// One visual of one link.
#[derive(Debug, Clone, PartialEq)]
pub struct LinkVisual {
    /// Index of the link in [`HandModel::link_names`].
    pub link: usize,
    /// Pose of the visual in its link frame, m.
    pub link_from_visual: Isometry3<f64>,
    /// The geometry.
    pub shape: VisualShape,
    /// RGBA colour from the URDF material, if it has one.
    pub rgba: Option<[u8; 4]>,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Motion {
    Fixed,
    Revolute(Unit<Vector3<f64>>),
    Prismatic(Unit<Vector3<f64>>),
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Drive {
    /// Follows an SDH axis.
    Axis(Axis),
    /// Follows another joint of the model.
    Mimic {
        leader: usize,
        multiplier: f64,
        offset: f64,
    },
    /// Not driven: stays at 0.
    Still,
}

#[derive(Debug, Clone, PartialEq)]
struct JointModel {
    parent: usize,
    child: usize,
    parent_from_origin: Isometry3<f64>,
    motion: Motion,
    drive: Drive,
}

/// The links, joints and visuals of a URDF, ready for forward kinematics and drawing.
#[derive(Debug, Clone, PartialEq)]
pub struct HandModel {
    link_names: Vec<String>,
    joints: Vec<JointModel>,
    /// Joint whose child each link is (`None` for the root).
    parent_joint: Vec<Option<usize>>,
    /// Links ordered parents first.
    order: Vec<usize>,
    visuals: Vec<LinkVisual>,
}

fn pose(p: &urdf_rs::Pose) -> Isometry3<f64> {
    let [x, y, z] = p.xyz.0;
    let [roll, pitch, yaw] = p.rpy.0;
    Isometry3::from_parts(
        Translation3::new(x, y, z),
        UnitQuaternion::from_euler_angles(roll, pitch, yaw),
    )
}

fn axis_named(joint: &str) -> Option<Axis> {
    Axis::ALL
        .into_iter()
        .find(|a| joint.strip_suffix("_joint") == Some(a.name()))
}

impl HandModel {
    /// Load a URDF file; mesh files are resolved relative to the URDF's directory.
    pub fn load(path: &Path) -> Result<HandModel, ModelError> {
        let robot = urdf_rs::read_file(path).map_err(|source| ModelError::Urdf {
            path: path.to_path_buf(),
            source,
        })?;
        Self::from_robot(&robot, path)
    }

    fn from_robot(robot: &urdf_rs::Robot, path: &Path) -> Result<HandModel, ModelError> {
        let link_index: BTreeMap<&str, usize> = robot
            .links
            .iter()
            .enumerate()
            .map(|(i, l)| (l.name.as_str(), i))
            .collect();
        let joint_index: BTreeMap<&str, usize> = robot
            .joints
            .iter()
            .enumerate()
            .map(|(i, j)| (j.name.as_str(), i))
            .collect();
        let find_link = |joint: &str, link: &str| {
            link_index
                .get(link)
                .copied()
                .ok_or_else(|| ModelError::UnknownLink {
                    path: path.to_path_buf(),
                    joint: joint.to_string(),
                    link: link.to_string(),
                })
        };
        let mut joints = Vec::with_capacity(robot.joints.len());
        let mut parent_joint = vec![None; robot.links.len()];
        for (ji, j) in robot.joints.iter().enumerate() {
            let parent = find_link(&j.name, &j.parent.link)?;
            let child = find_link(&j.name, &j.child.link)?;
            let axis =
                Unit::try_new(Vector3::from(j.axis.xyz.0), 1e-12).unwrap_or_else(Vector3::x_axis);
            let motion = match j.joint_type {
                urdf_rs::JointType::Revolute | urdf_rs::JointType::Continuous => {
                    Motion::Revolute(axis)
                }
                urdf_rs::JointType::Prismatic => Motion::Prismatic(axis),
                _ => Motion::Fixed,
            };
            let drive = match (&j.mimic, axis_named(&j.name)) {
                (Some(m), _) => Drive::Mimic {
                    leader: joint_index.get(m.joint.as_str()).copied().ok_or_else(|| {
                        ModelError::UnknownMimicLeader {
                            path: path.to_path_buf(),
                            joint: j.name.clone(),
                            leader: m.joint.clone(),
                        }
                    })?,
                    multiplier: m.multiplier.unwrap_or(1.0),
                    offset: m.offset.unwrap_or(0.0),
                },
                (None, Some(a)) => Drive::Axis(a),
                (None, None) => Drive::Still,
            };
            if parent_joint[child].replace(ji).is_some() {
                return Err(not_a_tree(path, 0, robot.links.len()));
            }
            joints.push(JointModel {
                parent,
                child,
                parent_from_origin: pose(&j.origin),
                motion,
                drive,
            });
        }
        let order = tree_order(&joints, &parent_joint)
            .ok_or_else(|| not_a_tree(path, roots(&parent_joint), robot.links.len()))?;
        let base_dir = path.parent().unwrap_or(Path::new("."));
        let mut visuals = Vec::new();
        for (li, link) in robot.links.iter().enumerate() {
            for v in &link.visual {
                visuals.push(LinkVisual {
                    link: li,
                    link_from_visual: pose(&v.origin),
                    shape: shape(&v.geometry, base_dir, path)?,
                    rgba: material_rgba(v.material.as_ref(), &robot.materials),
                });
            }
        }
        Ok(HandModel {
            link_names: robot.links.iter().map(|l| l.name.clone()).collect(),
            joints,
            parent_joint,
            order,
            visuals,
        })
    }

    /// Link names in URDF order.
    pub fn link_names(&self) -> &[String] {
        &self.link_names
    }

    /// Index of a link by name.
    pub fn link(&self, name: &str) -> Option<usize> {
        self.link_names.iter().position(|n| n == name)
    }

    /// Every visual, links in URDF order.
    pub fn visuals(&self) -> &[LinkVisual] {
        &self.visuals
    }

    /// Joint angle (rad) or offset (m) of every joint for these SDH joints.
    fn joint_values(&self, q: &JointVector) -> Vec<f64> {
        let mut values = vec![0.0; self.joints.len()];
        for (i, value) in values.iter_mut().enumerate() {
            // Follow mimic chains; a chain longer than the joint count is a cycle: stay at 0.
            let (mut at, mut scale, mut shift) = (i, 1.0, 0.0);
            for _ in 0..=self.joints.len() {
                match self.joints[at].drive {
                    Drive::Axis(a) => {
                        *value = scale * q.get(a) + shift;
                        break;
                    }
                    Drive::Still => {
                        *value = shift;
                        break;
                    }
                    Drive::Mimic {
                        leader,
                        multiplier,
                        offset,
                    } => {
                        shift += scale * offset;
                        scale *= multiplier;
                        at = leader;
                    }
                }
            }
        }
        values
    }

    /// Pose of every link in the root (palm) frame, indexed like [`Self::link_names`], m.
    pub fn root_from_links(&self, q: &JointVector) -> Vec<Isometry3<f64>> {
        let values = self.joint_values(q);
        let mut poses = vec![Isometry3::identity(); self.link_names.len()];
        for &link in &self.order {
            if let Some(ji) = self.parent_joint[link] {
                let j = &self.joints[ji];
                let value = values[ji];
                let motion = match j.motion {
                    Motion::Fixed => Isometry3::identity(),
                    Motion::Revolute(axis) => Isometry3::from_parts(
                        Translation3::identity(),
                        UnitQuaternion::from_axis_angle(&axis, value),
                    ),
                    Motion::Prismatic(axis) => Isometry3::from_parts(
                        Translation3::from(axis.into_inner() * value),
                        UnitQuaternion::identity(),
                    ),
                };
                poses[link] = poses[j.parent] * j.parent_from_origin * motion;
            }
        }
        poses
    }

    /// Pose of every link in the paper's world frame (see [`WORLD_FROM_PALM_M`]), m.
    pub fn world_from_links(&self, q: &JointVector) -> Vec<Isometry3<f64>> {
        let world_from_palm = Isometry3::from(Translation3::from(WORLD_FROM_PALM_M));
        self.root_from_links(q)
            .into_iter()
            .map(|p| world_from_palm * p)
            .collect()
    }
}

fn not_a_tree(path: &Path, roots: usize, links: usize) -> ModelError {
    ModelError::NotATree {
        path: path.to_path_buf(),
        roots,
        links,
    }
}

fn roots(parent_joint: &[Option<usize>]) -> usize {
    parent_joint.iter().filter(|p| p.is_none()).count()
}

/// Links parents first, or `None` unless there is exactly one root and no cycle.
fn tree_order(joints: &[JointModel], parent_joint: &[Option<usize>]) -> Option<Vec<usize>> {
    if roots(parent_joint) != 1 {
        return None;
    }
    let mut order: Vec<usize> = (0..parent_joint.len())
        .filter(|&l| parent_joint[l].is_none())
        .collect();
    let mut next = 0;
    while next < order.len() {
        let link = order[next];
        order.extend(joints.iter().filter(|j| j.parent == link).map(|j| j.child));
        next += 1;
        if order.len() > parent_joint.len() {
            return None;
        }
    }
    (order.len() == parent_joint.len()).then_some(order)
}

fn shape(g: &urdf_rs::Geometry, base_dir: &Path, urdf: &Path) -> Result<VisualShape, ModelError> {
    Ok(match g {
        urdf_rs::Geometry::Box { size } => VisualShape::Box {
            half_sizes_m: size.0.map(|s| (0.5 * s) as f32),
        },
        urdf_rs::Geometry::Cylinder { radius, length } => VisualShape::Cylinder {
            radius_m: *radius as f32,
            length_m: *length as f32,
        },
        urdf_rs::Geometry::Capsule { radius, length } => VisualShape::Capsule {
            radius_m: *radius as f32,
            length_m: *length as f32,
        },
        urdf_rs::Geometry::Sphere { radius } => VisualShape::Sphere {
            radius_m: *radius as f32,
        },
        urdf_rs::Geometry::Mesh { filename, scale } => {
            let local = filename.strip_prefix("file://").unwrap_or(filename);
            if local.contains("://") {
                return Err(ModelError::MeshName {
                    path: urdf.to_path_buf(),
                    filename: filename.clone(),
                });
            }
            let file = base_dir.join(local);
            let s = scale
                .as_ref()
                .map_or([1.0f32; 3], |s| s.0.map(|v| v as f32));
            let triangles_m = read_stl(&file)?
                .into_iter()
                .map(|t| t.map(|v| [v[0] * s[0], v[1] * s[1], v[2] * s[2]]))
                .collect();
            VisualShape::Mesh { file, triangles_m }
        }
    })
}

fn material_rgba(m: Option<&urdf_rs::Material>, named: &[urdf_rs::Material]) -> Option<[u8; 4]> {
    let m = m?;
    let color = m
        .color
        .as_ref()
        .or_else(|| named.iter().find(|n| n.name == m.name)?.color.as_ref())?;
    Some(
        color
            .rgba
            .0
            .map(|c| (c.clamp(0.0, 1.0) * 255.0).round() as u8),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sdh2() -> HandModel {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/sdh2.urdf");
        HandModel::load(&path).unwrap()
    }

    #[test]
    fn world_origin_is_f1_proximal_axis_at_base_90() {
        let model = sdh2();
        let mut q = JointVector::ZERO;
        q.set(Axis::Base, 90f64.to_radians());
        q.set(Axis::F1Proximal, 0.3);
        let poses = model.world_from_links(&q);
        let f1 = poses[model.link("f1_proximal_link").unwrap()];
        assert!(f1.translation.vector.norm() < 1e-12);
        let f2 = poses[model.link("f2_proximal_link").unwrap()];
        assert!((f2.translation.vector - Vector3::new(0.066, 0.0, 0.0)).norm() < 1e-12);
    }

    #[test]
    fn mimic_mirrors_the_base() {
        let model = sdh2();
        let mut q = JointVector::ZERO;
        q.set(Axis::Base, 0.4);
        let poses = model.root_from_links(&q);
        let r1 = poses[model.link("f1_knuckle_link").unwrap()].rotation;
        let r2 = poses[model.link("f2_knuckle_link").unwrap()].rotation;
        // Yaws of the two knuckles move in opposite senses from their common 90 deg mounting.
        let (_, _, y1) = r1.euler_angles();
        let (_, _, y2) = r2.euler_angles();
        assert!((y1 - (std::f64::consts::FRAC_PI_2 - 0.4)).abs() < 1e-9);
        assert!((y2 - (std::f64::consts::FRAC_PI_2 + 0.4)).abs() < 1e-9);
    }

    #[test]
    fn bad_urdf_is_an_error() {
        let robot = urdf_rs::read_from_string(
            r#"<robot name="r"><link name="a"/><joint name="j" type="fixed">
               <parent link="a"/><child link="missing"/></joint></robot>"#,
        )
        .unwrap();
        assert!(matches!(
            HandModel::from_robot(&robot, Path::new("r.urdf")),
            Err(ModelError::UnknownLink { .. })
        ));
    }
}
