//! Tactile patch model: solver contacts -> DSACON-style frames in the real matrix layout.
//!
//! Pad coordinates (the layout's `cgx` along the pad from its palm-side edge, `cgy` across,
//! 0 on the centre line, + toward link +y, i.e. toward column 5) from a point in the link
//! frame:
//! - proximal pad: face at link x = 15.4 mm, `cgx = z - 21.6`, `cgy = y`;
//! - distal pad: the paper's surface in (x3, y3) = (link z, link x); `cgx` is the arc length
//!   from x3 = 17.5 found by `kinematics::project_onto_surface`, `cgy = y`.
//!
//! Each contact's normal force is spread over the texels with a separable B-spline kernel on
//! the texel grid (see `TactileOptions`), renormalised over the matrix's active cells.

use super::config::{PatchKernel, TactileOptions};
use super::shapes::geometry::{PROXIMAL_PAD_START_Z_MM, PROXIMAL_PAD_X_MM};
use crate::hand::PadPart;
use crate::kinematics::{Vec2, project_onto_surface, surface_point};
use crate::tactile::{
    CELLS_PER_FRAME, CELLS_X, ImperfectSensor, Imperfection, MAX_VALUE, Matrix, MatrixLayout,
    TEXEL_MM, TactileFrame,
};

/// Contacts this far beyond the outer texel edges still count as on the pad (the link hulls
/// are exactly as wide as the pads; this absorbs numerical spill), mm.
const EDGE_TOL_MM: f64 = 1.0;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::Normal;

/// Where a link-frame point lies relative to a pad.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PadCoordinates {
    /// Along the pad from its palm-side edge, mm.
    pub cgx_mm: f64,
    /// Across the pad, mm.
    pub cgy_mm: f64,
    /// Signed distance from the pad surface along its outward normal, mm.
    pub surface_distance_mm: f64,
}

/// Pad coordinates of a point given in the link frame (mm).
pub fn pad_coordinates(part: PadPart, p_link_mm: [f64; 3]) -> PadCoordinates {
    let [x, y, z] = p_link_mm;
    match part {
        PadPart::Proximal => PadCoordinates {
            cgx_mm: z - PROXIMAL_PAD_START_Z_MM,
            cgy_mm: y,
            surface_distance_mm: x - PROXIMAL_PAD_X_MM,
        },
        PadPart::Distal => {
            let proj = project_onto_surface(Vec2::new(z, x));
            PadCoordinates {
                cgx_mm: proj.cgx_mm,
                cgy_mm: y,
                surface_distance_mm: proj.signed_distance_mm,
            }
        }
    }
}

/// The link-frame point (mm) of pad coordinates on the pad surface; `None` off the distal
/// sensor surface.
pub fn pad_point_link_mm(part: PadPart, cgx_mm: f64, cgy_mm: f64) -> Option<[f64; 3]> {
    match part {
        PadPart::Proximal => Some([PROXIMAL_PAD_X_MM, cgy_mm, PROXIMAL_PAD_START_Z_MM + cgx_mm]),
        PadPart::Distal => {
            let s = surface_point(cgx_mm).ok()?;
            Some([s.point.y, cgy_mm, s.point.x])
        }
    }
}

/// Centred cardinal B-spline of the kernel's degree at offset `t` (texels).
fn bspline(kernel: PatchKernel, t: f64) -> f64 {
    let a = t.abs();
    match kernel {
        PatchKernel::Bilinear => (1.0 - a).max(0.0),
        PatchKernel::Quadratic => {
            if a < 0.5 {
                0.75 - a * a
            } else if a < 1.5 {
                0.5 * (1.5 - a) * (1.5 - a)
            } else {
                0.0
            }
        }
        PatchKernel::Cubic => {
            if a < 1.0 {
                2.0 / 3.0 - a * a + 0.5 * a * a * a
            } else if a < 2.0 {
                (2.0 - a).powi(3) / 6.0
            } else {
                0.0
            }
        }
    }
}

fn support_texels(kernel: PatchKernel) -> f64 {
    match kernel {
        PatchKernel::Bilinear => 1.0,
        PatchKernel::Quadratic => 1.5,
        PatchKernel::Cubic => 2.0,
    }
}

