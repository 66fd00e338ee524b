//! The `[controller.quality]` table: which measure drives Algorithm 1 and where its gradient
//! comes from. Absent, it is the paper's: `comfort` with its analytic gradient.

use crate::grasp::{BaseMeasure, Measure, Weighted, Weights};
use serde::{Deserialize, Serialize};

/// The measure a scenario names.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MeasureKind {
    /// Qc (Eq. 17).
    #[default]
    Comfort,
    /// Friction-cone margin of the two contacts.
    FrictionMargin,
    /// Yoshikawa manipulability of both fingers at their contacts.
    Manipulability,
    /// Distance of the worst joint to its limit.
    JointLimitDistance,
    /// A normalised weighted sum of the above (`terms`).
    Weighted,
}

impl MeasureKind {
    fn single(self) -> Option<BaseMeasure> {
        match self {
            MeasureKind::Comfort => Some(BaseMeasure::Comfort),
            MeasureKind::FrictionMargin => Some(BaseMeasure::FrictionMargin),
            MeasureKind::Manipulability => Some(BaseMeasure::Manipulability),
            MeasureKind::JointLimitDistance => Some(BaseMeasure::JointLimitDistance),
            MeasureKind::Weighted => None,
        }
    }
}

/// Where the descent direction of the independent finger comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum GradientSource {
    /// The measure's closed form (for `comfort`: the paper's per-joint step toward 0).
    #[default]
    Analytic,
    /// Recursive least squares over the steps the hand has made and sensed.
    Online,
}

/// The table as written in the file (checked into [`QualityParams`] when read).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct QualityFile {
    #[serde(default)]
    measure: MeasureKind,
    #[serde(default)]
    gradient: GradientSource,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    terms: Option<Weights>,
    #[serde(default = "default_forgetting")]
    forgetting: f64,
    #[serde(default = "default_warmup")]
    warmup_steps: u32,
    #[serde(default = "default_explore_angle")]
    explore_angle_deg: f64,
    #[serde(default = "default_squeeze_dither")]
    squeeze_dither_mm: f64,
    #[serde(default = "default_explore_retries")]
    max_explore_retries: u32,
    #[serde(default = "default_readings")]
    readings: u32,
}

fn default_forgetting() -> f64 {
    0.8
}
fn default_warmup() -> u32 {
    8
}
fn default_explore_angle() -> f64 {
    30.0
}
fn default_squeeze_dither() -> f64 {
    0.2
}
fn default_explore_retries() -> u32 {
    3
}
fn default_readings() -> u32 {
    4
}

/// The online estimator's constants (scenario keys of `[controller.quality]`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OnlineParams {
    /// `forgetting`: RLS forgetting factor in (0, 1]; a sample's weight falls by this factor
    /// per later sample (0.8: about the last 5 samples count, which the 5 parameters need).
    /// Default 0.8.
    pub forgetting: f64,
    /// `warmup_steps`: until the estimator has this many samples, a step that worsens the
    /// measure is undone and planned again however often it happens (the estimate is still
    /// being formed; it needs 5 samples at least). Default 8.
    pub warmup_steps: u32,
    /// `explore_angle_deg`: every online step turns the estimated descent direction by this
    /// angle, to alternate sides for each finger, so that the samples span both of its
    /// joints (the dither). 0 turns it off. Default 30.
    pub explore_angle_deg: f64,
    /// `squeeze_dither_mm`: every online step shifts the planned contact distance (Eq. 18)
    /// by this much, alternately in and out, on top of the force regulation, so that the
    /// samples include the fingers' symmetric closing, which holding the distance never
    /// samples. Scaled with the step (see `max_explore_retries`). 0 turns it off. Default 0.2.
    pub squeeze_dither_mm: f64,
    /// `max_explore_retries`: after the warm-up, a step that worsens the measure is undone
    /// and planned again with the updated estimate and half the step and squeeze (a trust
    /// region), up to this many times in a row; then the stop rule applies. Each accepted
    /// step doubles the step again, up to `joint_step_deg`. Default 3.
    pub max_explore_retries: u32,
}

