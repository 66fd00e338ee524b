//! `report.json` and the human report: success rate with its Wilson interval, stop reasons,
//! drops and the distribution of the Qc drop, computed from the rows alone (so a merge of
//! shards reports exactly what one unsharded run reports).

use super::row::{RunRow, RunStatus};
use crate::scenario::Unmet;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// z of a two-sided 95 % normal interval.
const Z95: f64 = 1.959_963_984_540_054;

/// The Wilson score interval of `k` successes in `n` trials at 95 % ([0, 1] for n = 0).
pub fn wilson_interval(k: u64, n: u64) -> [f64; 2] {
    if n == 0 {
        return [0.0, 1.0];
    }
    let n_f = n as f64;
    let p = k as f64 / n_f;
    let z2 = Z95 * Z95;
    let denom = 1.0 + z2 / n_f;
    let centre = (p + z2 / (2.0 * n_f)) / denom;
    let half = Z95 * (p * (1.0 - p) / n_f + z2 / (4.0 * n_f * n_f)).sqrt() / denom;
    [(centre - half).max(0.0), (centre + half).min(1.0)]
}

/// The `q`-quantile of sorted `v` with linear interpolation between order statistics
/// (Hyndman & Fan type 7, the default of R and numpy).
pub fn quantile(sorted: &[f64], q: f64) -> Option<f64> {
    if sorted.is_empty() {
        return None;
    }
    let h = (sorted.len() - 1) as f64 * q.clamp(0.0, 1.0);
    let lo = h.floor() as usize;
    let hi = h.ceil() as usize;
    Some(sorted[lo] + (h - lo as f64) * (sorted[hi] - sorted[lo]))
}

/// Quantiles of a fraction (the Qc drop, the driving measure's improvement) over `ok` runs.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Quantiles {
    /// 5 %.
    pub p05: Option<f64>,
    /// 25 %.
    pub p25: Option<f64>,
    /// Median.
    pub p50: Option<f64>,
    /// 75 %.
    pub p75: Option<f64>,
    /// 95 %.
    pub p95: Option<f64>,
}

/// How fast the campaign ran (differs between repeats and between sharded and whole runs).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Throughput {
    /// Runs carried out by this invocation (or, merged, by all shards).
    pub runs_executed: u64,
    /// Wall time, s (merged: the sum over shards).
    pub elapsed_s: f64,
    /// runs_executed / elapsed_s.
    pub runs_per_s: f64,
    /// Worker threads (merged: the largest).
    pub jobs: usize,
    /// Peak resident memory of the process, MiB (merged: the largest), where known.
    pub peak_rss_mib: Option<f64>,
}

impl Throughput {
    /// `runs_executed` runs in `elapsed_s` on `jobs` workers (runs_per_s derived; 0 when no
    /// time passed).
    pub fn new(runs_executed: u64, elapsed_s: f64, jobs: usize, peak_rss_mib: Option<f64>) -> Self {
        Throughput {
            runs_executed,
            elapsed_s,
            runs_per_s: if elapsed_s > 0.0 {
                runs_executed as f64 / elapsed_s
            } else {
                0.0
            },
            jobs,
            peak_rss_mib,
        }
    }
}

/// `report.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Report {
    /// Campaign name.
    pub campaign: String,
    /// Base scenario name.
    pub scenario: String,
    /// Backend the runs used.
    pub backend: String,
    /// Runs the campaign plans (all shards).
    pub planned_runs: u64,
    /// Rows in this report.
    pub runs: u64,
    /// Rows whose run was carried out.
    pub ok: u64,
    /// Rows whose drawn conditions were invalid.
    pub invalid: u64,
    /// Rows whose backend failed.
    pub error: u64,
    /// Runs that met the scenario's expected outcome.
    pub met: u64,
    /// met / ok (0 when no run was carried out).
    pub success_rate: f64,
    /// Wilson 95 % interval of the success rate.
    pub success_ci: [f64; 2],
    /// The campaign's threshold, if it sets one.
    pub min_success_rate: Option<f64>,
    /// Carried-out runs per stop reason.
    pub stop_reasons: BTreeMap<String, u64>,
    /// Carried-out runs in which the object was dropped.
    pub object_dropped: u64,
    /// Quantiles of (Qc0 - QcN) / Qc0 over carried-out runs with a grasp.
    pub qc_drop_fraction: Quantiles,
    /// Median of accepted steps over carried-out runs.
    pub steps_median: Option<f64>,
    /// The quality measure driving the runs (that of the first carried-out run).
    #[serde(default)]
    pub quality_measure: Option<String>,
    /// Quantiles of (Q0 - QN) / Q0 of the driving measure over carried-out runs with a grasp.
    #[serde(default)]
    pub quality_improvement_fraction: Quantiles,
    /// Median final value of every built-in measure over carried-out runs with a grasp.
    #[serde(default)]
    pub final_measures_median: BTreeMap<String, Option<f64>>,
    /// Unmet expectations, counted by their kind (the first words of each failure).
    pub failure_kinds: BTreeMap<String, u64>,
    /// Speed of this invocation.
    pub throughput: Throughput,
}

