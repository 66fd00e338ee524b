//! [`Recorder::log_tick`]: the per-tick scene and physics time series on `sim_time`.

use super::draw::{display_full_scale, friction_cone_strips, tactile_counts, tactile_rgba};
use super::error::RecordError;
use super::paths;
use super::recorder::{Recorder, SIM_TIME_TIMELINE};
use super::scene::TickSample;
use super::setup::{M_PER_MM, transform_mm};
use crate::backend::ObjectState;
use crate::hand::{Axis, Finger, PadPart};
use crate::kinematics;
use crate::tactile::{CELLS_X, MAX_VALUE, Matrix, MatrixLayout};

/// Slack when comparing tick times, s (ticks a float rounding short of the interval count).
const TICK_TIME_EPS_S: f64 = 1e-9;
/// Drawn length of a sensed normal, m.
const NORMAL_ARROW_M: f64 = 0.015;
/// Drawn height of a friction cone, m.
const CONE_HEIGHT_M: f64 = 0.02;
/// Drawn length of a solver contact force per newton, m/N.
const SOLVER_ARROW_M_PER_N: f64 = 0.005;
/// Radius of a sensed contact point, m.
const CONTACT_POINT_RADIUS_M: f32 = 0.0015;
/// Colours of f1 and f2.
const FINGER_RGBA: [[u8; 4]; 2] = [[230, 90, 60, 255], [70, 140, 240, 255]];

fn f32s(v: [f64; 3]) -> [f32; 3] {
    v.map(|c| c as f32)
}

fn finite(v: &[f64]) -> bool {
    v.iter().all(|c| c.is_finite())
}

/// A contact in the paper's plane y0 = 0: point (m) and outward normal.
struct SensedContact {
    finger: Finger,
    point_m: [f64; 3],
    normal: [f64; 3],
}

impl Recorder {
    /// Log one control tick on the `sim_time` timeline, unless the last logged tick is less
    /// than the tick interval ago (see [`Recorder::set_tick_interval_s`]). Non-finite values
    /// are left out rather than drawn; a fingertip contact the kinematics cannot place is not
    /// drawn.
    pub fn log_tick(&mut self, tick: &TickSample<'_>) -> Result<(), RecordError> {
        if tick.sim_time_s.is_finite() {
            // The clock advances even for a skipped tick, so a following step is logged at
            // its true time.
            self.rec
                .set_duration_secs(SIM_TIME_TIMELINE, tick.sim_time_s);
            if let Some(last) = self.last_tick_s
                && tick.sim_time_s >= last
                && tick.sim_time_s - last < self.tick_interval_s - TICK_TIME_EPS_S
            {
                return Ok(());
            }
            self.last_tick_s = Some(tick.sim_time_s);
        }
        self.log_hand_pose(tick)?;
        if let Some(object) = &tick.object {
            self.log_object(object)?;
        }
        let sensed = self.log_pads(tick)?;
        self.log_sensed_contacts(&sensed)?;
        self.log_solver_contacts(tick)?;
        if self.last_frame_ms != Some(tick.frame.timestamp_ms) {
            self.log_tactile(tick)?;
            self.last_frame_ms = Some(tick.frame.timestamp_ms);
        }
        for axis in Axis::ALL {
            self.scalar(
                &paths::joint_actual(axis),
                tick.joints.get(axis).to_degrees(),
            )?;
            self.scalar(
                &paths::joint_target(axis),
                tick.targets.get(axis).to_degrees(),
            )?;
        }
        Ok(())
    }

    fn log_hand_pose(&self, tick: &TickSample<'_>) -> Result<(), RecordError> {
        let Some(hand) = &self.hand else {
            return Ok(());
        };
        if !tick.joints.is_finite() {
            return Ok(());
        }
        let poses = hand.palm_from_links_mm(&tick.joints);
        for (link, pose) in hand.links.iter().zip(&poses) {
            self.log(&paths::link(&link.name), &transform_mm(pose))?;
        }
        Ok(())
    }

    fn log_object(&self, object: &ObjectState) -> Result<(), RecordError> {
        let p = object.position_mm;
        let q = object.orientation_xyzw;
        let q_norm = q.iter().map(|c| c * c).sum::<f64>().sqrt();
        if finite(&p) && finite(&q) && q_norm > 1e-9 {
            let q = q.map(|c| (c / q_norm) as f32);
            self.log(
                paths::OBJECT,
                &rerun::Transform3D::from_translation_rotation(
                    p.map(|c| (c * M_PER_MM) as f32),
                    rerun::Quaternion::from_xyzw(q),
                ),
            )?;
            let height_mm: f64 = p.iter().zip(self.up).map(|(a, b)| a * b).sum();
            self.scalar(paths::OBJECT_HEIGHT, height_mm)?;
        }
        let speed_mm_s = object
            .velocity_mm_s
            .iter()
            .map(|c| c * c)
            .sum::<f64>()
            .sqrt();
        self.scalar(paths::OBJECT_SPEED, speed_mm_s)
    }

