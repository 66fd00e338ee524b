//! The ways a real DSACON32m pad differs from its load image: a pure, seeded model.
//!
//! [`ImperfectionOptions`] is the scenario table `[world.tactile.imperfections]`; every key
//! defaults to 0, which is "none". [`ImperfectSensor`] applies them in the order a real pad
//! produces them, to the noiseless load image in counts of the *controller's* calibration:
//!
//! 1. **Elastomer** (`hysteresis_fraction` a, `creep_time_constant_s` tau): each cell keeps a
//!    creep state s that follows its load L with a first-order lag, sampled exactly at the
//!    frames (zero-order hold over one frame period T): `s <- L + (s - L) exp(-T / tau)`.
//!    The cell reads `L + a s`, so a step load held from frame 0 reads
//!    `L (1 + a (1 - exp(-(n + 1) T / tau)))` at frame n and, once released, lags down as
//!    `a s exp(-n T / tau)`.
//! 2. **Crosstalk** (`crosstalk_fraction` c): each active cell also reads c times the
//!    elastomer output of each of its 4 neighbours (same matrix, active cells only); a cell's
//!    own reading is not reduced.
//! 3. **Gain** (`cell_gain_sigma`, `pad_gain_sigma`): each cell's reading is multiplied by a
//!    lognormal gain `exp(sigma_cell z_cell) exp(sigma_pad z_pad)`, z standard normal, drawn
//!    once per run (median 1).
//! 4. **Calibration** (`calibration_error_fraction` e, signed): the pad's true newtons per
//!    count are the controller's times (1 + e), so every reading is divided by (1 + e).
//!
//! The caller then adds its noise, rounds, clamps to 12 bits and applies its threshold; then
//! come the faults and the delivery:
//!
//! 5. **Dead and stuck cells** (`dead_cell_fraction`, `stuck_cell_fraction`): each active
//!    cell is dead (reads 0) with the first probability, else stuck at a uniform reading in
//!    1..=4095 with the second; drawn once per run.
//! 6. **Latency** (`latency_ms`): a frame made at t reaches the reader at the first delivery
//!    tick at or after t + latency; until then the reader sees the previous delivered frame.
//! 7. **Drops** (`drop_probability`): each frame is lost with this probability and the
//!    reader keeps the previous delivered one.
//!
//! For explaining failures, each frame also keeps, per matrix, how much each imperfection
//! changed it (summed absolute change, counts: the elastomer's, the crosstalk's, the gain's
//! and the calibration's share of the analog reading, a faulty cell's reading against what it
//! would read, and the reader's stale frame against the new one for latency and drops);
//! [`ImperfectSensor::strongest`] names the largest.
//!
//! Each imperfection draws from its own ChaCha8 stream of the run's seed, so changing one
//! does not move another's draws, and with all of them 0 nothing is drawn and no reading
//! changes (the shipped scenarios' results do not move).

use super::frame::TactileFrame;
use super::layout::{CELLS_PER_FRAME, CELLS_X, MATRIX_COUNT, MAX_VALUE, MatrixLayout};
use super::matrix::Matrix;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;
use serde::{Deserialize, Serialize};
use std::collections::VecDeque;
use thiserror::Error;

/// The imperfections of the simulated pads (`[world.tactile.imperfections]`). 0 = none.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ImperfectionOptions {
    /// Lognormal sigma of each cell's gain (median 1), dimensionless.
    pub cell_gain_sigma: f64,
    /// Lognormal sigma of each pad's (matrix's) gain (median 1), dimensionless.
    pub pad_gain_sigma: f64,
    /// Probability that an active cell is dead (always reads 0).
    pub dead_cell_fraction: f64,
    /// Probability that a live active cell is stuck at a uniform reading in 1..=4095.
    pub stuck_cell_fraction: f64,
    /// Share of a cell's load read by each of its 4 neighbours.
    pub crosstalk_fraction: f64,
    /// A held load reads up to this share higher (elastomer creep), dimensionless.
    pub hysteresis_fraction: f64,
    /// First-order time constant of the creep, loading and unloading alike, s.
    pub creep_time_constant_s: f64,
    /// The pad's true newtons per count are the controller's times (1 + this), signed.
    pub calibration_error_fraction: f64,
    /// A frame reaches the reader this late, ms.
    pub latency_ms: f64,
    /// Probability that a frame is lost (the reader keeps the previous one).
    pub drop_probability: f64,
}

/// The imperfections one can name, e.g. as the strongest at a moment of a run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Imperfection {
    /// Cell-to-cell and pad-to-pad gain.
    Gain,
    /// Dead cells.
    DeadCells,
    /// Stuck (hot) cells.
    StuckCells,
    /// Crosstalk between neighbours.
    Crosstalk,
    /// Elastomer hysteresis and creep.
    Hysteresis,
    /// Calibration error.
    Calibration,
    /// Late frames.
    Latency,
    /// Dropped frames.
    Drops,
}

