//! The tactile pads' options: the fingertip rubber (`physics.fingertip_pad`) and the
//! tactile image (`[world.tactile]`).

use super::validate::{SimConfigError, bad, check_positive, check_range};
use crate::tactile::ImperfectionOptions;
use serde::{Deserialize, Serialize};

/// The rubber of a fingertip (distal) tactile pad, the simulator's compliant contact
/// (`sim::pads`): an elastic-foundation layer over the sensor cells whose pressure pushes the
/// object and is the tactile image.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PadOptions {
    /// Normal stiffness of the pad at the reference contact (the paper's cylinder across the
    /// pad at the desired force), N/mm: it calibrates the layer's modulus.
    pub stiffness_n_per_mm: f64,
    /// Thickness of the rubber over the rigid core: past it the layer is much stiffer, mm.
    pub thickness_mm: f64,
    /// Mass of the pad (rubber and sensor) carried by its link, g.
    pub mass_g: f64,
    /// Hunt-Crossley dissipation of the compliant pad's layer, s/m: the damping of a sample is
    /// this times its elastic force (3 s/m: about 10 N*s/m at 3.3 N).
    /// Default 3.
    #[serde(default = "default_pad_dissipation")]
    pub dissipation_s_per_m: f64,
    /// Samples of the compliant pad's layer per cell and side (1 = one per cell, at the cell's
    /// centre). Default 1: the convergence study (`tests/sim_convergence.rs`) finds 2 or 3
    /// change no outcome.
    #[serde(default = "default_pad_samples")]
    pub samples_per_cell: usize,
}

fn default_pad_dissipation() -> f64 {
    PadOptions::SDH2.dissipation_s_per_m
}
fn default_pad_samples() -> usize {
    PadOptions::SDH2.samples_per_cell
}

impl PadOptions {
    /// The SDH2 fingertip pads (see ARCHITECTURE.md, "Actuators and pads", for where the
    /// numbers come from).
    pub const SDH2: PadOptions = PadOptions {
        stiffness_n_per_mm: 3.0,
        thickness_mm: 3.0,
        mass_g: 20.0,
        dissipation_s_per_m: 3.0,
        samples_per_cell: 1,
    };

    pub(super) fn validate(&self) -> Result<(), SimConfigError> {
        check_positive(
            "physics.fingertip_pad.stiffness_n_per_mm",
            self.stiffness_n_per_mm,
            1e4,
        )?;
        check_range(
            "physics.fingertip_pad.thickness_mm",
            self.thickness_mm,
            0.1,
            10.0,
            "must be finite and within 0.1..10 mm",
        )?;
        check_range(
            "physics.fingertip_pad.mass_g",
            self.mass_g,
            0.1,
            100.0,
            "must be finite and within 0.1..100 g",
        )?;
        check_range(
            "physics.fingertip_pad.dissipation_s_per_m",
            self.dissipation_s_per_m,
            0.0,
            100.0,
            "must be finite and within 0..100 s/m",
        )?;
        check_range(
            "physics.fingertip_pad.samples_per_cell",
            self.samples_per_cell as f64,
            1.0,
            6.0,
            "must be a whole number within 1..6",
        )
    }
}

impl Default for PadOptions {
    fn default() -> Self {
        PadOptions::SDH2
    }
}

/// How one solver contact's force on a rigid (proximal) pad is spread over the texels around
/// it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PatchKernel {
    /// Degree-1 B-spline (tent): up to 2 x 2 texels per contact.
    Bilinear,
    /// Degree-2 B-spline: up to 3 x 3 texels per contact.
    Quadratic,
    /// Degree-3 B-spline: up to 4 x 4 texels per contact.
    Cubic,
}