/// What an unmet expectation is about, for counting: the first clause of its sentence with
/// every number written as `#` ("stopped on `contact_lost`", "Qc fell by #%",
/// "# steps accepted").
pub fn failure_kind(u: &Unmet) -> String {
    let shown = |m: &str| if m == "comfort" { "Qc" } else { m }.to_owned();
    // A percentage as its sentence prints it, its digits written as `#` ("-#", "inf").
    let percent = |fraction: &f64| {
        let text = format!("{:.1}", 100.0 * fraction);
        let digits = text.trim_start_matches('-');
        let sign = &text[..text.len() - digits.len()];
        if digits.starts_with(|c: char| c.is_ascii_digit()) {
            format!("{sign}#")
        } else {
            text
        }
    };
    match u {
        Unmet::StopReason { got, .. } => format!("stopped on `{got}`"),
        Unmet::ObjectState { dropped: true } => "the object was dropped".to_owned(),
        Unmet::ObjectState { dropped: false } => "the object was held".to_owned(),
        Unmet::TooFewSteps { .. } | Unmet::TooManySteps { .. } => "# steps accepted".to_owned(),
        Unmet::QualityRose { measure, .. } => {
            format!("{} rose over accepted steps at step #", shown(measure))
        }
        Unmet::QualityImprovedTooLittle {
            measure, fraction, ..
        } => format!("{} improved by {}%", shown(measure), percent(fraction)),
        Unmet::NoQualityToJudge { measure } => format!(
            "no positive {} value at step # to judge its improvement",
            shown(measure)
        ),
        Unmet::QcDroppedTooLittle { fraction, .. } => format!("Qc fell by {}%", percent(fraction)),
        Unmet::NoQc => "no Qc values to judge the Qc drop".to_owned(),
        Unmet::JointsNotCloserToZero { .. } => "joints did not end closer to #".to_owned(),
        Unmet::NoJoints => "no joint values to judge".to_owned(),
    }
}

impl Report {
    /// The report of `rows` (any order).
    pub fn new(
        campaign: &str,
        scenario: &str,
        backend: &str,
        planned_runs: u64,
        min_success_rate: Option<f64>,
        rows: &[RunRow],
        throughput: Throughput,
    ) -> Report {
        let ok_rows: Vec<&RunRow> = rows.iter().filter(|r| r.status == RunStatus::Ok).collect();
        let count = |s: RunStatus| rows.iter().filter(|r| r.status == s).count() as u64;
        let ok = ok_rows.len() as u64;
        let met = ok_rows.iter().filter(|r| r.met()).count() as u64;
        let mut stop_reasons = BTreeMap::new();
        let mut failure_kinds = BTreeMap::new();
        let mut drops: Vec<f64> = Vec::new();
        let mut steps: Vec<f64> = Vec::new();
        let mut dropped = 0;
        let mut improvements: Vec<f64> = Vec::new();
        let mut finals: [Vec<f64>; 4] = Default::default();
        let mut quality_measure = None;
        for r in &ok_rows {
            let Some(res) = &r.result else { continue };
            if quality_measure.is_none() && !res.quality.measure.is_empty() {
                quality_measure = Some(res.quality.measure.clone());
            }
            if let Some(d) = res.quality.improvement_fraction().filter(|d| d.is_finite()) {
                improvements.push(d);
            }
            if let Some(m) = res.quality.finals {
                for (v, x) in finals.iter_mut().zip(m) {
                    v.push(x);
                }
            }
            *stop_reasons.entry(res.stop_reason.clone()).or_insert(0) += 1;
            dropped += u64::from(res.object_dropped);
            steps.push(f64::from(res.steps));
            if let Some(d) = res.qc_drop_fraction().filter(|d| d.is_finite()) {
                drops.push(d);
            }
            if !res.expected_met {
                for u in &res.unmet {
                    *failure_kinds.entry(failure_kind(u)).or_insert(0) += 1;
                }
            }
        }
        drops.sort_by(f64::total_cmp);
        steps.sort_by(f64::total_cmp);
        improvements.sort_by(f64::total_cmp);
        let final_measures_median = crate::grasp::BaseMeasure::ALL
            .iter()
            .zip(finals.iter_mut())
            .map(|(m, v)| {
                v.sort_by(f64::total_cmp);
                (m.name().to_owned(), quantile(v, 0.5))
            })
            .collect();
        let qi = |p| quantile(&improvements, p);
        let q = |p| quantile(&drops, p);
        Report {
            campaign: campaign.to_owned(),
            scenario: scenario.to_owned(),
            backend: backend.to_owned(),
            planned_runs,
            runs: rows.len() as u64,
            ok,
            invalid: count(RunStatus::Invalid),
            error: count(RunStatus::Error),
            met,
            success_rate: if ok > 0 { met as f64 / ok as f64 } else { 0.0 },
            success_ci: wilson_interval(met, ok),
            min_success_rate,
            stop_reasons,
            object_dropped: dropped,
            qc_drop_fraction: Quantiles {
                p05: q(0.05),
                p25: q(0.25),
                p50: q(0.5),
                p75: q(0.75),
                p95: q(0.95),
            },
            steps_median: quantile(&steps, 0.5),
            quality_measure,
            quality_improvement_fraction: Quantiles {
                p05: qi(0.05),
                p25: qi(0.25),
                p50: qi(0.5),
                p75: qi(0.75),
                p95: qi(0.95),
            },
            final_measures_median,
            failure_kinds,
            throughput,
        }
    }