impl Imperfection {
    /// Every imperfection, in the order of [`Imperfection`].
    pub const ALL: [Imperfection; 8] = KINDS;

    /// snake_case name (as in `runs.csv`).
    pub fn name(self) -> &'static str {
        match self {
            Imperfection::Gain => "gain",
            Imperfection::DeadCells => "dead_cells",
            Imperfection::StuckCells => "stuck_cells",
            Imperfection::Crosstalk => "crosstalk",
            Imperfection::Hysteresis => "hysteresis",
            Imperfection::Calibration => "calibration",
            Imperfection::Latency => "latency",
            Imperfection::Drops => "drops",
        }
    }

    /// The imperfection of a [`Imperfection::name`].
    pub fn parse(s: &str) -> Option<Imperfection> {
        KINDS.into_iter().find(|k| k.name() == s)
    }
}

/// An imperfection value the model refuses.
#[derive(Debug, Clone, PartialEq, Error)]
#[error("{key} {requirement}, got {value}")]
pub struct ImperfectionError {
    /// The key in `[world.tactile.imperfections]`.
    pub key: &'static str,
    /// What it must satisfy.
    pub requirement: &'static str,
    /// The value found.
    pub value: f64,
}

impl ImperfectionOptions {
    /// True when no imperfection is set (a creep time constant without a hysteresis
    /// fraction has no effect).
    pub fn is_none(&self) -> bool {
        ImperfectionOptions {
            creep_time_constant_s: 0.0,
            ..*self
        } == ImperfectionOptions::default()
    }

    /// Check every key; the error names the first offending one.
    pub fn validate(&self) -> Result<(), ImperfectionError> {
        let checks: [(&'static str, f64, f64, f64, &'static str); 10] = [
            (
                "cell_gain_sigma",
                self.cell_gain_sigma,
                0.0,
                3.0,
                "must be a number in [0, 3]",
            ),
            (
                "pad_gain_sigma",
                self.pad_gain_sigma,
                0.0,
                3.0,
                "must be a number in [0, 3]",
            ),
            (
                "dead_cell_fraction",
                self.dead_cell_fraction,
                0.0,
                1.0,
                "must be a number in [0, 1]",
            ),
            (
                "stuck_cell_fraction",
                self.stuck_cell_fraction,
                0.0,
                1.0,
                "must be a number in [0, 1]",
            ),
            (
                "crosstalk_fraction",
                self.crosstalk_fraction,
                0.0,
                0.25,
                "must be a number in [0, 0.25]",
            ),
            (
                "hysteresis_fraction",
                self.hysteresis_fraction,
                0.0,
                10.0,
                "must be a number in [0, 10]",
            ),
            (
                "creep_time_constant_s",
                self.creep_time_constant_s,
                0.0,
                3600.0,
                "must be a number in [0, 3600] s",
            ),
            (
                "calibration_error_fraction",
                self.calibration_error_fraction,
                -0.9,
                10.0,
                "must be a number in [-0.9, 10]",
            ),
            (
                "latency_ms",
                self.latency_ms,
                0.0,
                10_000.0,
                "must be a number in [0, 10000] ms",
            ),
            (
                "drop_probability",
                self.drop_probability,
                0.0,
                1.0,
                "must be a number in [0, 1]",
            ),
        ];
        for (key, value, lo, hi, requirement) in checks {
            if !(value.is_finite() && value >= lo && value <= hi) {
                return Err(ImperfectionError {
                    key,
                    requirement,
                    value,
                });
            }
        }
        if self.hysteresis_fraction > 0.0 && self.creep_time_constant_s <= 0.0 {
            return Err(ImperfectionError {
                key: "creep_time_constant_s",
                requirement: "must be positive when hysteresis_fraction is set",
                value: self.creep_time_constant_s,
            });
        }
        Ok(())
    }
}

/// Stream ids of the per-imperfection random draws (one ChaCha8 stream each).
const STREAM_CELL_GAIN: u64 = 1;
const STREAM_PAD_GAIN: u64 = 2;
const STREAM_FAULTS: u64 = 3;
const STREAM_DROPS: u64 = 4;

fn stream(seed: u64, id: u64) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(id);
    rng
}

/// The pads' imperfections of one run: drawn maps, elastomer state and the delivery line.
#[derive(Debug, Clone)]
pub struct ImperfectSensor {
    options: ImperfectionOptions,
    frame_period_s: f64,
    /// Per-cell gain including the pad gain and the calibration error.
    gain: Vec<f64>,
    /// Per-cell fixed reading of a dead (0) or stuck cell.
    fault: Vec<Option<u16>>,
    creep: Vec<f64>,
    elastomer: Vec<f64>,
    drops: ChaCha8Rng,
    in_flight: VecDeque<(f64, TactileFrame)>,
    delivered: TactileFrame,
    strength: [[f64; 8]; MATRIX_COUNT],
    matrix_of: Vec<u8>,
}