/// Index range of cells whose kernel weight can be non-zero around fractional index `u`.
fn cells_around(u: f64, support: f64, n: usize) -> std::ops::Range<usize> {
    let lo = (u - support).ceil().max(0.0);
    let hi = (u + support).floor() + 1.0;
    let hi = hi.clamp(0.0, n as f64);
    if !(lo.is_finite() && hi.is_finite()) || lo >= hi {
        return 0..0;
    }
    lo as usize..hi as usize
}

/// The pads' state: the noiseless load of the current step and the frame held for readers.
pub(crate) struct PatchModel {
    options: TactileOptions,
    rng: ChaCha8Rng,
    noise: Option<Normal<f64>>,
    load_counts: Vec<f64>,
    held: TactileFrame,
    next_frame_s: f64,
    frames_published: u64,
    /// The pads' imperfections and frame delivery; `None` when none is set.
    imperfect: Option<Box<ImperfectSensor>>,
    transduced: Vec<f64>,
}

impl PatchModel {
    pub fn new(options: TactileOptions, seed: u64) -> Self {
        let noise = (options.noise_std_counts > 0.0)
            .then(|| Normal::new(0.0, options.noise_std_counts).ok())
            .flatten();
        PatchModel {
            options,
            rng: ChaCha8Rng::seed_from_u64(seed),
            noise,
            load_counts: vec![0.0; CELLS_PER_FRAME],
            held: TactileFrame::default(),
            next_frame_s: 0.0,
            frames_published: 0,
            imperfect: (!options.imperfections.is_none()).then(|| {
                Box::new(ImperfectSensor::new(
                    options.imperfections,
                    seed,
                    1.0 / options.frame_rate_hz,
                ))
            }),
            transduced: Vec::new(),
        }
    }

    /// Forget the previous step's load.
    pub fn clear(&mut self) {
        self.load_counts.iter_mut().for_each(|v| *v = 0.0);
    }

    /// Add a normal force at pad coordinates (`cgx`, `cgy`) of matrix `m`. The kernel weights
    /// are renormalised over the active cells of the matrix, so the whole force is deposited
    /// (near the edges and the masked corners this pulls the barycenter inward by up to half a
    /// texel). A contact outside the sensing area (beyond the texels' outer edges) is not
    /// sensed. Returns the force deposited, N.
    pub fn deposit(&mut self, m: &MatrixLayout, cgx_mm: f64, cgy_mm: f64, force_n: f64) -> f64 {
        if !(force_n.is_finite() && force_n > 0.0 && cgx_mm.is_finite() && cgy_mm.is_finite()) {
            return 0.0;
        }
        let half_width = 0.5 * CELLS_X as f64 * TEXEL_MM;
        let length = m.cells_y as f64 * TEXEL_MM;
        if !(-EDGE_TOL_MM..=length + EDGE_TOL_MM).contains(&cgx_mm)
            || cgy_mm.abs() > half_width + EDGE_TOL_MM
        {
            return 0.0;
        }
        let k = self.options.patch_kernel;
        let s = support_texels(k);
        let u_row = m.cgx_row(cgx_mm);
        let u_col = MatrixLayout::cgy_col(cgy_mm);
        let mut cells = [(0usize, 0.0f64); 16];
        let (mut n, mut w_sum) = (0usize, 0.0);
        for row in cells_around(u_row, s, m.cells_y) {
            let wr = bspline(k, row as f64 - u_row);
            for col in cells_around(u_col, s, CELLS_X) {
                let w = wr * bspline(k, col as f64 - u_col);
                if w > 0.0 && m.is_active(row, col) && n < cells.len() {
                    cells[n] = (m.offset + row * CELLS_X + col, w);
                    n += 1;
                    w_sum += w;
                }
            }
        }
        if w_sum <= 0.0 {
            return 0.0;
        }
        let counts = force_n / self.options.newtons_per_count / w_sum;
        for &(i, w) in &cells[..n] {
            self.load_counts[i] += w * counts;
        }
        force_n
    }

    /// Add `counts` to one cell (frame index).
    pub fn add_counts(&mut self, cell: usize, counts: f64) {
        if let Some(v) = self.load_counts.get_mut(cell)
            && counts.is_finite()
        {
            *v += counts.max(0.0);
        }
    }