    /// Pad force and barycenter scalars; returns the contacts the kinematics can place.
    fn log_pads(&self, tick: &TickSample<'_>) -> Result<Vec<SensedContact>, RecordError> {
        let planar = tick.joints.planar();
        let mut sensed = Vec::with_capacity(2);
        for finger in Finger::BOTH {
            let i = finger.index();
            let pad = &tick.pads[i];
            self.scalar(paths::PAD_FORCE[i], pad.force_n)?;
            if !pad.in_contact {
                continue;
            }
            self.scalar(paths::PAD_CGX[i], pad.cgx_mm)?;
            let (prox, dist) = planar.finger(finger);
            if let Ok(c) = kinematics::fk(finger, prox, dist, pad.cgx_mm) {
                let point_m = [c.point.x * M_PER_MM, 0.0, c.point.y * M_PER_MM];
                let normal = [c.normal.x, 0.0, c.normal.y];
                if finite(&point_m) && finite(&normal) {
                    sensed.push(SensedContact {
                        finger,
                        point_m,
                        normal,
                    });
                }
            }
        }
        Ok(sensed)
    }

    /// Sensed points, normals and friction cones (empty batches clear the previous tick's).
    fn log_sensed_contacts(&self, sensed: &[SensedContact]) -> Result<(), RecordError> {
        let color = |c: &SensedContact| {
            let [r, g, b, a] = FINGER_RGBA[c.finger.index()];
            rerun::Color::from_unmultiplied_rgba(r, g, b, a)
        };
        let points: Vec<[f32; 3]> = sensed.iter().map(|c| f32s(c.point_m)).collect();
        let colors: Vec<rerun::Color> = sensed.iter().map(color).collect();
        let labels: Vec<&str> = sensed.iter().map(|c| c.finger.name()).collect();
        self.log(
            paths::SENSED_CONTACTS,
            &rerun::Points3D::new(points.clone())
                .with_radii([CONTACT_POINT_RADIUS_M])
                .with_colors(colors.clone())
                .with_labels(labels),
        )?;
        let normals: Vec<[f32; 3]> = sensed
            .iter()
            .map(|c| f32s(c.normal.map(|n| n * NORMAL_ARROW_M)))
            .collect();
        self.log(
            paths::SENSED_NORMALS,
            &rerun::Arrows3D::from_vectors(normals)
                .with_origins(points)
                .with_colors(colors.clone()),
        )?;
        let mut strips = Vec::new();
        let mut strip_colors = Vec::new();
        for c in sensed {
            let cone = friction_cone_strips(
                c.point_m,
                c.normal,
                self.friction_coefficient,
                CONE_HEIGHT_M,
            );
            strip_colors.extend(std::iter::repeat_n(color(c), cone.len()));
            strips.extend(cone);
        }
        self.log(
            paths::FRICTION_CONES,
            &rerun::LineStrips3D::new(strips).with_colors(strip_colors),
        )
    }

    fn log_solver_contacts(&self, tick: &TickSample<'_>) -> Result<(), RecordError> {
        let valid = tick
            .solver_contacts
            .iter()
            .filter(|c| finite(&c.point_mm) && finite(&c.normal) && c.force_n.is_finite());
        let mut origins = Vec::new();
        let mut vectors = Vec::new();
        let mut total_n = 0.0;
        for c in valid {
            origins.push(c.point_mm.map(|v| (v * M_PER_MM) as f32));
            vectors.push(
                c.normal
                    .map(|n| (n * c.force_n * SOLVER_ARROW_M_PER_N) as f32),
            );
            total_n += c.force_n;
        }
        self.log(
            paths::SOLVER_CONTACTS,
            &rerun::Arrows3D::from_vectors(vectors)
                .with_origins(origins)
                .with_colors([rerun::Color::from_rgb(250, 220, 60)]),
        )?;
        self.scalar(paths::SOLVER_FORCE, total_n)
    }

    fn log_tactile(&self, tick: &TickSample<'_>) -> Result<(), RecordError> {
        // Each fingertip pad's raw counts, read once for the scale, the image and the tensor.
        let pads: Vec<(usize, MatrixLayout, Vec<u16>)> = Finger::BOTH
            .iter()
            .map(|&f| {
                let layout = Matrix::of(f, PadPart::Distal).layout();
                (f.index(), layout, tactile_counts(tick.frame, &layout))
            })
            .collect();
        // Both pads on one scale, so that their images compare.
        let full_scale = display_full_scale(pads.iter().flat_map(|(_, _, c)| c.iter().copied()));
        for (i, layout, counts) in pads {
            let resolution = [CELLS_X as u32, layout.cells_y as u32];
            self.log(
                paths::TACTILE[i],
                &rerun::Image::from_rgba32(
                    tactile_rgba(tick.frame, &layout, full_scale),
                    resolution,
                ),
            )?;
            let shape = vec![layout.cells_y as u64, CELLS_X as u64];
            let data = rerun::TensorData::new(shape, rerun::TensorBuffer::U16(counts.into()));
            self.log(
                paths::TACTILE_COUNTS[i],
                &rerun::Tensor::new(data)
                    .with_dim_names(["row", "col"])
                    .with_value_range([0.0, f64::from(MAX_VALUE)]),
            )?;
        }
        Ok(())
    }
}
