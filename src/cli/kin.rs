//! `sdh2 kin fk|ik`: the paper's direct and inverse kinematics from the command line.

use super::{CliError, EXIT_OK, finite_f64};
use crate::hand::Finger;
use crate::kinematics::{Branch, IkError, Vec2, fk, ik_branch};
use clap::{Args, Subcommand, ValueEnum};
use serde_json::json;

/// A finger number as the paper writes it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum FingerArg {
    /// f1 (SDH finger 0), base at the world origin.
    #[value(name = "1")]
    One,
    /// f2 (SDH finger 2), base at (66, 0).
    #[value(name = "2")]
    Two,
}

impl From<FingerArg> for Finger {
    fn from(f: FingerArg) -> Finger {
        match f {
            FingerArg::One => Finger::F1,
            FingerArg::Two => Finger::F2,
        }
    }
}

/// Kinematics subcommands.
#[derive(Debug, Subcommand)]
pub enum KinCommand {
    /// Direct kinematics: contact point and normal for joint angles and a pad location.
    #[command(allow_negative_numbers = true)]
    Fk(FkArgs),
    /// Inverse kinematics: joint angles that put pad location `cgx` on a world point.
    #[command(allow_negative_numbers = true)]
    Ik(IkArgs),
}

/// `sdh2 kin fk` arguments.
#[derive(Debug, Args)]
pub struct FkArgs {
    /// Finger: 1 or 2.
    #[arg(long)]
    pub finger: FingerArg,
    /// Proximal joint, degrees.
    #[arg(long, value_parser = finite_f64)]
    pub prox: f64,
    /// Distal joint, degrees.
    #[arg(long, value_parser = finite_f64)]
    pub dist: f64,
    /// Contact location along the fingertip pad (arc length from x3 = 17.5 mm), mm.
    #[arg(long, value_parser = finite_f64)]
    pub cgx: f64,
}

/// `sdh2 kin ik` arguments.
#[derive(Debug, Args)]
pub struct IkArgs {
    /// Finger: 1 or 2.
    #[arg(long)]
    pub finger: FingerArg,
    /// World x of the contact point, mm.
    #[arg(long, value_parser = finite_f64)]
    pub x: f64,
    /// World z of the contact point, mm.
    #[arg(long, value_parser = finite_f64)]
    pub z: f64,
    /// Contact location along the fingertip pad, mm.
    #[arg(long, value_parser = finite_f64)]
    pub cgx: f64,
    /// Solve for the other elbow instead of the paper's branch.
    #[arg(long)]
    pub other_elbow: bool,
}

/// Why a kinematics command has no answer (exit status 1).
#[derive(Debug, thiserror::Error)]
pub enum KinError {
    /// FK with an off-surface cgx.
    #[error(transparent)]
    Fingertip(#[from] crate::kinematics::FingertipError),
    /// IK without a solution.
    #[error(transparent)]
    Ik(#[from] IkError),
}

/// Run a kinematics command and print its JSON line; no answer is exit 1.
pub fn execute(cmd: &KinCommand) -> Result<u8, CliError> {
    let line = answer(cmd).map_err(|e| CliError::NoAnswer(e.to_string()))?;
    println!("{line}");
    Ok(EXIT_OK)
}

/// The JSON line that answers a kinematics command.
pub fn answer(cmd: &KinCommand) -> Result<String, KinError> {
    match cmd {
        KinCommand::Fk(a) => {
            let c = fk(
                a.finger.into(),
                a.prox.to_radians(),
                a.dist.to_radians(),
                a.cgx,
            )?;
            Ok(json!({
                "finger": Finger::from(a.finger).name(),
                "contact_mm": [c.point.x, c.point.y],
                "normal": [c.normal.x, c.normal.y],
                "distal_joint_mm": [c.distal_joint.x, c.distal_joint.y],
                "r_mm": c.link.r_mm,
                "phi_deg": c.link.phi_rad.to_degrees(),
            })
            .to_string())
        }
        KinCommand::Ik(a) => {
            let branch = if a.other_elbow {
                Branch::OtherElbow
            } else {
                Branch::Paper
            };
            let s = ik_branch(a.finger.into(), Vec2::new(a.x, a.z), a.cgx, branch)?;
            Ok(json!({
                "finger": Finger::from(a.finger).name(),
                "prox_deg": s.prox_rad.to_degrees(),
                "dist_deg": s.dist_rad.to_degrees(),
                "branch": if a.other_elbow { "other_elbow" } else { "paper" },
                "rho_deg": s.rho_rad.to_degrees(),
            })
            .to_string())
        }
    }
}
