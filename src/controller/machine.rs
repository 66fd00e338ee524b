//! The phases of Algorithm 1: open, grasp (close until F >= Fd), manipulate step by step
//! (independent/follower alternation), roll back on worsened quality, done.

use super::gradient::OnlineGradient;
use super::params::{ControllerParams, ParamError};
use super::plan::{StepInput, StepPlan, alternating_independent, plan_step, plan_step_along};
use super::quality::GradientSource;
use super::types::{Command, Event, Observation, QualityRecord, StepRecord, StopReason, deg4};
use crate::grasp::{BaseMeasure, GraspState, QualityMeasure, comfort_index, contact_distance_mm};
use crate::hand::{Axis, Finger, JointVector, PlanarJoints};
use crate::kinematics::fk;

/// Where the controller is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Phase {
    /// Moving to the wide-open pose.
    Opening,
    /// Closing until F >= Fd.
    Grasping,
    /// Waiting for the last commanded move to finish before sensing step k.
    Settling {
        /// Ticks since the command.
        ticks: u32,
    },
    /// Moving back to the previous step's contacts after Qc worsened.
    RollingBack {
        /// Ticks since the command.
        ticks: u32,
        /// The reason to report once the move has finished.
        reason: StopReason,
    },
    /// The role-swap guard: moving back to the previous step's contacts, to plan that step
    /// again with the other finger independent.
    Retrying {
        /// Ticks since the command.
        ticks: u32,
        /// The worsening that caused it (reported if the new plan cannot be made).
        reason: StopReason,
    },
    /// Stopped; the last targets are held.
    Done(StopReason),
}

/// The last accepted step, kept for Eq. 18 and the roll-back.
#[derive(Debug, Clone, Copy)]
struct Accepted {
    record: StepRecord,
    commanded: PlanarJoints,
    /// What the step after it was planned from.
    input: StepInput,
    /// The sensed grasp the quality measures were evaluated on.
    state: GraspState,
}

/// How the next step's independent finger moves.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Direction {
    /// The direction (proximal, distal); `None`: the paper's per-joint step toward 0.
    along: Option<[f64; 2]>,
    estimate: Option<[f64; 2]>,
    truth: Option<[f64; 2]>,
    exploratory: bool,
}

/// The shortest online step, as a fraction of `joint_step_deg`.
const MIN_STEP_SCALE: f64 = 1.0 / 16.0;

/// The online estimator and the state of its dither and trust region.
#[derive(Debug, Clone, Copy)]
struct Online {
    estimator: OnlineGradient,
    /// Dithered plans so far per finger (the side of the turn alternates per finger).
    turns: [u32; 2],
    /// Online plans so far (the sign of the squeeze alternates with each, retries included).
    plans: u32,
    /// The step's length as a fraction of `joint_step_deg`: halved by each undone step,
    /// doubled (up to 1) by each accepted one.
    step_scale: f64,
}

/// Algorithm 1 as a pure state machine. Feed it one [`Observation`] per control tick.
#[derive(Debug, Clone)]
pub struct Controller {
    params: ControllerParams,
    phase: Phase,
    commanded: PlanarJoints,
    /// d_k planned for the step being settled (None before step 0).
    planned_distance_mm: Option<f64>,
    /// Re-sensings spent on the worse reading of the step being settled.
    resenses: u32,
    /// Re-sensings spent on the current step's lost contact.
    contact_resenses: u32,
    /// 1 once the role-swap guard has swapped the alternation an odd number of times.
    role_shift: u32,
    /// The step being settled is the role-swap guard's second attempt.
    retrying: bool,
    last: Option<Accepted>,
    k: u32,
    prev_joints: Option<JointVector>,
    stop_requested: bool,
    /// The online gradient estimate (`gradient = "online"` only).
    online: Option<Online>,
    /// The step being settled was planned as exploratory.
    exploring: bool,
    /// Exploratory steps undone in a row.
    explore_retries: u32,
    /// The readings of the step being sensed.
    readings: Readings,
    /// The standard deviation of the driving measure's readings at step 0.
    noise_sigma: f64,
}

/// The readings of the step being sensed (the filter of a noisy measure): the sums of the
/// driving measure's and every single measure's values, and Welford's running mean and sum
/// of squared deviations of the driving measure, for its standard deviation at step 0.
#[derive(Debug, Clone, Copy, Default)]
struct Readings {
    n: u32,
    value_sum: f64,
    measures_sum: [f64; 4],
    mean: f64,
    m2: f64,
}

