//! [`HandModel`] read from a URDF with urdf-rs: links (inertia, collisions, visuals with their
//! colours), joints, the 7 SDH axes and the base-axis mimic, in plain f64 types and mm.
//!
//! Own loader rather than rapier3d-urdf: that one ignores `<mimic>`, creates no motors and
//! needs urdf-rs 0.9. Fixed joints are kept; the simulator folds them into their parent.

use crate::hand::{Axis, NUM_AXES, PadPart};
use crate::mesh::{StlError, parse_stl};
use crate::tactile::Matrix;
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use std::path::{Path, PathBuf};
use std::sync::OnceLock;
use thiserror::Error;

/// The shipped URDF.
pub const SDH2_URDF: &str = include_str!("../../assets/sdh2.urdf");
/// The shipped fingertip mesh (binary STL, metres), referenced by the URDF as
/// `sdh2_fingertip.stl`.
pub const SDH2_FINGERTIP_STL: &[u8] = include_bytes!("../../assets/sdh2_fingertip.stl");

/// Why a URDF cannot be used as the SDH2 model.
#[derive(Debug, Error)]
pub enum ModelError {
    /// The URDF file cannot be read.
    #[error("cannot read the URDF {path}: {source}", path = path.display())]
    Read {
        /// The URDF file.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// A URDF file that is read but cannot be used.
    #[error("URDF {path}: {source}", path = path.display())]
    InFile {
        /// The URDF file.
        path: PathBuf,
        /// What is wrong with it.
        source: Box<ModelError>,
    },
    /// urdf-rs could not parse it.
    #[error("the URDF does not parse: {0}")]
    Parse(#[from] urdf_rs::UrdfError),
    /// A joint refers to a link that does not exist.
    #[error("joint `{joint}` refers to unknown link `{link}`")]
    UnknownLink {
        /// The joint.
        joint: String,
        /// The missing link.
        link: String,
    },
    /// An SDH axis has no joint named after it.
    #[error("no revolute joint `{joint}` for {axis}")]
    MissingAxis {
        /// The axis.
        axis: Axis,
        /// Expected joint name.
        joint: String,
    },
    /// A joint type the simulator does not model.
    #[error("joint `{joint}` has type {kind}; only revolute and fixed joints are supported")]
    UnsupportedJoint {
        /// The joint.
        joint: String,
        /// Its type.
        kind: &'static str,
    },
    /// A mimic joint whose leader is not a revolute joint of the model.
    #[error("joint `{joint}` mimics `{leader}`, which is not a revolute joint of the model")]
    BadMimic {
        /// The follower.
        joint: String,
        /// The leader named in `<mimic>`.
        leader: String,
    },
    /// A link has a non-positive or non-finite mass or inertia.
    #[error("link `{link}` has an invalid {what}")]
    BadInertial {
        /// The link.
        link: String,
        /// "mass" or "inertia".
        what: &'static str,
    },
    /// A mesh file was not found by the resolver.
    #[error("link `{link}` uses mesh `{file}`, which was not found")]
    MissingMesh {
        /// The link.
        link: String,
        /// The file name.
        file: String,
    },
    /// A mesh file is corrupt.
    #[error("mesh `{file}`: {source}")]
    Mesh {
        /// The file name.
        file: String,
        /// What is wrong.
        source: StlError,
    },
    /// The links do not form one tree rooted at the palm.
    #[error("the links do not form a single tree: {detail}")]
    NotATree {
        /// What is wrong.
        detail: String,
    },
}

/// A geometric primitive in a link frame, mm.
#[derive(Debug, Clone, PartialEq)]
pub enum Primitive {
    /// Box with these half extents.
    Box {
        /// Half extents (x, y, z), mm.
        half_extents_mm: [f64; 3],
    },
    /// Cylinder along its local z (URDF convention).
    Cylinder {
        /// Radius, mm.
        radius_mm: f64,
        /// Length, mm.
        length_mm: f64,
    },
    /// Sphere.
    Sphere {
        /// Radius, mm.
        radius_mm: f64,
    },
    /// A triangle mesh: every three vertices are one triangle of the file (scaled, in the
    /// file's winding). The simulator collides with their convex hull; drawing uses the
    /// triangles.
    ConvexMesh {
        /// The mesh file name in the URDF.
        file: String,
        /// Vertices, mm, three per triangle (duplicates kept as read).
        vertices_mm: Vec<[f64; 3]>,
    },
}

/// A primitive placed in a link frame.
#[derive(Debug, Clone, PartialEq)]
pub struct PlacedShape {
    /// The geometry.
    pub primitive: Primitive,
    /// Pose of the primitive in the link frame (translation in mm).
    pub link_from_shape_mm: Isometry3<f64>,
}

/// One visual of a link: a placed shape and its URDF material colour.
#[derive(Debug, Clone, PartialEq)]
pub struct Visual {
    /// The geometry and its pose in the link frame.
    pub shape: PlacedShape,
    /// RGBA of the URDF material (inline or named), if it has a colour.
    pub rgba: Option<[u8; 4]>,
}

/// One link.
#[derive(Debug, Clone, PartialEq)]
pub struct LinkModel {
    /// URDF name.
    pub name: String,
    /// Mass, kg.
    pub mass_kg: f64,
    /// Centre of mass in the link frame, mm.
    pub com_mm: [f64; 3],
    /// Principal moments (the URDF's diagonal; off-diagonal terms are ignored), kg*m^2.
    pub inertia_kg_m2: [f64; 3],
    /// Collision shapes.
    pub collisions: Vec<PlacedShape>,
    /// Visual shapes with their colours.
    pub visuals: Vec<Visual>,
    /// Tactile matrix carried by this link, if any.
    pub matrix: Option<Matrix>,
}

impl LinkModel {
    /// Whether this link is a fingertip (distal) with a pad to collide: the one that rides on
    /// a spring in the simulator.
    pub(crate) fn has_fingertip_pad(&self) -> bool {
        self.matrix.is_some_and(|m| m.part() == PadPart::Distal) && !self.collisions.is_empty()
    }
}

/// The coupling of a mimic joint to its leader: q = multiplier * q_leader + offset.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MimicModel {
    /// Index of the leader joint in [`HandModel::joints`].
    pub leader: usize,
    /// Multiplier.
    pub multiplier: f64,
    /// Offset, rad.
    pub offset_rad: f64,
}

/// One joint.
#[derive(Debug, Clone, PartialEq)]
pub struct JointModel {
    /// URDF name.
    pub name: String,
    /// Parent link index.
    pub parent: usize,
    /// Child link index.
    pub child: usize,
    /// Pose of the joint frame in the parent link frame (translation in mm).
    pub parent_from_joint_mm: Isometry3<f64>,
    /// Unit rotation axis in the joint frame; `None` for a fixed joint.
    pub axis: Option<Vector3<f64>>,
    /// Position limits, rad.
    pub limits_rad: [f64; 2],
    /// Coupling to a leader joint.
    pub mimic: Option<MimicModel>,
    /// The SDH axis this joint is, if it is one.
    pub sdh_axis: Option<Axis>,
}

/// The whole hand: links (index 0 is the root, the palm), joints in parent-before-child
/// order, and which joint is which SDH axis.
#[derive(Debug, Clone, PartialEq)]
pub struct HandModel {
    /// Links; index 0 is the root.
    pub links: Vec<LinkModel>,
    /// Joints sorted so that every joint's parent link is reached before its child.
    pub joints: Vec<JointModel>,
    /// Joint index of each SDH axis, firmware order.
    pub axis_joints: [usize; NUM_AXES],
}

/// The URDF joint name of an SDH axis (`base_joint`, `f1_proximal_joint`, ...).
pub fn axis_joint_name(axis: Axis) -> String {
    format!("{}_joint", axis.name())
}

/// Tactile matrix of a link by its name.
pub fn link_matrix(name: &str) -> Option<Matrix> {
    match name {
        "f1_proximal_link" => Some(Matrix::F1Proximal),
        "f1_distal_link" => Some(Matrix::F1Distal),
        "thumb_proximal_link" => Some(Matrix::ThumbProximal),
        "thumb_distal_link" => Some(Matrix::ThumbDistal),
        "f2_proximal_link" => Some(Matrix::F2Proximal),
        "f2_distal_link" => Some(Matrix::F2Distal),
        _ => None,
    }
}

fn pose_mm(p: &urdf_rs::Pose) -> Isometry3<f64> {
    let [x, y, z] = p.xyz.0;
    let [r, pi, ya] = p.rpy.0;
    Isometry3::from_parts(
        Translation3::new(x * 1000.0, y * 1000.0, z * 1000.0),
        UnitQuaternion::from_euler_angles(r, pi, ya),
    )
}

fn primitive(
    link: &str,
    g: &urdf_rs::Geometry,
    meshes: &dyn Fn(&str) -> Option<Vec<u8>>,
) -> Result<Primitive, ModelError> {
    Ok(match g {
        urdf_rs::Geometry::Box { size } => Primitive::Box {
            half_extents_mm: size.0.map(|s| s * 500.0),
        },
        urdf_rs::Geometry::Cylinder { radius, length } => Primitive::Cylinder {
            radius_mm: radius * 1000.0,
            length_mm: length * 1000.0,
        },
        urdf_rs::Geometry::Capsule { radius, .. } | urdf_rs::Geometry::Sphere { radius } => {
            Primitive::Sphere {
                radius_mm: radius * 1000.0,
            }
        }
        urdf_rs::Geometry::Mesh { filename, scale } => {
            let bytes = meshes(filename).ok_or_else(|| ModelError::MissingMesh {
                link: link.to_owned(),
                file: filename.clone(),
            })?;
            let s = scale.as_ref().map_or([1.0; 3], |v| v.0);
            let triangles =
                parse_stl(&bytes, Path::new(filename)).map_err(|source| ModelError::Mesh {
                    file: filename.clone(),
                    source,
                })?;
            let vertices_mm = triangles
                .iter()
                .flatten()
                .map(|v| v.map(|x| f64::from(x) * 1000.0))
                .map(|v| [v[0] * s[0], v[1] * s[1], v[2] * s[2]])
                .collect();
            Primitive::ConvexMesh {
                file: filename.clone(),
                vertices_mm,
            }
        }
    })
}

/// The colour of a visual's material: its own `<color>`, else the named robot-level
/// material's.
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

fn joint_kind_name(t: &urdf_rs::JointType) -> &'static str {
    match t {
        urdf_rs::JointType::Revolute => "revolute",
        urdf_rs::JointType::Continuous => "continuous",
        urdf_rs::JointType::Prismatic => "prismatic",
        urdf_rs::JointType::Fixed => "fixed",
        urdf_rs::JointType::Floating => "floating",
        urdf_rs::JointType::Planar => "planar",
        urdf_rs::JointType::Spherical => "spherical",
    }
}