    /// Below the campaign's `min_success_rate`.
    pub fn below_threshold(&self) -> bool {
        self.min_success_rate.is_some_and(|m| self.success_rate < m)
    }

    /// The short report for a person.
    pub fn human(&self) -> String {
        let pct = |x: f64| format!("{:.1}%", 100.0 * x);
        let opt = |x: Option<f64>| x.map_or_else(|| "n/a".to_owned(), pct);
        let mut s = format!(
            "campaign {} ({} on {}): {} of {} planned runs\n",
            self.campaign, self.scenario, self.backend, self.runs, self.planned_runs
        );
        s.push_str(&format!(
            "  success: {}/{} = {} (95% CI {} - {})\n",
            self.met,
            self.ok,
            pct(self.success_rate),
            pct(self.success_ci[0]),
            pct(self.success_ci[1])
        ));
        if self.invalid + self.error > 0 {
            s.push_str(&format!(
                "  not run: {} invalid draws, {} backend errors\n",
                self.invalid, self.error
            ));
        }
        s.push_str(&format!("  dropped: {}\n", self.object_dropped));
        let reasons: Vec<String> = self
            .stop_reasons
            .iter()
            .map(|(k, v)| format!("{k} {v}"))
            .collect();
        s.push_str(&format!("  stops:   {}\n", reasons.join(", ")));
        let q = &self.qc_drop_fraction;
        s.push_str(&format!(
            "  Qc drop: median {} (5% {}, 95% {})\n",
            opt(q.p50),
            opt(q.p05),
            opt(q.p95)
        ));
        if let Some(m) = self.quality_measure.as_deref().filter(|m| *m != "comfort") {
            let q = &self.quality_improvement_fraction;
            s.push_str(&format!(
                "  {m} improvement: median {} (5% {}, 95% {})\n",
                opt(q.p50),
                opt(q.p05),
                opt(q.p95)
            ));
        }
        let finals: Vec<String> = self
            .final_measures_median
            .iter()
            .map(|(k, v)| {
                format!(
                    "{k} {}",
                    v.map_or_else(|| "n/a".to_owned(), |x| format!("{x:.4}"))
                )
            })
            .collect();
        if !finals.is_empty() {
            s.push_str(&format!("  final medians: {}\n", finals.join(", ")));
        }
        for (k, v) in &self.failure_kinds {
            s.push_str(&format!("  unmet:   {v} x {k}\n"));
        }
        let t = &self.throughput;
        s.push_str(&format!(
            "  speed:   {} runs in {:.1} s, {:.2} runs/s on {} jobs{}\n",
            t.runs_executed,
            t.elapsed_s,
            t.runs_per_s,
            t.jobs,
            t.peak_rss_mib
                .map_or_else(String::new, |m| format!(", peak RSS {m:.0} MiB"))
        ));
        if let Some(m) = self.min_success_rate {
            s.push_str(&format!(
                "  result:  {} the required {}\n",
                if self.below_threshold() {
                    "BELOW"
                } else {
                    "meets"
                },
                pct(m)
            ));
        }
        s
    }
}