    /// Calibration of the model, N per count.
    pub fn newtons_per_count(&self) -> f64 {
        self.options.newtons_per_count
    }

    /// True when a new frame is due at `time_s`.
    pub fn due(&self, time_s: f64) -> bool {
        time_s + 1e-9 >= self.next_frame_s
    }

    /// Publish a new frame if one is due at `time_s`; frames are held in between.
    pub fn maybe_publish(&mut self, time_s: f64) {
        if self.due(time_s) {
            self.publish(time_s);
            let period = 1.0 / self.options.frame_rate_hz;
            self.frames_published += 1;
            self.next_frame_s = self.frames_published as f64 * period;
        }
        if let Some(s) = &mut self.imperfect {
            s.deliver(time_s);
        }
    }

    fn publish(&mut self, time_s: f64) {
        let threshold = f64::from(self.options.threshold_counts);
        // The pads' imperfections act between the load image and the ADC (noise, 12 bits,
        // threshold), then on the quantised frame and its delivery.
        let load: &[f64] = match &mut self.imperfect {
            Some(s) => {
                self.transduced.clone_from(&self.load_counts);
                s.transduce(&mut self.transduced);
                &self.transduced
            }
            None => &self.load_counts,
        };
        for m in MatrixLayout::all() {
            for row in 0..m.cells_y {
                for col in 0..CELLS_X {
                    let i = m.offset + row * CELLS_X + col;
                    if !m.is_active(row, col) {
                        self.held.cells[i] = 0;
                        continue;
                    }
                    let noise = self.noise.map_or(0.0, |n| self.rng.sample(n));
                    let v = (load[i] + noise).round().clamp(0.0, f64::from(MAX_VALUE));
                    self.held.cells[i] = if v <= threshold { 0 } else { v as u16 };
                }
            }
        }
        self.held.timestamp_ms =
            ((time_s * 1000.0).round() as u64 % (u64::from(u32::MAX) + 1)) as u32;
        if let Some(s) = &mut self.imperfect {
            s.apply_faults(&mut self.held);
            s.send(time_s, &self.held);
        }
    }

    /// The imperfection that changed matrix `matrix` the most in the last frame made.
    pub fn strongest_imperfection(&self, matrix: Matrix) -> Option<(Imperfection, f64)> {
        self.imperfect.as_ref()?.strongest(matrix)
    }

