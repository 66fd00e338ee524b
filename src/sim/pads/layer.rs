//! The pad's rubber as an elastic foundation (Johnson, Contact Mechanics, section 4.3): a thin
//! layer over a rigid core, each point of it a spring along the pad's normal, independent of
//! its neighbours. Pure math, mm, N and s, tested against closed forms.
//!
//! - Pressure: `p = k_a d (1 + alpha d')`, `d` the indentation of the object's surface into
//!   the layer's rest surface, `d'` its rate, `k_a` the foundation modulus (N/mm^3) and
//!   `alpha` the Hunt-Crossley dissipation (s/m): the damping grows with the load, so a
//!   touching pad does not pull the object back as it leaves (the force is never negative).
//!   Past the layer's thickness the object meets the core: the modulus there is
//!   [`CORE_STIFFENING`] times the rubber's.
//! - Calibration: `k_a` is chosen so that the pad, pressed by the paper's cylinder
//!   ([`REFERENCE_RADIUS_MM`] across the pad's whole width) with the controller's desired
//!   force ([`REFERENCE_FORCE_N`]), has the pad's stiffness `k`, 3 N/mm. On a foundation a
//!   cylinder of radius R across a width w carries F = k_a w (4/3) sqrt(2 R) d^(3/2), so
//!   dF/dd = 3 F / (2 d): d = 1.5 F / k = 1.75 mm and k_a = 0.0077 N/mm^3. The 3 N/mm itself
//!   is an estimate (no data sheet on this machine gives the DSA pad's stiffness or
//!   thickness): a ~3 mm silicone layer, E about 0.5 MPa over a ~20 mm^2 loaded area, gives
//!   E A / h = 3.3 N/mm, chosen inside the range that keeps the paper's force loop quiet
//!   (the band Fmax - Fmin = 2.0 N must exceed k lambda / 2 = 1.5 N). The same layer gives a
//!   ball or an ellipsoid's point contact F = k_a pi R d^2, 2.6 N/mm at 3.5 N for R = 20 mm.
//! - Shear: each point holds the object by a stick anchor, a tangential spring of
//!   [`SHEAR_FRACTION`] of the normal one (shear modulus E / 3 of an incompressible rubber),
//!   bounded by `mu` times the point's normal force; past the bound the anchor slides along
//!   with the object, so the force stays on the bound (Coulomb).

/// How much stiffer than the rubber the object finds the pad once it is through the layer.
pub(crate) const CORE_STIFFENING: f64 = 20.0;
/// Radius of the reference contact's cylinder (the paper's), mm.
pub(crate) const REFERENCE_RADIUS_MM: f64 = 26.0;
/// Force of the reference contact (the shipped scenarios' desired force), N.
pub(crate) const REFERENCE_FORCE_N: f64 = 3.5;
/// Width of the reference contact: the pad's (6 cells of 3.4 mm), mm.
pub(crate) const REFERENCE_WIDTH_MM: f64 = 20.4;
/// Shear over normal stiffness of the layer (G / E = 1/3 for nu = 0.5).
pub(crate) const SHEAR_FRACTION: f64 = 1.0 / 3.0;

/// The pad's layer.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Layer {
    /// Foundation modulus, N/mm^3 (pressure per mm of indentation).
    pub modulus_n_per_mm3: f64,
    /// Hunt-Crossley dissipation, s/m.
    pub dissipation_s_per_m: f64,
    /// Thickness of the rubber over the core, mm.
    pub thickness_mm: f64,
}

/// The normal force of one sample and its derivatives.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct NormalForce {
    /// Force, N (>= 0).
    pub force_n: f64,
    /// d force / d indentation, N/mm.
    pub stiffness_n_per_mm: f64,
    /// d force / d indentation rate, N*s/mm.
    pub damping_n_s_per_mm: f64,
    /// The elastic part alone (no damping), N.
    pub elastic_n: f64,
}

