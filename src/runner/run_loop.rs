//! The control loop: read joints and tactile, extract contacts, update the controller, fire
//! scripted events, command targets, advance time. Time belongs to the backend.

use super::observer::{RunObserver, TickInfo};
use crate::backend::{BackendError, Disturbance, HandBackend};
use crate::controller::{Controller, Event, Observation, StepRecord, StopReason};
use crate::hand::Finger;
use crate::hand::PadPart;
use crate::scenario::{Action, Scenario, Trigger};
use crate::tactile::{ContactExtraction, Imperfection, Matrix, extract_contact};
use std::sync::atomic::{AtomicBool, Ordering};
use thiserror::Error;

/// A run that could not be completed.
#[derive(Debug, Error)]
pub enum RunError {
    /// The backend failed.
    #[error(transparent)]
    Backend(#[from] BackendError),
    /// The scenario's controller parameters were refused.
    #[error("scenario parameters: {0}")]
    Params(#[from] crate::controller::ParamError),
}

/// What a finished run produced.
#[derive(Debug, Clone)]
pub struct RunOutcome {
    /// The controller's stop reason, or `None` when the time limit cut the run.
    pub stop: Option<StopReason>,
    /// Accepted manipulation steps, step 0 first.
    pub records: Vec<StepRecord>,
    /// Per accepted step, the sensor imperfection that changed each fingertip pad's image
    /// the most when it was sensed ([f1, f2]; simulator only, empty cells otherwise).
    pub imperfections: Vec<[Option<(Imperfection, f64)>; 2]>,
    /// The object left the grasp: its ground truth fell further than the drop distance
    /// along gravity after step 0, or neither fingertip is in contact at the end.
    pub object_dropped: bool,
    /// Backend time at the end, s.
    pub time_s: f64,
    /// Scripted events that fired, as readable lines.
    pub fired: Vec<String>,
    /// Warnings (events a backend could not carry out).
    pub warnings: Vec<String>,
}

impl RunOutcome {
    /// The stop reason's name (`time_limit` when the run was cut off).
    pub fn stop_name(&self) -> &'static str {
        self.stop.map_or("time_limit", |r| r.name())
    }

    /// A readable stop reason.
    pub fn stop_detail(&self) -> String {
        self.stop.map_or_else(
            || "the run reached its time limit".to_owned(),
            |r| r.to_string(),
        )
    }
}

fn vec3(v: &[f64; 3]) -> String {
    format!("({}, {}, {})", v[0], v[1], v[2])
}

/// How far `p` has fallen from `p0` along gravity `g` (the full distance without gravity).
fn fall_mm(p0: [f64; 3], p: [f64; 3], g: [f64; 3]) -> f64 {
    let d = [p[0] - p0[0], p[1] - p0[1], p[2] - p0[2]];
    let gn = (g[0] * g[0] + g[1] * g[1] + g[2] * g[2]).sqrt();
    if gn > 0.0 {
        (d[0] * g[0] + d[1] * g[1] + d[2] * g[2]) / gn
    } else {
        (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt()
    }
}

/// Run `scenario` on `backend` with the contact extraction `extraction`.
///
/// `cancel` is the Ctrl-C flag: once set, the controller gets the stop signal. The backend is
/// stopped (and on hardware powered off) before this returns, also on error.
pub fn run<B: HandBackend + ?Sized>(
    scenario: &Scenario,
    backend: &mut B,
    extraction: &ContactExtraction,
    observer: &mut dyn RunObserver,
    cancel: &AtomicBool,
) -> Result<RunOutcome, RunError> {
    let result = drive(scenario, backend, extraction, observer, cancel);
    let stopped = backend.stop();
    observer.on_finish();
    let outcome = result?;
    stopped?;
    Ok(outcome)
}

fn drive<B: HandBackend + ?Sized>(
    s: &Scenario,
    backend: &mut B,
    extraction: &ContactExtraction,
    observer: &mut dyn RunObserver,
    cancel: &AtomicBool,
) -> Result<RunOutcome, RunError> {
    let mut ctl = Controller::new(s.controller.clone())?;
    let [pad1, pad2] = Finger::BOTH.map(|f| Matrix::of(f, PadPart::Distal).layout());
    let mut fired = vec![false; s.events.len()];
    let mut out = RunOutcome {
        stop: None,
        records: Vec::new(),
        imperfections: Vec::new(),
        object_dropped: false,
        time_s: 0.0,
        fired: Vec::new(),
        warnings: Vec::new(),
    };
    let mut reference: Option<[f64; 3]> = None;
    let mut stopped_at: Option<f64> = None;
    let mut last_pads = [false, false];
    let mut cancelled = false;
    loop {
        let t = backend.elapsed_s();
        out.time_s = t;
        if stopped_at.is_some_and(|t0| t - t0 >= s.control.hold_after_s) {
            break;
        }
        if t >= s.control.max_time_s {
            break;
        }
        if !cancelled && cancel.load(Ordering::Relaxed) {
            cancelled = true;
            ctl.request_stop();
            out.warnings
                .push(format!("interrupted at t = {t:.3} s: stop requested"));
        }
        let accepted = out.records.last().map(|r| r.k);
        for (i, ev) in s.events.iter().enumerate() {
            let due = match ev.at {
                Trigger::Step(n) => accepted.is_some_and(|k| k >= n),
                Trigger::TimeS(t0) => t >= t0,
            };
            if fired[i] || !due {
                continue;
            }
            fired[i] = true;
            let line = fire(&ev.action, &mut ctl, backend, &mut out.warnings)?;
            out.fired.push(format!(
                "t = {t:.3} s, step {}: {line}",
                accepted.map_or(-1, i64::from)
            ));
        }
        let joints = backend.read_joints()?;
        let frame = backend.read_tactile()?;
        let contacts = [
            extract_contact(&frame, &pad1, extraction),
            extract_contact(&frame, &pad2, extraction),
        ];
        last_pads = contacts.map(|c| c.in_contact);
        let cmd = ctl.update(&Observation {
            joints,
            pads: contacts,
        });
        for e in &cmd.events {
            match e {
                Event::StepAccepted(r) => {
                    out.records.push(*r);
                    out.imperfections.push(
                        [pad1.matrix, pad2.matrix].map(|m| backend.strongest_imperfection(m)),
                    );
                    observer.on_step(r);
                }
                Event::Stopped(r) => {
                    out.stop = Some(*r);
                    stopped_at = Some(t);
                }
                Event::Opened
                | Event::Grasped { .. }
                | Event::RolesSwapped { .. }
                | Event::ExplorationUndone { .. } => {}
            }
        }
        let object = backend.object_state();
        if let Some(o) = object {
            match reference {
                None if !out.records.is_empty() => reference = Some(o.position_mm),
                Some(r)
                    if fall_mm(r, o.position_mm, s.world.gravity_m_s2)
                        > s.control.drop_distance_mm =>
                {
                    out.object_dropped = true
                }
                _ => {}
            }
        }
        let truth = backend.ground_truth_contacts();
        observer.on_tick(&TickInfo {
            time_s: t,
            joints: &joints,
            targets: &cmd.targets,
            frame: &frame,
            pads: contacts,
            object,
            ground_truth: &truth,
        });
        backend.command_targets(&cmd.targets)?;
        backend.advance(s.control.period_s)?;
    }
    if !out.records.is_empty() && !last_pads.iter().any(|&c| c) {
        out.object_dropped = true;
    }
    if out.records.is_empty() {
        // Never grasped: nothing was held.
        out.object_dropped = true;
    }
    Ok(out)
}

fn fire<B: HandBackend + ?Sized>(
    action: &Action,
    ctl: &mut Controller,
    backend: &mut B,
    warnings: &mut Vec<String>,
) -> Result<String, RunError> {
    let disturb =
        |backend: &mut B, d: Disturbance, what: String, warnings: &mut Vec<String>| match backend
            .disturb(d)
        {
            Ok(()) => Ok(what),
            Err(BackendError::Unsupported { what: cap }) => {
                warnings.push(format!(
                    "the {} backend does not support {cap}: `{what}` skipped",
                    backend.name()
                ));
                Ok(format!("{what} (skipped)"))
            }
            Err(e) => Err(RunError::Backend(e)),
        };
    match action {
        Action::Stop => {
            ctl.request_stop();
            Ok("stop requested".to_owned())
        }
        Action::Impulse { impulse_ns } => disturb(
            backend,
            Disturbance::Impulse {
                impulse_ns: *impulse_ns,
            },
            format!("impulse {} N*s on the object", vec3(impulse_ns)),
            warnings,
        ),
        Action::Force {
            force_n,
            duration_s,
        } => disturb(
            backend,
            Disturbance::Force {
                force_n: *force_n,
                duration_s: *duration_s,
            },
            format!("force {} N for {duration_s} s on the object", vec3(force_n)),
            warnings,
        ),
        Action::SetParam { name, value } => {
            let mut p = ctl.params().clone();
            if crate::scenario::set_controller_param(&mut p, name, *value) {
                ctl.set_params(p)?;
            }
            Ok(format!("controller.{name} = {value}"))
        }
    }
}