impl Readings {
    fn add(&mut self, value: f64, measures: [f64; 4]) {
        self.n += 1;
        self.value_sum += value;
        for (s, m) in self.measures_sum.iter_mut().zip(measures) {
            *s += m;
        }
        let d = value - self.mean;
        self.mean += d / f64::from(self.n);
        self.m2 += d * (value - self.mean);
    }
}

fn max_abs_diff_deg(a: &PlanarJoints, b: &PlanarJoints) -> f64 {
    a.0.iter()
        .zip(b.0.iter())
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
        .to_degrees()
}

impl Controller {
    /// A controller that starts by opening the fingers.
    pub fn new(params: ControllerParams) -> Result<Self, ParamError> {
        params.validate()?;
        let commanded = PlanarJoints::from_deg(params.open_deg);
        let online = (params.quality.gradient == GradientSource::Online).then(|| Online {
            estimator: OnlineGradient::new(params.quality.online.forgetting),
            turns: [0; 2],
            plans: 0,
            step_scale: 1.0,
        });
        Ok(Controller {
            params,
            phase: Phase::Opening,
            commanded,
            planned_distance_mm: None,
            resenses: 0,
            contact_resenses: 0,
            role_shift: 0,
            retrying: false,
            last: None,
            k: 0,
            prev_joints: None,
            stop_requested: false,
            online,
            exploring: false,
            explore_retries: 0,
            readings: Readings::default(),
            noise_sigma: 0.0,
        })
    }

    /// The parameters in force.
    pub fn params(&self) -> &ControllerParams {
        &self.params
    }

    /// Replace the parameters (a scripted change); they apply from the next tick.
    pub fn set_params(&mut self, params: ControllerParams) -> Result<(), ParamError> {
        params.validate()?;
        self.params = params;
        Ok(())
    }

    /// The current phase.
    pub fn phase(&self) -> Phase {
        self.phase
    }

    /// The stop reason, once done.
    pub fn stop_reason(&self) -> Option<StopReason> {
        match self.phase {
            Phase::Done(r) => Some(r),
            _ => None,
        }
    }

    /// Accepted manipulation steps so far (step 0 excluded).
    pub fn steps(&self) -> u32 {
        self.last.map_or(0, |a| a.record.k)
    }

    /// The standard deviation of the driving measure over its readings at step 0 with the
    /// hand at rest (`readings` of them, for a measure of the contacts); 0 before step 0 is
    /// accepted and with a single reading per step.
    pub fn measured_noise(&self) -> f64 {
        self.noise_sigma
    }

    /// The paper's stop signal: takes effect before the next step is sensed (at once before
    /// the grasp is complete); the fingers hold their last targets.
    pub fn request_stop(&mut self) {
        self.stop_requested = true;
    }

    /// All 7 axis targets for the planar targets `q`.
    pub fn full_targets(&self, q: &PlanarJoints) -> JointVector {
        let mut t = JointVector::ZERO.with_planar(*q);
        t.set(Axis::Base, self.params.base_deg.to_radians());
        t.set(
            Axis::ThumbProximal,
            self.params.thumb_park_deg[0].to_radians(),
        );
        t.set(
            Axis::ThumbDistal,
            self.params.thumb_park_deg[1].to_radians(),
        );
        t
    }

    fn command(&self, events: Vec<Event>) -> Command {
        Command {
            targets: self.full_targets(&self.commanded),
            events,
        }
    }

    fn finish(&mut self, reason: StopReason, mut events: Vec<Event>) -> Command {
        self.phase = Phase::Done(reason);
        events.push(Event::Stopped(reason));
        self.command(events)
    }

    fn is_settled(&self, ticks: u32, obs: &Observation) -> bool {
        let s = &self.params.settle;
        let still = self.prev_joints.is_some_and(|p| {
            max_abs_diff_deg(&p.planar(), &obs.joints.planar()) <= s.tolerance_deg
        });
        ticks >= s.max_ticks || (ticks >= s.min_ticks && still)
    }

    /// One control tick.
    pub fn update(&mut self, obs: &Observation) -> Command {
        let cmd = self.tick(obs);
        self.prev_joints = Some(obs.joints);
        cmd
    }

