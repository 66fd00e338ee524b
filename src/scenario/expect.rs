//! Judging a finished run against the scenario's expected outcome.

use super::schema::Expectation;

/// The facts of a run that the expectation is checked against.
#[derive(Debug, Clone, PartialEq)]
pub struct ExpectationCheck {
    /// Every expectation that was not met, as readable sentences (empty = met).
    pub failures: Vec<String>,
}

impl ExpectationCheck {
    /// All expectations met.
    pub fn met(&self) -> bool {
        self.failures.is_empty()
    }
}

/// The driving quality measure of a run and its value per accepted step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QualitySeries<'a> {
    /// The measure's name (`comfort` = Qc).
    pub measure: &'a str,
    /// Its value per accepted step, step 0 first.
    pub values: &'a [f64],
}

/// Compare a run's stop reason, steps, Qc series, joints and drop flag with `e`; `quality`
/// is the driving measure's series (the one that must not rise over accepted steps).
pub fn check_expectation(
    e: &Expectation,
    stop_reason: &str,
    object_dropped: bool,
    qc: &[f64],
    joints_deg: &[[f64; 4]],
    quality: QualitySeries<'_>,
) -> ExpectationCheck {
    let mut failures = Vec::new();
    if !e.stop_reason.iter().any(|r| r == stop_reason) {
        failures.push(format!(
            "stopped on `{stop_reason}`, expected one of: {}",
            e.stop_reason.join(", ")
        ));
    }
    if e.object_held == object_dropped {
        failures.push(if object_dropped {
            "the object was dropped, expected it held".to_owned()
        } else {
            "the object was held, expected it dropped".to_owned()
        });
    }
    let steps = qc.len().saturating_sub(1) as u32;
    if let Some(lo) = e.min_steps
        && steps < lo
    {
        failures.push(format!("{steps} steps accepted, expected at least {lo}"));
    }
    if let Some(hi) = e.max_steps
        && steps > hi
    {
        failures.push(format!("{steps} steps accepted, expected at most {hi}"));
    }
    let q = quality.values;
    let name = if quality.measure == "comfort" {
        "Qc"
    } else {
        quality.measure
    };
    if let Some(w) = q.windows(2).position(|w| w[1] > w[0]) {
        failures.push(format!(
            "{name} rose over accepted steps at step {}: {:.6} -> {:.6}",
            w + 1,
            q[w],
            q[w + 1]
        ));
    }
    if let Some(min) = e.min_quality_improvement_fraction {
        match (q.first(), q.last()) {
            (Some(&q0), Some(&qn)) if q0 > 0.0 => {
                let f = (q0 - qn) / q0;
                if f < min {
                    failures.push(format!(
                        "{name} improved by {:.1}% ({q0:.5} -> {qn:.5}), expected at least {:.1}%",
                        100.0 * f,
                        100.0 * min
                    ));
                }
            }
            _ => failures.push(format!(
                "no positive {name} value at step 0 to judge its improvement"
            )),
        }
    }
    if let Some(min_drop) = e.min_qc_drop_fraction {
        match (qc.first(), qc.last()) {
            (Some(&q0), Some(&qn)) if q0 > 0.0 => {
                let drop = (q0 - qn) / q0;
                if drop < min_drop {
                    failures.push(format!(
                        "Qc fell by {:.1}% ({q0:.5} -> {qn:.5}), expected at least {:.1}%",
                        100.0 * drop,
                        100.0 * min_drop
                    ));
                }
            }
            _ => failures.push("no Qc values to judge the Qc drop".to_owned()),
        }
    }
    if e.joints_closer_to_zero == Some(true) {
        let size = |q: &[f64; 4]| q.iter().map(|v| v.abs()).sum::<f64>();
        match (joints_deg.first(), joints_deg.last()) {
            (Some(a), Some(b)) if size(b) < size(a) => {}
            (Some(a), Some(b)) => failures.push(format!(
                "joints did not end closer to 0: sum |theta| {:.2} -> {:.2} deg",
                size(a),
                size(b)
            )),
            _ => failures.push("no joint values to judge".to_owned()),
        }
    }
    ExpectationCheck { failures }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn e() -> Expectation {
        Expectation {
            stop_reason: vec!["step_limit".into()],
            object_held: true,
            min_steps: Some(2),
            max_steps: None,
            min_qc_drop_fraction: Some(0.5),
            joints_closer_to_zero: Some(true),
            min_quality_improvement_fraction: None,
        }
    }

    #[test]
    fn met_when_everything_holds() {
        let c = check_expectation(
            &e(),
            "step_limit",
            false,
            &[0.1, 0.06, 0.04],
            &[[20.0; 4], [10.0; 4], [5.0; 4]],
            QualitySeries {
                measure: "comfort",
                values: &[0.1, 0.06, 0.04],
            },
        );
        assert!(c.met(), "{:?}", c.failures);
    }

    #[test]
    fn the_driving_measure_is_judged_by_its_own_series() {
        let e = Expectation {
            min_quality_improvement_fraction: Some(0.5),
            min_qc_drop_fraction: None,
            ..e()
        };
        // Qc rises (allowed: comfort is not driving); the driving measure falls by 40 %.
        let c = check_expectation(
            &e,
            "step_limit",
            false,
            &[0.1, 0.2, 0.3],
            &[[20.0; 4], [10.0; 4], [5.0; 4]],
            QualitySeries {
                measure: "manipulability",
                values: &[0.5, 0.4, 0.3],
            },
        );
        assert_eq!(c.failures.len(), 1, "{:?}", c.failures);
        assert!(c.failures[0].starts_with("manipulability improved by 40.0%"));
    }

    #[test]
    fn every_failure_is_named() {
        let c = check_expectation(
            &e(),
            "contact_lost",
            true,
            &[0.1, 0.11],
            &[[20.0; 4], [25.0; 4]],
            QualitySeries {
                measure: "comfort",
                values: &[0.1, 0.11],
            },
        );
        assert_eq!(c.failures.len(), 6, "{:?}", c.failures);
    }
}