impl ImperfectSensor {
    /// The imperfections of a run with `seed`, for frames made every `frame_period_s`.
    /// `options` must have passed [`ImperfectionOptions::validate`].
    pub fn new(options: ImperfectionOptions, seed: u64, frame_period_s: f64) -> Self {
        let mut gain = vec![1.0; CELLS_PER_FRAME];
        let mut fault = vec![None; CELLS_PER_FRAME];
        let o = &options;
        if o.cell_gain_sigma > 0.0 {
            let mut rng = stream(seed, STREAM_CELL_GAIN);
            for g in &mut gain {
                let z: f64 = rng.sample(StandardNormal);
                *g *= (o.cell_gain_sigma * z).exp();
            }
        }
        if o.pad_gain_sigma > 0.0 {
            let mut rng = stream(seed, STREAM_PAD_GAIN);
            for m in MatrixLayout::all() {
                let z: f64 = rng.sample(StandardNormal);
                let g = (o.pad_gain_sigma * z).exp();
                gain[m.offset..m.offset + m.cells()]
                    .iter_mut()
                    .for_each(|v| *v *= g);
            }
        }
        if o.calibration_error_fraction != 0.0 {
            let k = 1.0 / (1.0 + o.calibration_error_fraction);
            gain.iter_mut().for_each(|v| *v *= k);
        }
        if o.dead_cell_fraction > 0.0 || o.stuck_cell_fraction > 0.0 {
            let mut rng = stream(seed, STREAM_FAULTS);
            for m in MatrixLayout::all() {
                for row in 0..m.cells_y {
                    for col in 0..CELLS_X {
                        // Three draws per cell whatever the fractions, so the maps of two
                        // fractions share their draws.
                        let dead: f64 = rng.random();
                        let stuck: f64 = rng.random();
                        let reading: u16 = rng.random_range(1..=MAX_VALUE);
                        if !m.is_active(row, col) {
                            continue;
                        }
                        let i = m.offset + row * CELLS_X + col;
                        if dead < o.dead_cell_fraction {
                            fault[i] = Some(0);
                        } else if stuck < o.stuck_cell_fraction {
                            fault[i] = Some(reading);
                        }
                    }
                }
            }
        }
        ImperfectSensor {
            options,
            frame_period_s,
            gain,
            fault,
            creep: vec![0.0; CELLS_PER_FRAME],
            elastomer: vec![0.0; CELLS_PER_FRAME],
            drops: stream(seed, STREAM_DROPS),
            in_flight: VecDeque::new(),
            delivered: TactileFrame::default(),
            strength: [[0.0; 8]; MATRIX_COUNT],
            matrix_of: (0..CELLS_PER_FRAME)
                .map(|i| {
                    MatrixLayout::all()
                        .iter()
                        .position(|m| i >= m.offset && i < m.offset + m.cells())
                        .map_or(0, |k| k as u8)
                })
                .collect(),
        }
    }

    /// The options this sensor was built with.
    pub fn options(&self) -> &ImperfectionOptions {
        &self.options
    }

    /// The per-cell gain (cell x pad / (1 + calibration error)), frame order.
    pub fn gains(&self) -> &[f64] {
        &self.gain
    }

    /// The fixed reading of a dead (`Some(0)`) or stuck cell, frame index.
    pub fn fault(&self, cell: usize) -> Option<u16> {
        self.fault.get(cell).copied().flatten()
    }