    fn tick(&mut self, obs: &Observation) -> Command {
        match self.phase {
            Phase::Done(_) => self.command(Vec::new()),
            Phase::Opening | Phase::Grasping if self.stop_requested => {
                self.finish(StopReason::StopRequested, Vec::new())
            }
            Phase::Opening => {
                let open = PlanarJoints::from_deg(self.params.open_deg);
                self.commanded = open;
                if max_abs_diff_deg(&open, &obs.joints.planar()) <= self.params.open_tolerance_deg {
                    self.phase = Phase::Grasping;
                    return self.command(vec![Event::Opened]);
                }
                self.command(Vec::new())
            }
            Phase::Grasping => self.grasp_tick(obs),
            Phase::Settling { ticks } => {
                let ticks = ticks + 1;
                if self.is_settled(ticks, obs) {
                    self.sense(obs)
                } else {
                    self.phase = Phase::Settling { ticks };
                    self.command(Vec::new())
                }
            }
            Phase::RollingBack { ticks, reason } => {
                let ticks = ticks + 1;
                if self.is_settled(ticks, obs) {
                    self.finish(reason, Vec::new())
                } else {
                    self.phase = Phase::RollingBack { ticks, reason };
                    self.command(Vec::new())
                }
            }
            Phase::Retrying { ticks, reason } => {
                let ticks = ticks + 1;
                if !self.is_settled(ticks, obs) {
                    self.phase = Phase::Retrying { ticks, reason };
                    return self.command(Vec::new());
                }
                let Some(last) = self.last else {
                    return self.finish(reason, Vec::new());
                };
                let mut input = last.input;
                input.independent = alternating_independent(input.k, self.role_shift);
                let dir = self.direction(&last.state, input.independent);
                match self.plan(&input, &dir) {
                    Ok(plan) => self.start_step(input.k, &plan, Vec::new()),
                    // The paper's rule would have stopped on the worsening: report that.
                    Err(_) => self.finish(reason, Vec::new()),
                }
            }
        }
    }

    fn grasp_tick(&mut self, obs: &Observation) -> Command {
        let p = &self.params;
        let forces = obs.pads.map(|c| if c.in_contact { c.force_n } else { 0.0 });
        let grasp_force = 0.5 * (forces[0] + forces[1]);
        let touching = forces.iter().all(|&f| f >= p.contact_min_force_n.max(1e-9));
        if touching && grasp_force >= p.desired_force_n {
            self.phase = Phase::Settling { ticks: 0 };
            return self.command(vec![Event::Grasped {
                grasp_force_n: grasp_force,
            }]);
        }
        // Each finger approaches until its pad touches; once both touch, both squeeze
        // together until F reaches Fd. No finger pushes the object alone.
        let touch = p.contact_min_force_n.max(1e-9);
        let limit = p.close_limit_deg.to_radians();
        let mut q = self.commanded;
        for f in Finger::BOTH {
            let advance = if touching {
                grasp_force < p.desired_force_n
            } else {
                forces[f.index()] < touch
            };
            if !advance {
                continue;
            }
            let base = 2 * f.index();
            let (prox, dist) = q.finger(f);
            let np = (prox + p.close_step_deg[base].to_radians()).min(limit);
            let nd = (dist + p.close_step_deg[base + 1].to_radians()).min(limit);
            if np == prox && nd == dist {
                return self.finish(StopReason::GraspFailed, Vec::new());
            }
            q.set_finger(f, np, nd);
        }
        self.commanded = q;
        self.command(Vec::new())
    }

