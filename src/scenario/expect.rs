//! Judging a finished run against the scenario's expected outcome.

use super::schema::Expectation;

/// One expectation a run did not meet, with the data that shows it. `Display` gives the
/// sentence of `--summary`, of the human summary and of `runs.csv`'s `failure` column;
/// [`Unmet::parse`] reads such a sentence back (its numbers at the printed precision).
#[derive(Debug, Clone, PartialEq)]
pub enum Unmet {
    /// The run stopped for a reason the scenario does not expect.
    StopReason {
        /// The stop reason of the run.
        got: String,
        /// The expected ones.
        expected: Vec<String>,
    },
    /// The object was dropped (`dropped`) or held against the expectation.
    ObjectState {
        /// The object left the grasp.
        dropped: bool,
    },
    /// Fewer accepted steps than `min_steps`.
    TooFewSteps {
        /// Accepted steps.
        steps: u32,
        /// `min_steps`.
        min: u32,
    },
    /// More accepted steps than `max_steps`.
    TooManySteps {
        /// Accepted steps.
        steps: u32,
        /// `max_steps`.
        max: u32,
    },
    /// The driving measure rose from one accepted step to the next.
    QualityRose {
        /// The measure's name (`comfort` = Qc).
        measure: String,
        /// The step at which it rose.
        step: usize,
        /// Its value at the step before.
        from: f64,
        /// Its value at `step`.
        to: f64,
    },
    /// The driving measure improved by less than `min_quality_improvement_fraction`.
    QualityImprovedTooLittle {
        /// The measure's name (`comfort` = Qc).
        measure: String,
        /// (Q0 - QN) / Q0.
        fraction: f64,
        /// Q0.
        initial: f64,
        /// QN.
        last: f64,
        /// The expected fraction.
        min: f64,
    },
    /// No positive value of the driving measure at step 0.
    NoQualityToJudge {
        /// The measure's name (`comfort` = Qc).
        measure: String,
    },
    /// Qc fell by less than `min_qc_drop_fraction`.
    QcDroppedTooLittle {
        /// (Qc0 - QcN) / Qc0.
        fraction: f64,
        /// Qc0.
        initial: f64,
        /// QcN.
        last: f64,
        /// The expected fraction.
        min: f64,
    },
    /// No Qc values to judge the drop.
    NoQc,
    /// The joints did not end closer to 0 (sum of |theta| over the four joints, degrees).
    JointsNotCloserToZero {
        /// At the first accepted step, deg.
        first_deg: f64,
        /// At the last accepted step, deg.
        last_deg: f64,
    },
    /// No joint values to judge.
    NoJoints,
}

/// The name a measure has in the sentences (`comfort` is the paper's Qc).
fn shown(measure: &str) -> &str {
    if measure == "comfort" { "Qc" } else { measure }
}

impl std::fmt::Display for Unmet {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Unmet::StopReason { got, expected } => write!(
                f,
                "stopped on `{got}`, expected one of: {}",
                expected.join(", ")
            ),
            Unmet::ObjectState { dropped: true } => {
                f.write_str("the object was dropped, expected it held")
            }
            Unmet::ObjectState { dropped: false } => {
                f.write_str("the object was held, expected it dropped")
            }
            Unmet::TooFewSteps { steps, min } => {
                write!(f, "{steps} steps accepted, expected at least {min}")
            }
            Unmet::TooManySteps { steps, max } => {
                write!(f, "{steps} steps accepted, expected at most {max}")
            }
            Unmet::QualityRose {
                measure,
                step,
                from,
                to,
            } => write!(
                f,
                "{} rose over accepted steps at step {step}: {from:.6} -> {to:.6}",
                shown(measure)
            ),
            Unmet::QualityImprovedTooLittle {
                measure,
                fraction,
                initial,
                last,
                min,
            } => write!(
                f,
                "{} improved by {:.1}% ({initial:.5} -> {last:.5}), expected at least {:.1}%",
                shown(measure),
                100.0 * fraction,
                100.0 * min
            ),
            Unmet::NoQualityToJudge { measure } => write!(
                f,
                "no positive {} value at step 0 to judge its improvement",
                shown(measure)
            ),
            Unmet::QcDroppedTooLittle {
                fraction,
                initial,
                last,
                min,
            } => write!(
                f,
                "Qc fell by {:.1}% ({initial:.5} -> {last:.5}), expected at least {:.1}%",
                100.0 * fraction,
                100.0 * min
            ),
            Unmet::NoQc => f.write_str("no Qc values to judge the Qc drop"),
            Unmet::JointsNotCloserToZero {
                first_deg,
                last_deg,
            } => write!(
                f,
                "joints did not end closer to 0: sum |theta| {first_deg:.2} -> {last_deg:.2} deg"
            ),
            Unmet::NoJoints => f.write_str("no joint values to judge"),
        }
    }
}