    /// The frame readers see (with imperfections: the last one delivered).
    pub fn held(&self) -> &TactileFrame {
        self.imperfect
            .as_ref()
            .map_or(&self.held, |s| s.delivered())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tactile::{ContactExtraction, extract_contact};

    fn model(kernel: PatchKernel) -> PatchModel {
        let o = TactileOptions {
            noise_std_counts: 0.0,
            threshold_counts: 0,
            patch_kernel: kernel,
            ..TactileOptions::default()
        };
        PatchModel::new(o, 7)
    }

    #[test]
    fn bsplines_are_partitions_of_unity_that_reproduce_position() {
        for k in [
            PatchKernel::Bilinear,
            PatchKernel::Quadratic,
            PatchKernel::Cubic,
        ] {
            for i in 0..20 {
                let u = 5.0 + f64::from(i) * 0.05;
                let (mut w, mut wx) = (0.0, 0.0);
                for c in 0..12 {
                    let b = bspline(k, c as f64 - u);
                    w += b;
                    wx += b * c as f64;
                }
                assert!((w - 1.0).abs() < 1e-12, "{k:?} {u}");
                assert!((wx - u).abs() < 1e-12, "{k:?} {u}");
            }
        }
    }

    #[test]
    fn an_interior_contact_reads_back_exactly() {
        let m = Matrix::F1Distal.layout();
        let mut p = model(PatchKernel::Quadratic);
        let landed = p.deposit(&m, 22.3, 1.1, 2.0);
        assert!((landed - 2.0).abs() < 1e-12);
        p.maybe_publish(0.0);
        let ex = ContactExtraction {
            threshold: 0,
            newtons_per_count: 0.001,
            min_cells: 1,
        };
        let c = extract_contact(p.held(), &m, &ex);
        // Rounding to whole counts moves the barycenter by far less than 0.05 mm here.
        assert!((c.cgx_mm - 22.3).abs() < 0.05, "{}", c.cgx_mm);
        assert!((c.cgy_mm - 1.1).abs() < 0.05, "{}", c.cgy_mm);
        assert!((c.force_n - 2.0).abs() < 0.01, "{}", c.force_n);
        assert!(c.cells >= 4);
    }

    #[test]
    fn edge_contacts_keep_their_force_and_off_pad_contacts_are_not_sensed() {
        let m = Matrix::F1Distal.layout();
        let mut p = model(PatchKernel::Cubic);
        // A line contact across the pad reduced to its two end points at the pad edges.
        assert_eq!(p.deposit(&m, 10.0, -10.2, 1.0), 1.0);
        assert_eq!(p.deposit(&m, 10.0, 10.2, 1.0), 1.0);
        assert_eq!(p.deposit(&m, 47.0, 0.0, 1.0), 0.0);
        p.maybe_publish(0.0);
        let ex = ContactExtraction {
            threshold: 0,
            newtons_per_count: 0.001,
            min_cells: 1,
        };
        let c = extract_contact(p.held(), &m, &ex);
        assert!((c.force_n - 2.0).abs() < 0.01, "{}", c.force_n);
        assert!(
            c.cgy_mm.abs() < 0.01 && (c.cgx_mm - 10.0).abs() < 0.05,
            "{c:?}"
        );
    }

    proptest::proptest! {
        #[test]
        fn kernel_deposits_conserve_force_and_position(
            // Away from the edges and (distal) from the masked corners, for every kernel.
            m in proptest::sample::select(vec![Matrix::F1Proximal, Matrix::F1Distal]),
            along in 0.0f64..1.0,
            cgy in -3.0f64..3.0,
            force in 0.05f64..5.0,
            kernel in proptest::sample::select(vec![PatchKernel::Bilinear, PatchKernel::Quadratic, PatchKernel::Cubic]),
        ) {
            let m = m.layout();
            let cgx = if m.matrix == Matrix::F1Proximal { 8.6 + 30.4 * along } else { 8.6 + 10.0 * along };
            let mut p = model(kernel);
            proptest::prop_assert!((p.deposit(&m, cgx, cgy, force) - force).abs() < 1e-12);
            let (mut w, mut x, mut y) = (0.0, 0.0, 0.0);
            for row in 0..m.cells_y {
                for col in 0..CELLS_X {
                    let v = p.load_counts[m.offset + row * CELLS_X + col];
                    w += v;
                    x += v * m.row_cgx_mm(row as f64);
                    y += v * MatrixLayout::col_cgy_mm(col as f64);
                }
            }
            proptest::prop_assert!((w * p.options.newtons_per_count - force).abs() < 1e-9);
            proptest::prop_assert!((x / w - cgx).abs() < 1e-9 && (y / w - cgy).abs() < 1e-9);
        }
    }

    #[test]
    fn frames_are_held_between_updates() {
        let m = Matrix::F1Proximal.layout();
        let mut p = model(PatchKernel::Bilinear);
        p.maybe_publish(0.0);
        p.deposit(&m, 20.0, 0.0, 1.0);
        p.maybe_publish(0.01); // next frame is due at 1/30 s
        assert!(p.held().cells.iter().all(|&v| v == 0));
        p.maybe_publish(1.0 / 30.0);
        assert!(p.held().cells.iter().any(|&v| v > 0));
        assert_eq!(p.held().timestamp_ms, 33);
    }

    #[test]
    fn pad_coordinates_invert_pad_points() {
        for part in [PadPart::Proximal, PadPart::Distal] {
            for cgx in [0.5, 10.0, 16.0, 30.0, 44.0] {
                let p = pad_point_link_mm(part, cgx, -3.0).unwrap_or_else(|| unreachable!());
                let c = pad_coordinates(part, p);
                assert!((c.cgx_mm - cgx).abs() < 1e-9 && (c.cgy_mm + 3.0).abs() < 1e-12);
                assert!(c.surface_distance_mm.abs() < 1e-9);
            }
        }
    }
}