    /// Sense step k, accept or roll back, then plan the move to k+1.
    fn sense(&mut self, obs: &Observation) -> Command {
        let p = self.params.clone();
        if self.stop_requested {
            // The paper's loop checks its stop signal before sensing the next step.
            return self.finish(StopReason::StopRequested, Vec::new());
        }
        for f in Finger::BOTH {
            let pad = obs.pads[f.index()];
            if !pad.in_contact || pad.force_n < p.contact_min_force_n {
                if self.contact_resenses < p.contact_loss_resenses {
                    // The named guard: settle once more and read the pads again.
                    self.contact_resenses += 1;
                    self.phase = Phase::Settling { ticks: 0 };
                    return self.command(Vec::new());
                }
                return self.finish(StopReason::ContactLost { finger: f }, Vec::new());
            }
        }
        self.contact_resenses = 0;
        let q = obs.joints.planar();
        let cgx = obs.pads.map(|c| c.cgx_mm);
        let mut contacts = [None, None];
        let mut commanded_points = [None, None];
        for f in Finger::BOTH {
            let (a, b) = q.finger(f);
            let (ca, cb) = self.commanded.finger(f);
            match (fk(f, a, b, cgx[f.index()]), fk(f, ca, cb, cgx[f.index()])) {
                (Ok(s), Ok(c)) => {
                    contacts[f.index()] = Some(s);
                    commanded_points[f.index()] = Some(c);
                }
                _ => return self.finish(StopReason::ContactLost { finger: f }, Vec::new()),
            }
        }
        let [Some(c1), Some(c2)] = contacts else {
            unreachable!("both set above")
        };
        let [Some(k1), Some(k2)] = commanded_points else {
            unreachable!("both set above")
        };
        let qc = comfort_index(&q);
        let distance_mm = contact_distance_mm(c1.point, c2.point);
        let forces = obs.pads.map(|c| c.force_n);
        let state = GraspState {
            joints: q,
            points_mm: [c1.point, c2.point],
            normals: [c1.normal, c2.normal],
            cgx_mm: cgx,
            grasp_force_n: 0.5 * (forces[0] + forces[1]),
            mu: p.mu,
        };
        let measure = *p.quality.measure();
        let mut value = if p.quality.is_paper_default() {
            qc
        } else {
            measure.value(&state)
        };
        let mut measures = BaseMeasure::ALL.map(|m| m.value(&state));
        let wanted = p.quality.readings_per_step();
        if wanted > 1 {
            // The filter of a noisy measure: the step's value is the mean of `wanted`
            // readings, each after the hand has settled again.
            self.readings.add(value, measures);
            if self.readings.n < wanted {
                self.phase = Phase::Settling { ticks: 0 };
                return self.command(Vec::new());
            }
            let r = std::mem::take(&mut self.readings);
            let n = f64::from(r.n);
            value = r.value_sum / n;
            measures = r.measures_sum.map(|s| s / n);
            if self.last.is_none() {
                self.noise_sigma = (r.m2 / (n - 1.0)).sqrt();
            }
        }
        let mut record = StepRecord {
            k: self.k,
            qc,
            joints_deg: deg4(&q),
            targets_deg: deg4(&self.commanded),
            grasp_force_n: 0.5 * (forces[0] + forces[1]),
            pad_force_n: forces,
            cgx_mm: cgx,
            contacts_mm: [[c1.point.x, c1.point.y], [c2.point.x, c2.point.y]],
            normals: [[c1.normal.x, c1.normal.y], [c2.normal.x, c2.normal.y]],
            distance_mm,
            commanded_distance_mm: contact_distance_mm(k1.point, k2.point),
            planned_distance_mm: self.planned_distance_mm.unwrap_or(distance_mm),
            quality: QualityRecord {
                value,
                measures,
                ..QualityRecord::default()
            },
        };
        if let Some(prev) = self.last
            && value > prev.record.quality.value + p.qc_tolerance
        {
            if self.resenses < p.worsening_resenses {
                // The named guard: settle once more and read again before believing it.
                self.resenses += 1;
                self.phase = Phase::Settling { ticks: 0 };
                return self.command(Vec::new());
            }
            self.learn(&prev, &q, value);
            let reason = StopReason::QualityWorsened {
                previous_qc: prev.record.quality.value,
                qc: value,
                measure: measure.name(),
            };
            self.commanded = prev.commanded;
            self.planned_distance_mm = Some(prev.record.planned_distance_mm);
            let warming = self
                .online
                .is_some_and(|o| o.estimator.samples() < p.quality.online.warmup_steps);
            if self.exploring
                && (warming || self.explore_retries < p.quality.online.max_explore_retries)
            {
                // An exploratory step is a measurement: undo it and plan the step again
                // with what it taught the estimator, half as long (the trust region).
                self.explore_retries += 1;
                if let Some(o) = self.online.as_mut() {
                    o.step_scale = (0.5 * o.step_scale).max(MIN_STEP_SCALE);
                }
                self.phase = Phase::Retrying { ticks: 0, reason };
                let event = Event::ExplorationUndone {
                    k: prev.record.k,
                    rejected: value,
                };
                return self.command(vec![event]);
            }
            if p.swap_roles_on_worsening && !self.retrying {
                // The named guard: try the same step with the roles swapped first.
                self.retrying = true;
                self.role_shift ^= 1;
                self.phase = Phase::Retrying { ticks: 0, reason };
                let event = Event::RolesSwapped {
                    k: prev.record.k,
                    rejected_qc: qc,
                    independent: alternating_independent(prev.record.k, self.role_shift),
                };
                return self.command(vec![event]);
            }
            self.phase = Phase::RollingBack { ticks: 0, reason };
            return self.command(Vec::new());
        }
        if let Some(prev) = self.last {
            self.learn(&prev, &q, value);
        }
        self.retrying = false;
        self.explore_retries = 0;
        if let Some(o) = self.online.as_mut() {
            o.step_scale = (2.0 * o.step_scale).min(1.0);
        }
        let input = StepInput {
            k: self.k,
            independent: alternating_independent(self.k, self.role_shift),
            joints: q,
            cgx_mm: cgx,
            grasp_force_n: record.grasp_force_n,
            distance_mm,
        };
        let dir = self.direction(&state, input.independent);
        record.quality.gradient_estimate = dir.estimate;
        record.quality.gradient_true = dir.truth;
        record.quality.exploratory = dir.exploratory;
        self.last = Some(Accepted {
            record,
            commanded: self.commanded,
            input,
            state,
        });
        let events = vec![Event::StepAccepted(record)];
        if self.k >= p.max_steps {
            return self.finish(StopReason::StepLimit { steps: self.k }, events);
        }
        match self.plan(&input, &dir) {
            Ok(plan) => self.start_step(input.k, &plan, events),
            Err(reason) => self.finish(reason, events),
        }
    }