    /// Steps 1-4: turn one frame's load image (counts, frame order, one call per frame)
    /// into what the cells transduce, in place.
    pub fn transduce(&mut self, counts: &mut [f64]) {
        let o = self.options;
        self.strength = [[0.0; 8]; MATRIX_COUNT];
        let n = counts.len().min(CELLS_PER_FRAME);
        if o.hysteresis_fraction > 0.0 {
            let decay = (-self.frame_period_s / o.creep_time_constant_s).exp();
            for (i, c) in counts.iter_mut().enumerate().take(n) {
                let load = *c;
                let s = load + (self.creep[i] - load) * decay;
                self.creep[i] = s;
                *c = load + o.hysteresis_fraction * s;
                self.add_strength(i, Imperfection::Hysteresis, o.hysteresis_fraction * s);
            }
        }
        if o.crosstalk_fraction > 0.0 {
            self.elastomer[..n].copy_from_slice(&counts[..n]);
            for m in MatrixLayout::all() {
                for row in 0..m.cells_y {
                    for col in 0..CELLS_X {
                        if !m.is_active(row, col) {
                            continue;
                        }
                        let mut extra = 0.0;
                        let mut add = |r: usize, c: usize| {
                            if m.is_active(r, c) {
                                extra += self.elastomer[m.offset + r * CELLS_X + c];
                            }
                        };
                        if row > 0 {
                            add(row - 1, col);
                        }
                        if row + 1 < m.cells_y {
                            add(row + 1, col);
                        }
                        if col > 0 {
                            add(row, col - 1);
                        }
                        if col + 1 < CELLS_X {
                            add(row, col + 1);
                        }
                        let i = m.offset + row * CELLS_X + col;
                        if i < n {
                            let x = o.crosstalk_fraction * extra;
                            counts[i] += x;
                            self.add_strength(i, Imperfection::Crosstalk, x);
                        }
                    }
                }
            }
        }
        let gain_set = o.cell_gain_sigma > 0.0 || o.pad_gain_sigma > 0.0;
        if gain_set || o.calibration_error_fraction != 0.0 {
            let cal = 1.0 / (1.0 + o.calibration_error_fraction);
            for (i, c) in counts.iter_mut().enumerate().take(n) {
                let before = *c;
                *c *= self.gain[i];
                if gain_set {
                    self.add_strength(i, Imperfection::Gain, before * (self.gain[i] / cal - 1.0));
                }
                self.add_strength(i, Imperfection::Calibration, before * (cal - 1.0));
            }
        }
    }

    /// Step 5 on a quantised frame: dead and stuck cells read their fixed value.
    pub fn apply_faults(&mut self, frame: &mut TactileFrame) {
        if self.options.dead_cell_fraction <= 0.0 && self.options.stuck_cell_fraction <= 0.0 {
            return;
        }
        for i in 0..CELLS_PER_FRAME {
            if let Some(v) = self.fault[i] {
                let was = f64::from(frame.cells[i]);
                frame.cells[i] = v;
                let kind = if v == 0 {
                    Imperfection::DeadCells
                } else {
                    Imperfection::StuckCells
                };
                self.add_strength(i, kind, f64::from(v) - was);
            }
        }
    }

    /// Steps 6-7: a frame made at `made_s` enters the delivery line (unless it is dropped).
    /// How far the reader's frame is from this one is counted against the drop (if it is
    /// dropped) or the latency.
    pub fn send(&mut self, made_s: f64, frame: &TactileFrame) {
        let dropped = self.options.drop_probability > 0.0 && {
            let u: f64 = self.drops.random();
            u < self.options.drop_probability
        };
        let kind = if dropped {
            Some(Imperfection::Drops)
        } else {
            (self.options.latency_ms > 0.0).then_some(Imperfection::Latency)
        };
        if let Some(kind) = kind {
            for i in 0..CELLS_PER_FRAME {
                let d = f64::from(frame.cells[i]) - f64::from(self.delivered.cells[i]);
                self.add_strength(i, kind, d);
            }
        }
        if !dropped {
            self.in_flight.push_back((made_s, frame.clone()));
        }
    }

    /// Deliver every frame that has arrived by `now_s`; returns the frame a reader sees.
    pub fn deliver(&mut self, now_s: f64) -> &TactileFrame {
        let late_s = self.options.latency_ms * 1e-3;
        while let Some((made_s, _)) = self.in_flight.front() {
            if now_s + 1e-9 < made_s + late_s {
                break;
            }
            if let Some((_, f)) = self.in_flight.pop_front() {
                self.delivered = f;
            }
        }
        &self.delivered
    }

    /// The frame a reader sees now.
    pub fn delivered(&self) -> &TactileFrame {
        &self.delivered
    }

    /// The imperfection that changed matrix `matrix` the most in the last frame (summed
    /// absolute change, counts), with that change; `None` if none changed it.
    pub fn strongest(&self, matrix: Matrix) -> Option<(Imperfection, f64)> {
        let s = &self.strength[matrix.index()];
        let (k, v) = s
            .iter()
            .enumerate()
            .max_by(|a, b| a.1.total_cmp(b.1).then(b.0.cmp(&a.0)))?;
        (*v > 0.0).then(|| (KINDS[k], *v))
    }

    fn add_strength(&mut self, cell: usize, kind: Imperfection, delta: f64) {
        if let Some(&m) = self.matrix_of.get(cell) {
            self.strength[usize::from(m)][kind as usize] += delta.abs();
        }
    }
}

const KINDS: [Imperfection; 8] = [
    Imperfection::Gain,
    Imperfection::DeadCells,
    Imperfection::StuckCells,
    Imperfection::Crosstalk,
    Imperfection::Hysteresis,
    Imperfection::Calibration,
    Imperfection::Latency,
    Imperfection::Drops,
];
