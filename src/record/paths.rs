//! Entity paths of the recording and the static style of its time series.

use crate::hand::Axis;

/// Root of the 3D scene: the paper's world frame, metres.
pub const WORLD: &str = "world";
/// The hand; carries the static palm-to-world transform.
pub const HAND: &str = "world/hand";
/// The object's body frame (pose per tick).
pub const OBJECT: &str = "world/object";
/// The object's geometry (static, with a static shape-in-body transform).
pub const OBJECT_SHAPE: &str = "world/object/shape";
/// Gravity arrow.
pub const GRAVITY: &str = "world/gravity";
/// Contact points sensed by the fingertip pads.
pub const SENSED_CONTACTS: &str = "world/contacts/sensed";
/// Outward sensor normals at the sensed contacts.
pub const SENSED_NORMALS: &str = "world/contacts/normals";
/// Friction cones at the sensed contacts.
pub const FRICTION_CONES: &str = "world/contacts/friction_cones";
/// Contact forces reported by the physics engine.
pub const SOLVER_CONTACTS: &str = "world/contacts/solver";
/// Fingertip tactile images of f1 and f2 (matrices 1 and 5), colour-mapped, mask transparent.
pub const TACTILE: [&str; 2] = ["tactile/f1_tip", "tactile/f2_tip"];
/// Raw 12-bit fingertip matrices of f1 and f2 as tensors (inactive cells 0).
pub const TACTILE_COUNTS: [&str; 2] = ["tactile_counts/f1_tip", "tactile_counts/f2_tip"];
/// Markdown description of the run.
pub const RUN_INFO: &str = "run_info";

/// Qc per step.
pub const STEP_QC: &str = "step/qc";
/// The driving quality measure per step.
pub const STEP_QUALITY: &str = "step/quality";
/// Every built-in single measure per step (order of `grasp::BaseMeasure::ALL`).
pub const STEP_MEASURES: [&str; 4] = [
    "step/measures/comfort",
    "step/measures/friction_margin",
    "step/measures/manipulability",
    "step/measures/joint_limit_distance",
];
/// The independent finger's gradient (proximal, distal) per step, per rad: online estimate.
pub const STEP_GRADIENT_ESTIMATE: [&str; 2] = [
    "step/gradient/estimate/proximal",
    "step/gradient/estimate/distal",
];
/// The same from the measure's closed form.
pub const STEP_GRADIENT_TRUE: [&str; 2] =
    ["step/gradient/true/proximal", "step/gradient/true/distal"];
/// theta2, theta3, theta5, theta6 per step, deg.
pub const STEP_JOINTS: [&str; 4] = [
    "step/joints_deg/theta2",
    "step/joints_deg/theta3",
    "step/joints_deg/theta5",
    "step/joints_deg/theta6",
];
/// Commanded theta2, theta3, theta5, theta6 per step, deg.
pub const STEP_TARGETS: [&str; 4] = [
    "step/targets_deg/theta2",
    "step/targets_deg/theta3",
    "step/targets_deg/theta5",
    "step/targets_deg/theta6",
];
/// Grasp force per step, N.
pub const STEP_GRASP_FORCE: &str = "step/grasp_force_n";
/// Pad forces per step, N.
pub const STEP_PAD_FORCE: [&str; 2] = ["step/pad_force_n/f1", "step/pad_force_n/f2"];
/// Barycenters per step, mm.
pub const STEP_CGX: [&str; 2] = ["step/cgx_mm/f1", "step/cgx_mm/f2"];
/// d_k per step, mm.
pub const STEP_DISTANCE: &str = "step/distance_mm/d";
/// Commanded contact distance per step, mm.
pub const STEP_COMMANDED_DISTANCE: &str = "step/distance_mm/commanded";

/// Fingertip pad forces per tick, N.
pub const PAD_FORCE: [&str; 2] = ["physics/pad_force_n/f1", "physics/pad_force_n/f2"];
/// Fingertip barycenters per tick (only while in contact), mm.
pub const PAD_CGX: [&str; 2] = ["physics/cgx_mm/f1", "physics/cgx_mm/f2"];
/// Object height against gravity, mm.
pub const OBJECT_HEIGHT: &str = "physics/object/height_mm";
/// Object speed, mm/s.
pub const OBJECT_SPEED: &str = "physics/object/speed_mm_s";
/// Sum of the physics engine's contact forces, N.
pub const SOLVER_FORCE: &str = "physics/solver_force_n";