impl HandModel {
    /// The shipped SDH2 model. It is parsed once per process (every simulated run starts
    /// from it); each call returns a copy of that parse.
    pub fn sdh2() -> Result<HandModel, ModelError> {
        static SDH2: OnceLock<HandModel> = OnceLock::new();
        if let Some(model) = SDH2.get() {
            return Ok(model.clone());
        }
        // The embedded files are fixed: a parse that fails once fails every time, so only a
        // success is kept.
        let model = HandModel::from_urdf_str(SDH2_URDF, &|file| {
            (file == "sdh2_fingertip.stl").then(|| SDH2_FINGERTIP_STL.to_vec())
        })?;
        Ok(SDH2.get_or_init(|| model).clone())
    }

    /// Load a URDF file; its mesh files are read relative to the URDF's directory
    /// (`file://` names too; `package://` and other URLs are missing meshes).
    pub fn load(path: &Path) -> Result<HandModel, ModelError> {
        let text = std::fs::read_to_string(path).map_err(|source| ModelError::Read {
            path: path.to_path_buf(),
            source,
        })?;
        let dir = path.parent().unwrap_or(Path::new("."));
        let meshes = |file: &str| {
            let local = file.strip_prefix("file://").unwrap_or(file);
            if local.contains("://") {
                return None;
            }
            std::fs::read(dir.join(local)).ok()
        };
        HandModel::from_urdf_str(&text, &meshes).map_err(|e| ModelError::InFile {
            path: path.to_path_buf(),
            source: Box::new(e),
        })
    }