/// The filter of a noisy measure (a scenario key of `[controller.quality]`; not used by the
/// paper's `comfort` with its analytic step, whose single reading stays Algorithm 1's).
///
/// A measure computed from the sensed contacts (`friction_margin`, `manipulability`, and a
/// `weighted` with either: the pads' barycentres and the normals there) changes from one
/// reading to the next with the hand at rest by about as much as one step changes it, so a
/// single reading against the previous step's makes the stop rule stop on noise. For such a
/// measure the value of a step is the mean of `readings` readings, each after the hand has
/// settled again (a fresh tactile frame each), and the stop rule compares these means: the
/// noise of the difference falls by sqrt(readings). The accepted values stay monotone, as
/// Algorithm 1's. A measure of the joints alone (`comfort`, `joint_limit_distance`) reads the
/// same every time and is read once.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NoiseParams {
    /// `readings`: readings averaged per step for a measure of the contacts, at least 1
    /// (1: a single reading, the paper's rule). Default 4.
    pub readings: u32,
}

impl Default for NoiseParams {
    fn default() -> Self {
        NoiseParams {
            readings: default_readings(),
        }
    }
}

impl Default for OnlineParams {
    fn default() -> Self {
        OnlineParams {
            forgetting: default_forgetting(),
            warmup_steps: default_warmup(),
            explore_angle_deg: default_explore_angle(),
            squeeze_dither_mm: default_squeeze_dither(),
            max_explore_retries: default_explore_retries(),
        }
    }
}

/// The measure driving the run and where its gradient comes from.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "QualityFile", into = "QualityFile")]
pub struct QualityParams {
    kind: MeasureKind,
    measure: Measure,
    terms: Option<Weights>,
    /// Analytic or online.
    pub gradient: GradientSource,
    /// The online estimator's constants.
    pub online: OnlineParams,
    /// The stop rule's allowance for sensing noise.
    pub noise: NoiseParams,
}

impl Default for QualityParams {
    fn default() -> Self {
        QualityParams {
            kind: MeasureKind::Comfort,
            measure: Measure::Single(BaseMeasure::Comfort),
            terms: None,
            gradient: GradientSource::Analytic,
            online: OnlineParams::default(),
            noise: NoiseParams::default(),
        }
    }
}

impl QualityParams {
    /// `kind` (with `terms` for `weighted` only) and `gradient`, with the default estimator
    /// constants; the same checks as a scenario file's.
    pub fn new(
        kind: MeasureKind,
        terms: Option<Weights>,
        gradient: GradientSource,
    ) -> Result<QualityParams, String> {
        QualityParams::try_from(QualityFile {
            measure: kind,
            gradient,
            terms,
            forgetting: default_forgetting(),
            warmup_steps: default_warmup(),
            explore_angle_deg: default_explore_angle(),
            squeeze_dither_mm: default_squeeze_dither(),
            max_explore_retries: default_explore_retries(),
            readings: default_readings(),
        })
    }

    /// The measure driving the run.
    pub fn measure(&self) -> &Measure {
        &self.measure
    }

    /// Readings averaged per step: `readings` for a measure of the sensed contacts, 1
    /// otherwise (see [`NoiseParams`]).
    pub fn readings_per_step(&self) -> u32 {
        if self.measure.reads_contacts() {
            self.noise.readings
        } else {
            1
        }
    }

    /// The paper's configuration: `comfort` with the per-joint step toward 0.
    pub fn is_paper_default(&self) -> bool {
        self.kind == MeasureKind::Comfort && self.gradient == GradientSource::Analytic
    }

    /// Range checks of the estimator constants: (field, problem).
    pub(crate) fn check_ranges(&self) -> Result<(), (&'static str, String)> {
        let o = &self.online;
        let bad = |v: f64, lo: &str, hi: &str| format!("must be a number in {lo}, {hi}, got {v}");
        if !(o.forgetting.is_finite() && o.forgetting > 0.0 && o.forgetting <= 1.0) {
            return Err(("quality.forgetting", bad(o.forgetting, "(0", "1]")));
        }
        if !(o.explore_angle_deg.is_finite() && (0.0..90.0).contains(&o.explore_angle_deg)) {
            return Err((
                "quality.explore_angle_deg",
                bad(o.explore_angle_deg, "[0", "90)"),
            ));
        }
        if !(o.squeeze_dither_mm.is_finite() && (0.0..=5.0).contains(&o.squeeze_dither_mm)) {
            return Err((
                "quality.squeeze_dither_mm",
                bad(o.squeeze_dither_mm, "[0", "5]"),
            ));
        }
        if o.warmup_steps > 1000 {
            return Err((
                "quality.warmup_steps",
                format!("must be at most 1000, got {}", o.warmup_steps),
            ));
        }
        if !(1..=100).contains(&self.noise.readings) {
            return Err((
                "quality.readings",
                format!("must be in 1..=100, got {}", self.noise.readings),
            ));
        }
        if o.max_explore_retries > 100 {
            return Err((
                "quality.max_explore_retries",
                format!("must be at most 100, got {}", o.max_explore_retries),
            ));
        }
        Ok(())
    }
}