/// The tactile-pad model: sensitivity, threshold, noise and frame rate.
///
/// A fingertip pad's image is its compliant layer's pressure integrated over each cell (the
/// force the pad applies). A proximal pad is a rigid rapier collider: each solver contact's
/// normal force is spread with the B-spline `patch_kernel`, whose weights sum to one and
/// reproduce linear functions on the texel grid, so `tactile::extract_contact` with the same
/// `newtons_per_count` reads the force back, and an isolated contact away from the edges its
/// position (before threshold, noise and rounding).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TactileOptions {
    /// Calibration: newtons per count (use the same value in `ContactExtraction`).
    pub newtons_per_count: f64,
    /// Cells at or below this many counts read 0.
    pub threshold_counts: u16,
    /// Standard deviation of the Gaussian noise added to every active cell, counts.
    pub noise_std_counts: f64,
    /// Rate at which new frames appear; frames are held in between, Hz.
    pub frame_rate_hz: f64,
    /// Spread of one solver contact over the texels of a rigid (proximal) pad. Default
    /// quadratic.
    #[serde(default = "default_patch_kernel")]
    pub patch_kernel: PatchKernel,
    /// Solver contacts on a rigid pad further than this from its surface (inside or outside)
    /// are not sensed (contacts on the back or the sides of a link), mm. Default 6.
    #[serde(default = "default_max_surface_distance_mm")]
    pub max_surface_distance_mm: f64,
    /// How the pads differ from their load image (`[world.tactile.imperfections]`, see
    /// `tactile::ImperfectionOptions`); absent = none.
    #[serde(default, skip_serializing_if = "ImperfectionOptions::is_none")]
    pub imperfections: ImperfectionOptions,
}

fn default_patch_kernel() -> PatchKernel {
    PatchKernel::Quadratic
}
fn default_max_surface_distance_mm() -> f64 {
    6.0
}

impl Default for TactileOptions {
    fn default() -> Self {
        TactileOptions {
            newtons_per_count: 0.001,
            threshold_counts: 10,
            noise_std_counts: 2.0,
            frame_rate_hz: 30.0,
            patch_kernel: default_patch_kernel(),
            max_surface_distance_mm: default_max_surface_distance_mm(),
            imperfections: ImperfectionOptions::default(),
        }
    }
}

impl TactileOptions {
    /// Check every field.
    pub fn validate(&self) -> Result<(), SimConfigError> {
        check_positive("tactile.newtons_per_count", self.newtons_per_count, 1.0)?;
        if self.threshold_counts > crate::tactile::MAX_VALUE {
            return Err(bad(
                "tactile.threshold_counts",
                "must be at most 4095",
                self.threshold_counts,
            ));
        }
        check_range(
            "tactile.noise_std_counts",
            self.noise_std_counts,
            0.0,
            1000.0,
            "must be finite and within 0..1000",
        )?;
        check_positive("tactile.frame_rate_hz", self.frame_rate_hz, 1e5)?;
        check_positive(
            "tactile.max_surface_distance_mm",
            self.max_surface_distance_mm,
            50.0,
        )?;
        self.imperfections.validate().map_err(|e| {
            bad(
                format!("tactile.imperfections.{}", e.key),
                e.requirement,
                e.value,
            )
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The removed pad mechanisms' keys are refused with their names, not ignored.
    #[test]
    fn the_sprung_pads_keys_are_refused() {
        let pad = "stiffness_n_per_mm = 3.0\nthickness_mm = 3.0\nmass_g = 20.0\n";
        assert_eq!(
            toml::from_str::<PadOptions>(pad).ok(),
            Some(PadOptions::SDH2)
        );
        for old in ["strips = 3\n", "damping_n_s_per_m = 10.0\n"] {
            let e = toml::from_str::<PadOptions>(&format!("{pad}{old}"))
                .err()
                .map(|e| e.to_string())
                .unwrap_or_default();
            assert!(
                e.contains(old.split(' ').next().unwrap_or("?")),
                "{old}: {e}"
            );
        }
        let tactile = "newtons_per_count = 0.001\nthreshold_counts = 10\nnoise_std_counts = 0.0\nframe_rate_hz = 30.0\n";
        let t: TactileOptions = toml::from_str(tactile).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(t.patch_kernel, PatchKernel::Quadratic);
        let e = toml::from_str::<TactileOptions>(&format!("{tactile}patch_model = \"skin\"\n"))
            .err()
            .map(|e| e.to_string())
            .unwrap_or_default();
        assert!(e.contains("patch_model"), "{e}");
    }
}
