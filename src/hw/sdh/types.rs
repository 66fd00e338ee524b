//! SDH enumerations (fact sheet 2.5): axis states, controller types, velocity profiles.

/// What an axis is doing (`state`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AxisState {
    /// At rest.
    Idle = 0,
    /// Moving toward its target.
    Positioning = 1,
    /// Velocity controller active.
    SpeedMode = 2,
    /// Not referenced.
    NotInitialized = 3,
    /// Blocked clockwise.
    CwBlocked = 4,
    /// Blocked counter-clockwise.
    CcwBlocked = 5,
    /// Powered off.
    Disabled = 6,
    /// Stopped at a limit.
    LimitsReached = 7,
}

impl AxisState {
    /// The state for a firmware number, `None` for unknown numbers.
    pub fn from_code(code: f32) -> Option<AxisState> {
        const ALL: [AxisState; 8] = [
            AxisState::Idle,
            AxisState::Positioning,
            AxisState::SpeedMode,
            AxisState::NotInitialized,
            AxisState::CwBlocked,
            AxisState::CcwBlocked,
            AxisState::Disabled,
            AxisState::LimitsReached,
        ];
        if !(code.is_finite() && code >= 0.0 && code.fract() == 0.0) {
            return None;
        }
        ALL.get(code as usize).copied()
    }

    /// Firmware number.
    pub const fn code(self) -> u8 {
        self as u8
    }
}

/// Controller type (`con`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ControllerKind {
    /// Coordinated position control (all axes start and stop together).
    Pose = 0,
    /// Velocity control.
    Velocity = 1,
    /// Velocity control with acceleration ramps.
    VelocityAcceleration = 2,
}

/// Velocity profile (`vp`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VelocityProfile {
    /// sin^2 (jerks when targets change mid-motion).
    SinSquare = 0,
    /// Ramp (safe to change targets mid-motion).
    Ramp = 1,
}