impl TryFrom<QualityFile> for QualityParams {
    type Error = String;

    fn try_from(f: QualityFile) -> Result<Self, String> {
        let measure = match (f.measure.single(), f.terms) {
            (Some(_), Some(_)) => {
                return Err(format!(
                    "controller.quality.terms: only `measure = \"weighted\"` takes terms, this table has measure = \"{}\"",
                    measure_name(f.measure)
                ));
            }
            (Some(m), None) => Measure::Single(m),
            (None, None) => {
                return Err(
                    "controller.quality.terms: `measure = \"weighted\"` needs terms, e.g. terms = { comfort = 1.0, friction_margin = 0.5 }"
                        .to_owned(),
                );
            }
            (None, Some(w)) => Measure::Weighted(Weighted::new(w).ok_or_else(|| {
                "controller.quality.terms: the weights are all 0; at least one must be above 0"
                    .to_owned()
            })?),
        };
        if f.gradient == GradientSource::Analytic && !measure.has_analytic_gradient() {
            let without: Vec<&str> = match &measure {
                Measure::Single(m) => vec![m.name()],
                Measure::Weighted(w) => w
                    .terms()
                    .filter(|(m, _)| !m.has_analytic_gradient())
                    .map(|(m, _)| m.name())
                    .collect(),
            };
            return Err(format!(
                "controller.quality.gradient: `analytic` needs a closed-form gradient, which {} has not; use gradient = \"online\"",
                without.join(", ")
            ));
        }
        Ok(QualityParams {
            kind: f.measure,
            measure,
            terms: f.terms,
            gradient: f.gradient,
            online: OnlineParams {
                forgetting: f.forgetting,
                warmup_steps: f.warmup_steps,
                explore_angle_deg: f.explore_angle_deg,
                squeeze_dither_mm: f.squeeze_dither_mm,
                max_explore_retries: f.max_explore_retries,
            },
            noise: NoiseParams {
                readings: f.readings,
            },
        })
    }
}

fn measure_name(k: MeasureKind) -> &'static str {
    k.single().map_or("weighted", BaseMeasure::name)
}

impl From<QualityParams> for QualityFile {
    fn from(q: QualityParams) -> QualityFile {
        QualityFile {
            measure: q.kind,
            gradient: q.gradient,
            terms: q.terms,
            forgetting: q.online.forgetting,
            warmup_steps: q.online.warmup_steps,
            explore_angle_deg: q.online.explore_angle_deg,
            squeeze_dither_mm: q.online.squeeze_dither_mm,
            max_explore_retries: q.online.max_explore_retries,
            readings: q.noise.readings,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn readings_are_read_range_checked_and_used_for_contact_measures_only() {
        let fm: QualityParams =
            toml::from_str("measure = \"friction_margin\"\ngradient = \"online\"\nreadings = 8")
                .unwrap();
        assert_eq!(fm.noise.readings, 8);
        assert_eq!(fm.readings_per_step(), 8);
        let comfort: QualityParams =
            toml::from_str("measure = \"comfort\"\ngradient = \"online\"\nreadings = 8").unwrap();
        assert_eq!(comfort.readings_per_step(), 1);
        assert_eq!(QualityParams::default().noise.readings, 4);
        assert_eq!(QualityParams::default().readings_per_step(), 1);
        let mut zero = fm;
        zero.noise.readings = 0;
        assert_eq!(zero.check_ranges().unwrap_err().0, "quality.readings");
        zero.noise.readings = 101;
        assert_eq!(zero.check_ranges().unwrap_err().0, "quality.readings");
    }
}
