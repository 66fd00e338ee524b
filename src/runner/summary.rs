//! The machine-readable summary of a run (`--summary PATH`) and its short human form.

use super::run_loop::RunOutcome;
use crate::grasp::BaseMeasure;
use crate::scenario::{ExpectationCheck, QualitySeries, Scenario, Unmet, check_expectation};
use serde::Serialize;
use std::collections::BTreeMap;

/// Everything a script needs to judge or plot a run.
#[derive(Debug, Clone, Serialize)]
pub struct RunSummary {
    /// Scenario name.
    pub scenario: String,
    /// Backend name.
    pub backend: String,
    /// Seed in force.
    pub seed: u64,
    /// Stop reason (snake_case; `time_limit` when cut off).
    pub stop_reason: String,
    /// The stop reason in words.
    pub stop_detail: String,
    /// Whether the object left the grasp.
    pub object_dropped: bool,
    /// Accepted manipulation steps (step 0 not counted).
    pub steps: u32,
    /// Qc per accepted step, step 0 first.
    pub qc: Vec<f64>,
    /// The quality measure driving the run (`[controller.quality] measure`).
    pub quality_measure: String,
    /// The driving measure's value per accepted step.
    pub quality: Vec<f64>,
    /// Every built-in single measure's value per accepted step, by name.
    pub measures: BTreeMap<String, Vec<f64>>,
    /// The online estimate of the driving measure's gradient for each step's independent
    /// finger, d Q / d (proximal, distal) per rad (`null` with an analytic gradient).
    pub gradient_estimate: Vec<Option<[f64; 2]>>,
    /// The same from the measure's closed form (`null` where it has none).
    pub gradient_true: Vec<Option<[f64; 2]>>,
    /// Sensed [theta2, theta3, theta5, theta6] per accepted step, degrees.
    pub joints_deg: Vec<[f64; 4]>,
    /// Grasp force F per accepted step, N.
    pub grasp_force_n: Vec<f64>,
    /// Sensed [cgx1, cgx2] per accepted step, mm.
    pub cgx_mm: Vec<[f64; 2]>,
    /// Sensed contact distance d per accepted step, mm.
    pub distance_mm: Vec<f64>,
    /// Contact distance of the commanded joints per accepted step, mm.
    pub commanded_distance_mm: Vec<f64>,
    /// Backend time of the whole run, s.
    pub sim_time_s: f64,
    /// Whether the scenario's expected outcome was met.
    pub expected_met: bool,
    /// The expectations that were not met (each written as its sentence).
    pub failures: Vec<Unmet>,
    /// Scripted events that fired.
    pub events: Vec<String>,
    /// Warnings raised during the run.
    pub warnings: Vec<String>,
}

impl RunSummary {
    /// Summarise `outcome` of `scenario` on `backend` with `seed`.
    pub fn new(scenario: &Scenario, backend: &str, seed: u64, outcome: &RunOutcome) -> Self {
        let r = &outcome.records;
        let qc: Vec<f64> = r.iter().map(|s| s.qc).collect();
        let joints: Vec<[f64; 4]> = r.iter().map(|s| s.joints_deg).collect();
        let quality: Vec<f64> = r.iter().map(|s| s.quality.value).collect();
        let measure = scenario.controller.quality.measure().name();
        let check: ExpectationCheck = check_expectation(
            &scenario.expect,
            outcome.stop_name(),
            outcome.object_dropped,
            &qc,
            &joints,
            QualitySeries {
                measure,
                values: &quality,
            },
        );
        let measures = BaseMeasure::ALL
            .iter()
            .enumerate()
            .map(|(i, m)| {
                let v: Vec<f64> = r.iter().map(|s| s.quality.measures[i]).collect();
                (m.name().to_owned(), v)
            })
            .collect();
        RunSummary {
            scenario: scenario.name.clone(),
            backend: backend.to_owned(),
            seed,
            stop_reason: outcome.stop_name().to_owned(),
            stop_detail: outcome.stop_detail(),
            object_dropped: outcome.object_dropped,
            steps: r.len().saturating_sub(1) as u32,
            qc,
            quality_measure: measure.to_owned(),
            quality,
            measures,
            gradient_estimate: r.iter().map(|s| s.quality.gradient_estimate).collect(),
            gradient_true: r.iter().map(|s| s.quality.gradient_true).collect(),
            joints_deg: joints,
            grasp_force_n: r.iter().map(|s| s.grasp_force_n).collect(),
            cgx_mm: r.iter().map(|s| s.cgx_mm).collect(),
            distance_mm: r.iter().map(|s| s.distance_mm).collect(),
            commanded_distance_mm: r.iter().map(|s| s.commanded_distance_mm).collect(),
            sim_time_s: outcome.time_s,
            expected_met: check.met(),
            failures: check.unmet,
            events: outcome.fired.clone(),
            warnings: outcome.warnings.clone(),
        }
    }

    /// A few lines for a person.
    pub fn human(&self) -> String {
        let qc = match (self.qc.first(), self.qc.last()) {
            (Some(a), Some(b)) => format!("{a:.4} -> {b:.4}"),
            _ => "n/a (no grasp)".to_owned(),
        };
        let mut s = format!(
            "scenario {} on {} (seed {})\n  stop:   {}: {}\n  steps:  {}\n  Qc:     {}\n  object: {}\n  time:   {:.2} s\n",
            self.scenario,
            self.backend,
            self.seed,
            self.stop_reason,
            self.stop_detail,
            self.steps,
            qc,
            if self.object_dropped {
                "dropped"
            } else {
                "held"
            },
            self.sim_time_s,
        );
        if self.quality_measure != "comfort"
            && let (Some(a), Some(b)) = (self.quality.first(), self.quality.last())
        {
            s.push_str(&format!(
                "  quality: {} {a:.4} -> {b:.4}\n",
                self.quality_measure
            ));
        }
        for e in &self.events {
            s.push_str(&format!("  event:  {e}\n"));
        }
        for w in &self.warnings {
            s.push_str(&format!("  warning: {w}\n"));
        }
        if self.expected_met {
            s.push_str("  result: expected outcome met\n");
        } else {
            for f in &self.failures {
                s.push_str(&format!("  NOT MET: {f}\n"));
            }
        }
        s
    }
}