/// Measured angle of an axis per tick, deg.
pub fn joint_actual(axis: Axis) -> String {
    format!("physics/joints_deg/{}/actual", axis.name())
}

/// Commanded angle of an axis per tick, deg.
pub fn joint_target(axis: Axis) -> String {
    format!("physics/joints_deg/{}/target", axis.name())
}

/// A link's frame (its pose in the palm frame per tick).
pub fn link(name: &str) -> String {
    format!("{HAND}/{name}")
}

/// The URDF's own visuals of a link (the collision primitives and the generated fingertip),
/// hidden in the default layout where the vendor mesh stands in for them.
pub fn link_primitives(link_name: &str) -> String {
    format!("{HAND}/{link_name}/primitives")
}

/// One URDF visual of a link (static geometry with its static pose in the link frame).
pub fn link_visual(link_name: &str, k: usize) -> String {
    format!("{}/visual_{k}", link_primitives(link_name))
}

/// The vendor's visual mesh of a link (static, with its visual origin as static pose).
pub fn link_mesh(link_name: &str) -> String {
    format!("{HAND}/{link_name}/mesh")
}

/// Name and colour of one time series.
pub struct SeriesStyle {
    /// The entity that carries the scalar.
    pub entity: String,
    /// Legend name.
    pub name: String,
    /// Colour, or the viewer's choice.
    pub rgb: Option<[u8; 3]>,
}

/// The paper's joint colours (theta5 is black in the paper; light grey here, because the
/// viewer's background is dark).
const JOINT_RGB: [[u8; 3]; 4] = [
    [230, 40, 40],
    [60, 110, 240],
    [200, 200, 200],
    [40, 180, 70],
];
const JOINT_NAMES: [&str; 4] = ["theta2", "theta3", "theta5", "theta6"];
const FINGER_RGB: [[u8; 3]; 2] = [[230, 90, 60], [70, 140, 240]];

/// Styles of every time series, in a fixed order.
pub fn series_styles() -> Vec<SeriesStyle> {
    let style = |entity: &str, name: &str, rgb: Option<[u8; 3]>| SeriesStyle {
        entity: entity.to_string(),
        name: name.to_string(),
        rgb,
    };
    let mut out = vec![
        style(STEP_QC, "Qc", Some([250, 200, 60])),
        style(STEP_GRASP_FORCE, "grasp force F (N)", None),
        style(STEP_DISTANCE, "d (mm)", Some([250, 200, 60])),
        style(
            STEP_COMMANDED_DISTANCE,
            "commanded d (mm)",
            Some([150, 150, 150]),
        ),
        style(OBJECT_HEIGHT, "object height (mm)", None),
        style(OBJECT_SPEED, "object speed (mm/s)", None),
        style(SOLVER_FORCE, "solver contact force (N)", None),
    ];
    for i in 0..4 {
        let name = JOINT_NAMES[i];
        out.push(style(STEP_JOINTS[i], name, Some(JOINT_RGB[i])));
        out.push(style(STEP_TARGETS[i], &format!("{name} target"), None));
    }
    for (i, finger) in ["f1", "f2"].into_iter().enumerate() {
        let rgb = Some(FINGER_RGB[i]);
        out.push(style(STEP_PAD_FORCE[i], &format!("F {finger} (N)"), rgb));
        out.push(style(STEP_CGX[i], &format!("cgx {finger} (mm)"), rgb));
        out.push(style(PAD_FORCE[i], &format!("F {finger} (N)"), rgb));
        out.push(style(PAD_CGX[i], &format!("cgx {finger} (mm)"), rgb));
    }
    for axis in Axis::ALL {
        out.push(style(&joint_actual(axis), axis.name(), None));
        out.push(style(
            &joint_target(axis),
            &format!("{} target", axis.name()),
            None,
        ));
    }
    out
}