    /// Parse a URDF; `meshes` returns the bytes of a mesh file named in it.
    pub fn from_urdf_str(
        text: &str,
        meshes: &dyn Fn(&str) -> Option<Vec<u8>>,
    ) -> Result<HandModel, ModelError> {
        let robot = urdf_rs::read_from_string(text)?;
        let mut links = Vec::with_capacity(robot.links.len());
        for l in &robot.links {
            let m = l.inertial.mass.value;
            if !(m.is_finite() && m > 0.0) {
                return Err(ModelError::BadInertial {
                    link: l.name.clone(),
                    what: "mass",
                });
            }
            let i = &l.inertial.inertia;
            let inertia = [i.ixx, i.iyy, i.izz];
            if inertia.iter().any(|v| !(v.is_finite() && *v > 0.0)) {
                return Err(ModelError::BadInertial {
                    link: l.name.clone(),
                    what: "inertia",
                });
            }
            let place = |origin: &urdf_rs::Pose,
                         g: &urdf_rs::Geometry|
             -> Result<PlacedShape, ModelError> {
                Ok(PlacedShape {
                    primitive: primitive(&l.name, g, meshes)?,
                    link_from_shape_mm: pose_mm(origin),
                })
            };
            links.push(LinkModel {
                name: l.name.clone(),
                mass_kg: m,
                com_mm: l.inertial.origin.xyz.0.map(|v| v * 1000.0),
                inertia_kg_m2: inertia,
                collisions: l
                    .collision
                    .iter()
                    .map(|c| place(&c.origin, &c.geometry))
                    .collect::<Result<_, _>>()?,
                visuals: l
                    .visual
                    .iter()
                    .map(|v| {
                        Ok(Visual {
                            shape: place(&v.origin, &v.geometry)?,
                            rgba: material_rgba(v.material.as_ref(), &robot.materials),
                        })
                    })
                    .collect::<Result<_, ModelError>>()?,
                matrix: link_matrix(&l.name),
            });
        }
        let link_index = |joint: &str, name: &str| {
            links
                .iter()
                .position(|l| l.name == name)
                .ok_or_else(|| ModelError::UnknownLink {
                    joint: joint.to_owned(),
                    link: name.to_owned(),
                })
        };
        let mut joints = Vec::with_capacity(robot.joints.len());
        for j in &robot.joints {
            let axis = match j.joint_type {
                urdf_rs::JointType::Revolute => {
                    let a = Vector3::from(j.axis.xyz.0);
                    Some(
                        a.try_normalize(1e-12)
                            .ok_or_else(|| ModelError::UnsupportedJoint {
                                joint: j.name.clone(),
                                kind: "revolute with a zero axis",
                            })?,
                    )
                }
                urdf_rs::JointType::Fixed => None,
                ref other => {
                    return Err(ModelError::UnsupportedJoint {
                        joint: j.name.clone(),
                        kind: joint_kind_name(other),
                    });
                }
            };
            joints.push(JointModel {
                name: j.name.clone(),
                parent: link_index(&j.name, &j.parent.link)?,
                child: link_index(&j.name, &j.child.link)?,
                parent_from_joint_mm: pose_mm(&j.origin),
                axis,
                limits_rad: [j.limit.lower, j.limit.upper],
                mimic: None,
                sdh_axis: Axis::ALL
                    .into_iter()
                    .find(|&a| axis_joint_name(a) == j.name),
            });
        }
        let joints = tree_order(&links, joints)?;
        let mut joints = joints;
        for (k, j) in robot.joints.iter().enumerate() {
            let Some(mimic) = &j.mimic else { continue };
            let follower = joints.iter().position(|x| x.name == j.name).unwrap_or(k);
            let leader = joints
                .iter()
                .position(|x| x.name == mimic.joint && x.axis.is_some())
                .ok_or_else(|| ModelError::BadMimic {
                    joint: j.name.clone(),
                    leader: mimic.joint.clone(),
                })?;
            joints[follower].mimic = Some(MimicModel {
                leader,
                multiplier: mimic.multiplier.unwrap_or(1.0),
                offset_rad: mimic.offset.unwrap_or(0.0),
            });
        }
        let mut axis_joints = [0usize; NUM_AXES];
        for a in Axis::ALL {
            axis_joints[a.index()] = joints
                .iter()
                .position(|j| j.sdh_axis == Some(a) && j.axis.is_some() && j.mimic.is_none())
                .ok_or_else(|| ModelError::MissingAxis {
                    axis: a,
                    joint: axis_joint_name(a),
                })?;
        }
        Ok(HandModel {
            links,
            joints,
            axis_joints,
        })
    }