impl Layer {
    /// The layer of a pad of stiffness `stiffness_n_per_mm` at the reference contact (see
    /// the module docs).
    pub fn calibrated(
        stiffness_n_per_mm: f64,
        dissipation_s_per_m: f64,
        thickness_mm: f64,
    ) -> Layer {
        let depth_mm = 1.5 * REFERENCE_FORCE_N / stiffness_n_per_mm;
        let modulus_n_per_mm3 = REFERENCE_FORCE_N
            / (REFERENCE_WIDTH_MM
                * (4.0 / 3.0)
                * (2.0 * REFERENCE_RADIUS_MM).sqrt()
                * depth_mm.powf(1.5));
        Layer {
            modulus_n_per_mm3,
            dissipation_s_per_m,
            thickness_mm,
        }
    }

    /// The elastic force of a sample of `area_mm2` at indentation `depth_mm`, and its
    /// stiffness, N and N/mm.
    fn elastic(&self, area_mm2: f64, depth_mm: f64) -> (f64, f64) {
        let k = self.modulus_n_per_mm3 * area_mm2;
        if depth_mm <= 0.0 {
            (0.0, 0.0)
        } else if depth_mm <= self.thickness_mm {
            (k * depth_mm, k)
        } else {
            let over = depth_mm - self.thickness_mm;
            (
                k * (self.thickness_mm + CORE_STIFFENING * over),
                k * CORE_STIFFENING,
            )
        }
    }

    /// Normal force of a sample of `area_mm2` at indentation `depth_mm` growing at
    /// `rate_mm_s` (Hunt-Crossley, never pulling).
    pub fn normal(&self, area_mm2: f64, depth_mm: f64, rate_mm_s: f64) -> NormalForce {
        let (e, k) = self.elastic(area_mm2, depth_mm);
        let alpha_s_per_mm = self.dissipation_s_per_m / 1000.0;
        let factor = 1.0 + alpha_s_per_mm * rate_mm_s;
        if e <= 0.0 || factor <= 0.0 {
            return NormalForce::default();
        }
        NormalForce {
            force_n: e * factor,
            stiffness_n_per_mm: k * factor,
            damping_n_s_per_mm: e * alpha_s_per_mm,
            elastic_n: e,
        }
    }

    /// Tangential stiffness of a sample of `area_mm2` in contact, N/mm.
    pub fn shear_stiffness_n_per_mm(&self, area_mm2: f64) -> f64 {
        SHEAR_FRACTION * self.modulus_n_per_mm3 * area_mm2
    }
}

