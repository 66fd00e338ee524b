//! Observers of a run: the loop tells them about every tick and every accepted step.

use crate::backend::{GroundTruthContact, ObjectState};
use crate::controller::StepRecord;
use crate::hand::JointVector;
use crate::tactile::{PadContact, TactileFrame};
use indicatif::{ProgressBar, ProgressStyle};

/// What happened on one control tick.
#[derive(Debug, Clone, Copy)]
pub struct TickInfo<'a> {
    /// Backend time, s.
    pub time_s: f64,
    /// Actual joints, rad.
    pub joints: &'a JointVector,
    /// Targets sent on this tick, rad.
    pub targets: &'a JointVector,
    /// The tactile frame read on this tick.
    pub frame: &'a TactileFrame,
    /// Fingertip contacts [f1, f2] extracted from it.
    pub pads: [PadContact; 2],
    /// Object ground truth, if the backend has it.
    pub object: Option<ObjectState>,
    /// Physics contacts, if the backend has them.
    pub ground_truth: &'a [GroundTruthContact],
}

/// Receives a run's ticks and steps. Every method has an empty default.
pub trait RunObserver {
    /// One control tick.
    fn on_tick(&mut self, _tick: &TickInfo<'_>) {}
    /// One accepted manipulation step.
    fn on_step(&mut self, _step: &StepRecord) {}
    /// The run ended.
    fn on_finish(&mut self) {}
}

/// Observes nothing.
pub struct NoObserver;

impl RunObserver for NoObserver {}

/// A progress bar on a terminal (hidden otherwise), over the run's time budget.
pub struct ProgressObserver {
    bar: ProgressBar,
    steps: u32,
}

impl ProgressObserver {
    /// A bar for a run of at most `max_time_s`; drawn only when `visible`.
    pub fn new(max_time_s: f64, visible: bool) -> Self {
        let bar = if visible {
            ProgressBar::new((max_time_s * 1000.0) as u64)
        } else {
            ProgressBar::hidden()
        };
        if let Ok(style) =
            ProgressStyle::with_template("{spinner} [{elapsed_precise}] {bar:30} t = {msg}")
        {
            bar.set_style(style);
        }
        ProgressObserver { bar, steps: 0 }
    }
}

impl RunObserver for ProgressObserver {
    fn on_tick(&mut self, tick: &TickInfo<'_>) {
        self.bar.set_position((tick.time_s * 1000.0) as u64);
        if ((tick.time_s * 1000.0) as u64).is_multiple_of(100) {
            self.bar
                .set_message(format!("{:.1} s, {} steps", tick.time_s, self.steps));
        }
    }
    fn on_step(&mut self, step: &StepRecord) {
        self.steps = step.k;
    }
    fn on_finish(&mut self) {
        self.bar.finish_and_clear();
    }
}

impl<A: RunObserver, B: RunObserver> RunObserver for (A, B) {
    fn on_tick(&mut self, tick: &TickInfo<'_>) {
        self.0.on_tick(tick);
        self.1.on_tick(tick);
    }
    fn on_step(&mut self, step: &StepRecord) {
        self.0.on_step(step);
        self.1.on_step(step);
    }
    fn on_finish(&mut self) {
        self.0.on_finish();
        self.1.on_finish();
    }
}

/// An observer that may be absent (a recording the flags did not ask for).
impl<T: RunObserver> RunObserver for Option<T> {
    fn on_tick(&mut self, tick: &TickInfo<'_>) {
        if let Some(o) = self {
            o.on_tick(tick);
        }
    }
    fn on_step(&mut self, step: &StepRecord) {
        if let Some(o) = self {
            o.on_step(step);
        }
    }
    fn on_finish(&mut self) {
        if let Some(o) = self {
            o.on_finish();
        }
    }
}

impl<T: RunObserver + ?Sized> RunObserver for &mut T {
    fn on_tick(&mut self, tick: &TickInfo<'_>) {
        (**self).on_tick(tick);
    }
    fn on_step(&mut self, step: &StepRecord) {
        (**self).on_step(step);
    }
    fn on_finish(&mut self) {
        (**self).on_finish();
    }
}