    /// Number of actuated (revolute, non-mimic) joints.
    pub fn actuated_joints(&self) -> usize {
        self.joints
            .iter()
            .filter(|j| j.axis.is_some() && j.mimic.is_none())
            .count()
    }

    /// Index of a link by name.
    pub fn link(&self, name: &str) -> Option<usize> {
        self.links.iter().position(|l| l.name == name)
    }
}

/// Put the root (the only link that is nobody's child) at index 0 by construction check, and
/// sort the joints breadth-first from it.
fn tree_order(links: &[LinkModel], joints: Vec<JointModel>) -> Result<Vec<JointModel>, ModelError> {
    let mut is_child = vec![false; links.len()];
    for j in &joints {
        if std::mem::replace(&mut is_child[j.child], true) {
            return Err(ModelError::NotATree {
                detail: format!("link `{}` has two parents", links[j.child].name),
            });
        }
    }
    let roots: Vec<usize> = (0..links.len()).filter(|&i| !is_child[i]).collect();
    if roots != [0] {
        return Err(ModelError::NotATree {
            detail: format!(
                "expected exactly one root, listed first; found {} roots",
                roots.len()
            ),
        });
    }
    let mut ordered = Vec::with_capacity(joints.len());
    let mut frontier = vec![0usize];
    let mut remaining = joints;
    while let Some(parent) = frontier.pop() {
        let (now, later): (Vec<_>, Vec<_>) =
            remaining.into_iter().partition(|j| j.parent == parent);
        remaining = later;
        for j in now {
            frontier.push(j.child);
            ordered.push(j);
        }
    }
    if !remaining.is_empty() {
        return Err(ModelError::NotATree {
            detail: "some joints are not reachable from the root".to_owned(),
        });
    }
    Ok(ordered)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The cached model is the parse it replaces, on the first call and on every later one.
    #[test]
    fn the_cached_model_equals_a_fresh_parse() {
        let fresh = HandModel::from_urdf_str(SDH2_URDF, &|file| {
            (file == "sdh2_fingertip.stl").then(|| SDH2_FINGERTIP_STL.to_vec())
        })
        .expect("the shipped URDF parses");
        for _ in 0..2 {
            assert_eq!(HandModel::sdh2().expect("the shipped model"), fresh);
        }
    }
}