/// The holes of `s` between the literal `pieces` of a sentence template (`pieces[0]` is the
/// sentence's start, the last piece its end), or `None` when `s` does not fit it.
fn holes<'a>(s: &'a str, pieces: &[&str]) -> Option<Vec<&'a str>> {
    let (first, inner) = pieces.split_first()?;
    let (last, middle) = inner.split_last()?;
    let mut rest = s.strip_prefix(first)?.strip_suffix(last)?;
    let mut out = Vec::with_capacity(inner.len());
    for p in middle {
        let at = rest.find(p)?;
        out.push(&rest[..at]);
        rest = &rest[at + p.len()..];
    }
    out.push(rest);
    Some(out)
}

impl Unmet {
    /// Read back a sentence that `Display` wrote, or `None` for any other text. Numbers come
    /// back at the precision the sentence prints them with.
    pub fn parse(s: &str) -> Option<Unmet> {
        let num = |t: &str| t.parse::<f64>().ok();
        let percent = |t: &str| num(t).map(|v| v / 100.0);
        let measure = |t: &str| if t == "Qc" { "comfort" } else { t }.to_owned();
        if let Some(h) = holes(s, &["stopped on `", "`, expected one of: ", ""]) {
            return Some(Unmet::StopReason {
                got: h[0].to_owned(),
                expected: h[1].split(", ").map(str::to_owned).collect(),
            });
        }
        match s {
            "the object was dropped, expected it held" => {
                return Some(Unmet::ObjectState { dropped: true });
            }
            "the object was held, expected it dropped" => {
                return Some(Unmet::ObjectState { dropped: false });
            }
            "no Qc values to judge the Qc drop" => return Some(Unmet::NoQc),
            "no joint values to judge" => return Some(Unmet::NoJoints),
            _ => {}
        }
        if let Some(h) = holes(s, &["", " steps accepted, expected at least ", ""]) {
            return Some(Unmet::TooFewSteps {
                steps: h[0].parse().ok()?,
                min: h[1].parse().ok()?,
            });
        }
        if let Some(h) = holes(s, &["", " steps accepted, expected at most ", ""]) {
            return Some(Unmet::TooManySteps {
                steps: h[0].parse().ok()?,
                max: h[1].parse().ok()?,
            });
        }
        if let Some(h) = holes(
            s,
            &["", " rose over accepted steps at step ", ": ", " -> ", ""],
        ) {
            return Some(Unmet::QualityRose {
                measure: measure(h[0]),
                step: h[1].parse().ok()?,
                from: num(h[2])?,
                to: num(h[3])?,
            });
        }
        let change = ["% (", " -> ", "), expected at least ", "%"];
        if let Some(h) = holes(s, &[&["Qc fell by "][..], &change[..]].concat()) {
            return Some(Unmet::QcDroppedTooLittle {
                fraction: percent(h[0])?,
                initial: num(h[1])?,
                last: num(h[2])?,
                min: percent(h[3])?,
            });
        }
        if let Some(h) = holes(s, &[&["", " improved by "][..], &change[..]].concat()) {
            return Some(Unmet::QualityImprovedTooLittle {
                measure: measure(h[0]),
                fraction: percent(h[1])?,
                initial: num(h[2])?,
                last: num(h[3])?,
                min: percent(h[4])?,
            });
        }
        if let Some(h) = holes(
            s,
            &["no positive ", " value at step 0 to judge its improvement"],
        ) {
            return Some(Unmet::NoQualityToJudge {
                measure: measure(h[0]),
            });
        }
        let h = holes(
            s,
            &[
                "joints did not end closer to 0: sum |theta| ",
                " -> ",
                " deg",
            ],
        )?;
        Some(Unmet::JointsNotCloserToZero {
            first_deg: num(h[0])?,
            last_deg: num(h[1])?,
        })
    }
}

impl serde::Serialize for Unmet {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_str(self)
    }
}

/// The facts of a run that the expectation is checked against.
#[derive(Debug, Clone, PartialEq)]
pub struct ExpectationCheck {
    /// Every expectation that was not met (empty = met).
    pub unmet: Vec<Unmet>,
}