/// One sample's friction from its stick anchor: the tangential force on the object (N) for
/// the anchor's offset `offset_mm` (the object's material point minus the pad's point, in
/// the pad's tangent plane) on a spring of `stiffness_n_per_mm`, bounded by `limit_n`
/// (mu times the normal force). Returns the force and the offset the anchor keeps: past the
/// bound the anchor slides back until the spring carries exactly the bound.
pub(crate) fn stick_or_slide(
    offset_mm: [f64; 3],
    stiffness_n_per_mm: f64,
    limit_n: f64,
) -> ([f64; 3], [f64; 3], bool) {
    let len = offset_mm.iter().map(|v| v * v).sum::<f64>().sqrt();
    let spring = stiffness_n_per_mm * len;
    if spring <= limit_n.max(0.0) {
        return (offset_mm.map(|v| -stiffness_n_per_mm * v), offset_mm, false);
    }
    let keep = if spring > 0.0 {
        limit_n.max(0.0) / spring
    } else {
        0.0
    };
    let kept = offset_mm.map(|v| v * keep);
    (kept.map(|v| -stiffness_n_per_mm * v), kept, true)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn layer() -> Layer {
        Layer::calibrated(3.0, 3.0, 3.0)
    }

    /// The cylinder's force on the layer summed over 0.01 mm strips (not the closed form the
    /// calibration uses), at depth `d`.
    fn cylinder_force_n(l: &Layer, d: f64) -> f64 {
        let (r, dx) = (REFERENCE_RADIUS_MM, 0.01);
        (-2000..2000)
            .map(|i| {
                let x = (f64::from(i) + 0.5) * dx;
                // Depth of the circle below the rest surface at x.
                let depth = d - (r - (r * r - x * x).sqrt());
                l.normal(REFERENCE_WIDTH_MM * dx, depth, 0.0).force_n
            })
            .sum()
    }

    #[test]
    fn the_reference_cylinder_meets_the_pads_stiffness_at_the_desired_force() {
        let l = layer();
        assert!(
            (l.modulus_n_per_mm3 - 0.0077).abs() < 0.0001,
            "{}",
            l.modulus_n_per_mm3
        );
        // Find the depth carrying 3.5 N, then the slope there.
        let (mut lo, mut hi) = (0.0, 3.0);
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if cylinder_force_n(&l, mid) < REFERENCE_FORCE_N {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        // The calibration's closed form takes the circle as a parabola: 1.76 mm on the circle.
        assert!((lo - 1.75).abs() < 0.02, "depth {lo}");
        let slope = (cylinder_force_n(&l, lo + 0.01) - cylinder_force_n(&l, lo - 0.01)) / 0.02;
        assert!((slope - 3.0).abs() < 0.06, "{slope} N/mm");
        // The foundation's points are independent: half the area, half the force.
        let (a, b) = (l.normal(10.0, 1.0, 0.0), l.normal(5.0, 1.0, 0.0));
        assert!((a.force_n - 2.0 * b.force_n).abs() < 1e-15);
        assert_eq!(a.stiffness_n_per_mm, 10.0 * l.modulus_n_per_mm3);
    }

    #[test]
    fn hunt_crossley_damping_grows_with_the_load_and_never_pulls() {
        let l = layer();
        let e = l.normal(100.0, 0.5, 0.0).force_n;
        // 100 mm/s into the pad: factor 1 + 3 s/m * 0.1 m/s = 1.3.
        let n = l.normal(100.0, 0.5, 100.0);
        assert!((n.force_n - e * 1.3).abs() < 1e-12);
        assert!((n.damping_n_s_per_mm - e * 0.003).abs() < 1e-15);
        // Leaving faster than 1 / alpha (333 mm/s): no force, no derivative.
        assert_eq!(l.normal(100.0, 0.5, -400.0), NormalForce::default());
        assert_eq!(l.normal(100.0, -0.1, 0.0), NormalForce::default());
    }

    #[test]
    fn the_core_stops_an_object_through_the_layer() {
        let l = layer();
        let k = 100.0 * l.modulus_n_per_mm3;
        let through = l.normal(100.0, 3.5, 0.0);
        assert!((through.force_n - k * (3.0 + 0.5 * CORE_STIFFENING)).abs() < 1e-12);
        assert!((through.stiffness_n_per_mm - k * CORE_STIFFENING).abs() < 1e-12);
    }

    #[test]
    fn an_anchor_sticks_below_the_bound_and_slides_onto_it_above() {
        let (f, kept, slid) = stick_or_slide([0.1, 0.0, 0.0], 2.0, 1.0);
        assert_eq!((f, kept, slid), ([-0.2, 0.0, 0.0], [0.1, 0.0, 0.0], false));
        // 3-4-5: a 0.5 mm offset on 2 N/mm would be 1 N; the bound is 0.4 N.
        let (f, kept, slid) = stick_or_slide([0.3, 0.4, 0.0], 2.0, 0.4);
        assert!(slid);
        let len = (kept[0] * kept[0] + kept[1] * kept[1]).sqrt();
        assert!((len - 0.2).abs() < 1e-12 && (kept[0] / kept[1] - 0.75).abs() < 1e-12);
        assert!(((f[0] * f[0] + f[1] * f[1]).sqrt() - 0.4).abs() < 1e-12);
        // No normal force, no friction, and the anchor lets go.
        assert_eq!(stick_or_slide([0.3, 0.0, 0.0], 2.0, 0.0).1, [0.0; 3]);
    }
}