/// Peak resident set size of this process, MiB (Linux `/proc/self/status` VmHWM).
pub fn peak_rss_mib() -> Option<f64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kib: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib / 1024.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wilson_matches_published_values() {
        // Independently: Wilson (1927) / Newcombe (1998) table, 81 of 263 -> 0.2553-0.3662.
        let [lo, hi] = wilson_interval(81, 263);
        assert!(
            (lo - 0.2553).abs() < 5e-4 && (hi - 0.3662).abs() < 5e-4,
            "{lo} {hi}"
        );
        // 0 of 10 -> [0, 0.2775]; 10 of 10 -> [0.7225, 1].
        let [lo, hi] = wilson_interval(0, 10);
        assert!(lo == 0.0 && (hi - 0.2775).abs() < 5e-4, "{lo} {hi}");
        let [lo, hi] = wilson_interval(10, 10);
        assert!(
            (lo - 0.7225).abs() < 5e-4 && (hi - 1.0).abs() < 1e-12,
            "{lo} {hi}"
        );
        assert_eq!(wilson_interval(0, 0), [0.0, 1.0]);
    }

    #[test]
    fn quantiles_interpolate_like_numpy() {
        // numpy.quantile([1, 2, 3, 4], [0.05, 0.5, 0.95]) = [1.15, 2.5, 3.85].
        let v = [1.0, 2.0, 3.0, 4.0];
        let got = [0.05, 0.5, 0.95].map(|q| quantile(&v, q).unwrap());
        for (g, w) in got.iter().zip([1.15, 2.5, 3.85]) {
            assert!((g - w).abs() < 1e-12, "{got:?}");
        }
        assert_eq!(quantile(&[], 0.5), None);
    }

    /// The kinds counted before the sentences were typed: the sentence's first clause (up to
    /// a comma, colon or parenthesis) with every number written as `#`.
    fn kind_of_sentence(sentence: &str) -> String {
        let clause = sentence
            .split([',', ':', '('])
            .next()
            .unwrap_or(sentence)
            .trim();
        let mut out = String::new();
        let mut in_number = false;
        for c in clause.chars() {
            if c.is_ascii_digit() || (in_number && c == '.') {
                if !in_number {
                    out.push('#');
                }
                in_number = true;
            } else {
                in_number = false;
                out.push(c);
            }
        }
        out
    }

    #[test]
    fn failure_kinds_drop_the_numbers() {
        let fell = Unmet::QcDroppedTooLittle {
            fraction: 0.12,
            initial: 0.04,
            last: 0.035,
            min: 0.75,
        };
        assert_eq!(failure_kind(&fell), "Qc fell by #%");
        let stop = Unmet::StopReason {
            got: "contact_lost".into(),
            expected: vec!["a".into(), "b".into()],
        };
        assert_eq!(failure_kind(&stop), "stopped on `contact_lost`");
        let few = Unmet::TooFewSteps { steps: 12, min: 15 };
        assert_eq!(failure_kind(&few), "# steps accepted");
    }

    #[test]
    fn every_kind_is_the_first_clause_of_its_sentence_without_numbers() {
        let mut all = crate::scenario::unmet_examples();
        for r in crate::controller::StopReason::NAMES {
            all.push(Unmet::StopReason {
                got: (*r).to_owned(),
                expected: vec!["time_limit".into()],
            });
        }
        for m in [
            "comfort",
            "friction_margin",
            "manipulability",
            "joint_limit_distance",
            "weighted",
        ] {
            all.push(Unmet::QualityRose {
                measure: m.into(),
                step: 3,
                from: 0.5,
                to: 0.6,
            });
            all.push(Unmet::NoQualityToJudge { measure: m.into() });
            all.push(Unmet::QualityImprovedTooLittle {
                measure: m.into(),
                fraction: -0.25,
                initial: 0.4,
                last: 0.5,
                min: 0.1,
            });
        }
        for fraction in [-0.125, -1e-4, -0.0, 0.0, 0.5, f64::NEG_INFINITY, f64::NAN] {
            all.push(Unmet::QcDroppedTooLittle {
                fraction,
                initial: 0.08,
                last: 0.09,
                min: 0.75,
            });
            all.push(Unmet::QualityImprovedTooLittle {
                measure: "weighted".into(),
                fraction,
                initial: 0.4,
                last: 0.5,
                min: 0.1,
            });
        }
        for u in &all {
            assert_eq!(failure_kind(u), kind_of_sentence(&u.to_string()), "{u:?}");
        }
    }
}