impl ExpectationCheck {
    /// All expectations met.
    pub fn met(&self) -> bool {
        self.unmet.is_empty()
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
    let mut unmet = Vec::new();
    if !e.stop_reason.iter().any(|r| r == stop_reason) {
        unmet.push(Unmet::StopReason {
            got: stop_reason.to_owned(),
            expected: e.stop_reason.clone(),
        });
    }
    if e.object_held == object_dropped {
        unmet.push(Unmet::ObjectState {
            dropped: object_dropped,
        });
    }
    let steps = qc.len().saturating_sub(1) as u32;
    if let Some(min) = e.min_steps
        && steps < min
    {
        unmet.push(Unmet::TooFewSteps { steps, min });
    }
    if let Some(max) = e.max_steps
        && steps > max
    {
        unmet.push(Unmet::TooManySteps { steps, max });
    }
    let q = quality.values;
    let measure = quality.measure.to_owned();
    if let Some(w) = q.windows(2).position(|w| w[1] > w[0]) {
        unmet.push(Unmet::QualityRose {
            measure: measure.clone(),
            step: w + 1,
            from: q[w],
            to: q[w + 1],
        });
    }
    if let Some(min) = e.min_quality_improvement_fraction {
        match (q.first(), q.last()) {
            (Some(&q0), Some(&qn)) if q0 > 0.0 => {
                let fraction = (q0 - qn) / q0;
                if fraction < min {
                    unmet.push(Unmet::QualityImprovedTooLittle {
                        measure,
                        fraction,
                        initial: q0,
                        last: qn,
                        min,
                    });
                }
            }
            _ => unmet.push(Unmet::NoQualityToJudge { measure }),
        }
    }
    if let Some(min) = e.min_qc_drop_fraction {
        match (qc.first(), qc.last()) {
            (Some(&q0), Some(&qn)) if q0 > 0.0 => {
                let fraction = (q0 - qn) / q0;
                if fraction < min {
                    unmet.push(Unmet::QcDroppedTooLittle {
                        fraction,
                        initial: q0,
                        last: qn,
                        min,
                    });
                }
            }
            _ => unmet.push(Unmet::NoQc),
        }
    }
    if e.joints_closer_to_zero == Some(true) {
        let size = |q: &[f64; 4]| q.iter().map(|v| v.abs()).sum::<f64>();
        match (joints_deg.first(), joints_deg.last()) {
            (Some(a), Some(b)) if size(b) < size(a) => {}
            (Some(a), Some(b)) => unmet.push(Unmet::JointsNotCloserToZero {
                first_deg: size(a),
                last_deg: size(b),
            }),
            _ => unmet.push(Unmet::NoJoints),
        }
    }
    ExpectationCheck { unmet }
}

/// One unmet expectation of each kind, with numbers that the sentences print exactly.
#[cfg(test)]
pub(crate) fn unmet_examples() -> Vec<Unmet> {
    vec![
        Unmet::StopReason {
            got: "contact_lost".into(),
            expected: vec!["quality_worsened".into(), "step_limit".into()],
        },
        Unmet::ObjectState { dropped: true },
        Unmet::ObjectState { dropped: false },
        Unmet::TooFewSteps { steps: 3, min: 15 },
        Unmet::TooManySteps { steps: 40, max: 30 },
        Unmet::QualityRose {
            measure: "comfort".into(),
            step: 7,
            from: 0.081234,
            to: 0.0825,
        },
        Unmet::QualityRose {
            measure: "manipulability".into(),
            step: 1,
            from: 0.5,
            to: 0.625,
        },
        Unmet::QualityImprovedTooLittle {
            measure: "friction_margin".into(),
            fraction: 0.25,
            initial: 0.5,
            last: 0.375,
            min: 0.5,
        },
        Unmet::QualityImprovedTooLittle {
            measure: "comfort".into(),
            fraction: -0.125,
            initial: 0.08,
            last: 0.09,
            min: 0.75,
        },
        Unmet::NoQualityToJudge {
            measure: "weighted".into(),
        },
        Unmet::QcDroppedTooLittle {
            fraction: 0.5,
            initial: 0.08,
            last: 0.04,
            min: 0.75,
        },
        Unmet::NoQc,
        Unmet::JointsNotCloserToZero {
            first_deg: 40.25,
            last_deg: 52.5,
        },
        Unmet::NoJoints,
    ]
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
        assert!(c.met(), "{:?}", c.unmet);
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
        assert_eq!(c.unmet.len(), 1, "{:?}", c.unmet);
        assert!(
            c.unmet[0]
                .to_string()
                .starts_with("manipulability improved by 40.0%")
        );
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
        assert_eq!(c.unmet.len(), 6, "{:?}", c.unmet);
    }

    #[test]
    fn every_sentence_reads_back_as_its_unmet_expectation() {
        for u in unmet_examples() {
            let text = u.to_string();
            assert_eq!(Unmet::parse(&text), Some(u.clone()), "{text}");
        }
        // As `check_expectation` writes them, at full precision: the same sentence again.
        let e = Expectation {
            min_quality_improvement_fraction: Some(0.9),
            ..e()
        };
        let c = check_expectation(
            &e,
            "contact_lost",
            true,
            &[0.1, 0.1 / 3.0, 0.07],
            &[[20.0; 4], [25.0 / 3.0; 4], [30.0; 4]],
            QualitySeries {
                measure: "manipulability",
                values: &[0.3, 0.2 / 3.0, 0.25],
            },
        );
        assert_eq!(c.unmet.len(), 6, "{:?}", c.unmet);
        for u in &c.unmet {
            let text = u.to_string();
            let back = Unmet::parse(&text).map(|b| b.to_string());
            assert_eq!(back.as_deref(), Some(text.as_str()));
        }
        assert_eq!(Unmet::parse("the hand caught fire"), None);
        assert_eq!(Unmet::parse("x steps accepted, expected at least 3"), None);
    }
}