    /// Feed the online estimator the step from accepted `prev` to the sensed `q`, `value`.
    fn learn(&mut self, prev: &Accepted, q: &PlanarJoints, value: f64) {
        if let Some(o) = self.online.as_mut() {
            o.estimator.update(
                prev.input.joints.to_deg(),
                q.to_deg(),
                value - prev.record.quality.value,
            );
        }
    }

    /// The independent finger's move for the step planned at `state`.
    fn direction(&mut self, state: &GraspState, independent: Finger) -> Direction {
        let q = &self.params.quality;
        let truth = q.measure().gradient(state, independent);
        if q.is_paper_default() {
            return Direction {
                along: None,
                estimate: None,
                truth,
                exploratory: false,
            };
        }
        let Some(online) = self.online.as_mut() else {
            return Direction {
                along: Some(truth.map_or([0.0; 2], |g| [-g[0], -g[1]])),
                estimate: None,
                truth,
                exploratory: false,
            };
        };
        let o = q.online;
        let g = online
            .estimator
            .finger_gradient_per_rad(independent, state.joints.to_deg());
        let norm = g[0].hypot(g[1]);
        let mut d = if norm > 0.0 {
            [-g[0] / norm, -g[1] / norm]
        } else {
            // Nothing known yet about this finger: probe along its proximal joint.
            [1.0, 0.0]
        };
        // The dither: turn the descent direction, to alternate sides for each finger, so
        // that each finger's samples span both of its joints.
        let n = &mut online.turns[independent.index()];
        let side = if n.is_multiple_of(2) { 1.0 } else { -1.0 };
        *n += 1;
        let (s, c) = (side * o.explore_angle_deg.to_radians()).sin_cos();
        d = [c * d[0] - s * d[1], s * d[0] + c * d[1]];
        Direction {
            along: Some(d),
            estimate: Some(g),
            truth,
            exploratory: true,
        }
    }

    /// Plan from `input` with the independent finger moving as `dir` says.
    fn plan(&mut self, input: &StepInput, dir: &Direction) -> Result<StepPlan, StopReason> {
        self.exploring = dir.exploratory;
        match dir.along {
            None => plan_step(&self.params, input),
            Some(d) => {
                let (step_deg, squeeze_mm) = match self.online.as_mut() {
                    Some(o) => {
                        // The squeeze dither: in (a shorter distance) and out on alternate
                        // plans, retries included; in first, which holds the object harder.
                        let sign = if o.plans.is_multiple_of(2) { -1.0 } else { 1.0 };
                        o.plans += 1;
                        (
                            self.params.joint_step_deg * o.step_scale,
                            sign * self.params.quality.online.squeeze_dither_mm * o.step_scale,
                        )
                    }
                    None => (self.params.joint_step_deg, 0.0),
                };
                plan_step_along(&self.params, input, d, step_deg, squeeze_mm)
            }
        }
    }

    /// Start the move planned from step `k` to step k+1.
    fn start_step(&mut self, k: u32, plan: &StepPlan, events: Vec<Event>) -> Command {
        self.commanded = plan.targets;
        self.planned_distance_mm = Some(plan.distance_mm);
        self.k = k + 1;
        // Each commanded step (a role-swap retry and a replanned exploratory step included)
        // has its own re-sensing of a worse reading.
        self.resenses = 0;
        self.phase = Phase::Settling { ticks: 0 };
        self.command(events)
    }

    /// The contact point of `finger` at the last accepted step, world (x, z), mm.
    pub fn last_contact_mm(&self, finger: Finger) -> Option<[f64; 2]> {
        self.last.map(|a| {
            let c = a.record.contact(finger);
            [c.x, c.y]
        })
    }
}
