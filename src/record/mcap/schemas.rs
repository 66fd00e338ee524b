//! The ROS 2 message definitions of the exported topics, in MCAP's `ros2msg` schema encoding:
//! the type's `.msg` text, then every type it uses, each after a line of 80 `=` and
//! `MSG: package/Type`.
//!
//! `sensor_msgs`, `std_msgs`, `geometry_msgs`, `tf2_msgs` and `builtin_interfaces` are the ROS 2
//! definitions (comments and constants left out); `schunk_sdh` is the ipa320 driver's own
//! (`schunk_sdh/msg/*.msg`, written there with ROS 1's implicit `Header`); `sdh2_testbed` is
//! this testbed's.

const SEPARATOR: &str =
    "================================================================================";

const TIME: &str = "int32 sec\nuint32 nanosec\n";
const HEADER: &str = "builtin_interfaces/Time stamp\nstring frame_id\n";
const VECTOR3: &str = "float64 x\nfloat64 y\nfloat64 z\n";
const QUATERNION: &str = "float64 x\nfloat64 y\nfloat64 z\nfloat64 w\n";
const POINT: &str = "float64 x\nfloat64 y\nfloat64 z\n";
const TRANSFORM: &str = "geometry_msgs/Vector3 translation\ngeometry_msgs/Quaternion rotation\n";
const TRANSFORM_STAMPED: &str =
    "std_msgs/Header header\nstring child_frame_id\ngeometry_msgs/Transform transform\n";
const POINT_FIELD: &str = "string name\nuint32 offset\nuint8 datatype\nuint32 count\n";

/// `sensor_msgs/msg/JointState`.
pub const JOINT_STATE: &str = "std_msgs/Header header\nstring[] name\nfloat64[] position\nfloat64[] velocity\nfloat64[] effort\n";
/// `schunk_sdh/msg/TactileSensor`.
pub const TACTILE_SENSOR: &str =
    "std_msgs/Header header\nschunk_sdh/TactileMatrix[] tactile_matrix\n";
const TACTILE_MATRIX: &str =
    "uint32 matrix_id\nint16 cells_x\nint16 cells_y\nint16[] tactile_array\n";
/// `schunk_sdh/msg/PressureArrayList`.
pub const PRESSURE_ARRAY_LIST: &str =
    "std_msgs/Header header\nschunk_sdh/PressureArray[] pressure_list\n";
const PRESSURE_ARRAY: &str =
    "string sensor_name\nuint16 cells_x\nuint16 cells_y\nfloat64[] pressure\n";
/// `tf2_msgs/msg/TFMessage`.
pub const TF_MESSAGE: &str = "geometry_msgs/TransformStamped[] transforms\n";
/// `sensor_msgs/msg/PointCloud2`.
pub const POINT_CLOUD2: &str = "std_msgs/Header header\nuint32 height\nuint32 width\nsensor_msgs/PointField[] fields\nbool is_bigendian\nuint32 point_step\nuint32 row_step\nuint8[] data\nbool is_dense\n";
/// `sdh2_testbed/msg/Step`: one accepted manipulation step of the controller.
pub const STEP: &str = "\
std_msgs/Header header
uint32 k
float64 qc
float64[4] joints_deg
float64[4] targets_deg
float64 grasp_force_n
float64[2] pad_force_n
float64[2] cgx_mm
geometry_msgs/Point[2] contacts
float64 distance_mm
float64 commanded_distance_mm
float64 planned_distance_mm
";
/// `sdh2_testbed/msg/Tick`: the per-tick quality inputs the controller saw.
pub const TICK: &str = "\
std_msgs/Header header
bool[2] in_contact
float64[2] cgx_mm
float64[2] cgy_mm
float64[2] force_n
float64[2] area_mm2
float64[7] targets_rad
";

/// The definitions other types refer to, by their `package/Type` name.
const DEPENDENCIES: [(&str, &str); 10] = [
    ("std_msgs/Header", HEADER),
    ("builtin_interfaces/Time", TIME),
    ("geometry_msgs/TransformStamped", TRANSFORM_STAMPED),
    ("geometry_msgs/Transform", TRANSFORM),
    ("geometry_msgs/Vector3", VECTOR3),
    ("geometry_msgs/Quaternion", QUATERNION),
    ("geometry_msgs/Point", POINT),
    ("sensor_msgs/PointField", POINT_FIELD),
    ("schunk_sdh/TactileMatrix", TACTILE_MATRIX),
    ("schunk_sdh/PressureArray", PRESSURE_ARRAY),
];

/// Type names a definition's fields use (`pkg/Type` words in the field-type position).
fn used_types(text: &str) -> Vec<&str> {
    text.lines()
        .filter_map(|l| l.split_whitespace().next())
        .map(|t| t.split('[').next().unwrap_or(t))
        .filter(|t| t.contains('/'))
        .collect()
}

/// The full `ros2msg` schema of `text`: it, then each type it uses (transitively), once.
pub fn schema(text: &str) -> String {
    let mut out = text.to_string();
    let mut done: Vec<&str> = Vec::new();
    let mut todo: Vec<&str> = used_types(text);
    while let Some(name) = todo.first().copied() {
        todo.remove(0);
        if done.contains(&name) {
            continue;
        }
        done.push(name);
        if let Some((_, dep)) = DEPENDENCIES.iter().find(|(n, _)| *n == name) {
            out.push_str(SEPARATOR);
            out.push_str("\nMSG: ");
            out.push_str(name);
            out.push('\n');
            out.push_str(dep);
            todo.extend(used_types(dep));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_used_type_is_defined() {
        for text in [
            JOINT_STATE,
            TACTILE_SENSOR,
            PRESSURE_ARRAY_LIST,
            TF_MESSAGE,
            POINT_CLOUD2,
            STEP,
            TICK,
        ] {
            let full = schema(text);
            for t in used_types(&full) {
                assert!(
                    full.contains(&format!("MSG: {t}\n")),
                    "{t} is used but not defined in\n{full}"
                );
            }
        }
    }

    #[test]
    fn tf_pulls_in_its_whole_tree_once() {
        let s = schema(TF_MESSAGE);
        assert_eq!(s.matches("MSG: builtin_interfaces/Time\n").count(), 1);
        assert_eq!(s.matches(SEPARATOR).count(), 6);
    }
}
