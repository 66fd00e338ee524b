//! Why an unmet run went wrong: the first accepted step at which a pad's sensed force left
//! the controller's band or the sensed contacts left the object's friction cone (else the
//! last step, where the run stopped), with the pad, the force against the band, the friction
//! margin and the sensor imperfection that changed that pad's image the most at that step.

use crate::controller::StepRecord;
use crate::grasp::friction_check;
use crate::hand::Finger;
use crate::tactile::Imperfection;

/// What went wrong first.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FirstEventKind {
    /// A pad's sensed force was below the band's minimum.
    ForceBelowBand,
    /// A pad's sensed force was above the band's maximum.
    ForceAboveBand,
    /// The sensed contacts were outside the object's friction cone (true mu).
    OutsideFrictionCone,
    /// Nothing before the stop: the event is the last accepted step.
    Stop,
}

impl FirstEventKind {
    /// Name in `runs.csv`.
    pub fn name(self) -> &'static str {
        match self {
            FirstEventKind::ForceBelowBand => "force_below_band",
            FirstEventKind::ForceAboveBand => "force_above_band",
            FirstEventKind::OutsideFrictionCone => "outside_friction_cone",
            FirstEventKind::Stop => "stop",
        }
    }

    /// Parse a name written by [`FirstEventKind::name`].
    pub fn parse(s: &str) -> Option<FirstEventKind> {
        [
            FirstEventKind::ForceBelowBand,
            FirstEventKind::ForceAboveBand,
            FirstEventKind::OutsideFrictionCone,
            FirstEventKind::Stop,
        ]
        .into_iter()
        .find(|k| k.name() == s)
    }
}

/// The first event that went wrong in a run.
#[derive(Debug, Clone, PartialEq)]
pub struct FirstEvent {
    /// Accepted step k.
    pub step: u32,
    /// What went wrong.
    pub kind: FirstEventKind,
    /// The pad concerned: 1 (f1) or 2 (f2).
    pub pad: u8,
    /// That pad's sensed force, N.
    pub force_n: f64,
    /// The controller's band [Fmin, Fmax], N.
    pub band_n: [f64; 2],
    /// The smaller friction margin atan(mu) - beta_i of the sensed contacts, deg
    /// (negative outside the cone).
    pub margin_deg: f64,
    /// The imperfection that changed that pad's image the most at that step, with the
    /// summed absolute change in counts; empty without imperfections.
    pub imperfection: Option<(Imperfection, f64)>,
}

/// The first event of `records` (accepted steps, step 0 first) against the band
/// `band_n` and the object's friction `mu`; `strongest[i]` is the strongest imperfection of
/// each pad at record i (shorter or empty when unknown). `None` without records.
pub fn first_event(
    records: &[StepRecord],
    band_n: [f64; 2],
    mu: f64,
    strongest: &[[Option<(Imperfection, f64)>; 2]],
) -> Option<FirstEvent> {
    let check = |r: &StepRecord| {
        friction_check(
            r.contact(Finger::F1),
            crate::kinematics::Vec2::new(r.normals[0][0], r.normals[0][1]),
            r.contact(Finger::F2),
            crate::kinematics::Vec2::new(r.normals[1][0], r.normals[1][1]),
            mu,
        )
    };
    let event = |i: usize, kind: FirstEventKind, pad: usize| {
        let r = &records[i];
        let margin_deg = check(r).margin_rad().to_degrees();
        FirstEvent {
            step: r.k,
            kind,
            pad: pad as u8 + 1,
            force_n: r.pad_force_n[pad],
            band_n,
            margin_deg,
            imperfection: strongest.get(i).and_then(|s| s[pad]),
        }
    };
    for (i, r) in records.iter().enumerate() {
        // The worse pad first: the one furthest outside the band.
        let below = r.pad_force_n.map(|f| band_n[0] - f);
        let above = r.pad_force_n.map(|f| f - band_n[1]);
        let worst = |d: [f64; 2]| if d[1] > d[0] { 1 } else { 0 };
        let (b, a) = (worst(below), worst(above));
        if below[b] > 0.0 || above[a] > 0.0 {
            return Some(if below[b] >= above[a] {
                event(i, FirstEventKind::ForceBelowBand, b)
            } else {
                event(i, FirstEventKind::ForceAboveBand, a)
            });
        }
        let c = check(r);
        if !c.holds() {
            let pad = if c.beta2_rad > c.beta1_rad { 1 } else { 0 };
            return Some(event(i, FirstEventKind::OutsideFrictionCone, pad));
        }
    }
    let last = records.len().checked_sub(1)?;
    let c = check(&records[last]);
    let pad = if c.beta2_rad > c.beta1_rad { 1 } else { 0 };
    Some(event(last, FirstEventKind::Stop, pad))
}
