//! What kind of mode a row or a prediction is: its [`Family`] and its travelling [`Direction`].
//!
//! Both are written in the modal-table format (`crate::modal_table`) and in JSON reports as
//! integer codes: family 1 in phase, 2 anti-phase, 0 other; direction 0 standing, +1 forward,
//! −1 backward. The enums carry those codes ([`Family::code`], [`Direction::code`]), serialise as
//! them, and [`Display`](std::fmt::Display) writes them, so a message or a file shows the code.

use serde::{Deserialize, Serialize};
use std::fmt;

/// How the belt and the sidewall move in a structural mode (Eq. 39, MODEL.md §4): the two
/// branches of the ring-on-ring model at each harmonic n, plus the modes that are neither.
///
/// Ordered by code, so sorting by family sorts as the table's integers do.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(into = "u8", try_from = "u8")]
pub enum Family {
    /// Code 0: not a belt-sidewall branch (wheel, cavity, hub).
    Other,
    /// Code 1: belt and sidewall in phase (V/V_s > 0, the lower branch, E16).
    InPhase,
    /// Code 2: belt and sidewall in anti-phase (the upper branch).
    AntiPhase,
}

impl Family {
    /// Every family, in code order.
    pub const ALL: [Family; 3] = [Family::Other, Family::InPhase, Family::AntiPhase];

    /// The modal-table code: 0 other, 1 in phase, 2 anti-phase.
    pub const fn code(self) -> u8 {
        match self {
            Family::Other => 0,
            Family::InPhase => 1,
            Family::AntiPhase => 2,
        }
    }

    /// The family of a modal-table code; `None` for a code other than 0, 1 or 2.
    pub const fn from_code(code: u8) -> Option<Self> {
        match code {
            0 => Some(Family::Other),
            1 => Some(Family::InPhase),
            2 => Some(Family::AntiPhase),
            _ => None,
        }
    }

    /// True for the two belt-sidewall branches (codes 1 and 2).
    pub const fn is_structural(self) -> bool {
        matches!(self, Family::InPhase | Family::AntiPhase)
    }

    /// Words for people: `in phase`, `anti-phase`, `other`.
    pub const fn describe(self) -> &'static str {
        match self {
            Family::Other => "other",
            Family::InPhase => "in phase",
            Family::AntiPhase => "anti-phase",
        }
    }
}

/// How a mode travels around the tire, seen in the frame of its frequency: a forward wave travels
/// with the spin (+θ), ∝ e^{i(ωt − nθ)}; a standing mode (and every mode at rest) does not travel.
///
/// Ordered by code (−1 < 0 < +1), so sorting by direction sorts as the table's integers do.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(into = "i8", try_from = "i8")]
pub enum Direction {
    /// Code −1: travels against the spin.
    Backward,
    /// Code 0: standing (or the direction is not resolved).
    Standing,
    /// Code +1: travels with the spin.
    Forward,
}

impl Direction {
    /// Every direction, in code order.
    pub const ALL: [Direction; 3] = [Direction::Backward, Direction::Standing, Direction::Forward];

    /// The modal-table code: −1 backward, 0 standing, +1 forward.
    pub const fn code(self) -> i8 {
        match self {
            Direction::Backward => -1,
            Direction::Standing => 0,
            Direction::Forward => 1,
        }
    }

    /// The direction of a modal-table code; `None` for a code other than −1, 0 or 1.
    pub const fn from_code(code: i8) -> Option<Self> {
        match code {
            -1 => Some(Direction::Backward),
            0 => Some(Direction::Standing),
            1 => Some(Direction::Forward),
            _ => None,
        }
    }

    /// The direction of a modal-table field: `0`, `1`, `+1` or `-1` (surrounding spaces
    /// allowed); `None` otherwise.
    pub fn from_table_text(text: &str) -> Option<Self> {
        match text.trim() {
            "0" => Some(Direction::Standing),
            "1" | "+1" => Some(Direction::Forward),
            "-1" => Some(Direction::Backward),
            _ => None,
        }
    }

    /// The same wave seen travelling the other way (a standing mode stays standing).
    pub const fn reversed(self) -> Self {
        match self {
            Direction::Backward => Direction::Forward,
            Direction::Standing => Direction::Standing,
            Direction::Forward => Direction::Backward,
        }
    }

    /// Words for people: `forward`, `backward`, `standing`.
    pub const fn describe(self) -> &'static str {
        match self {
            Direction::Backward => "backward",
            Direction::Standing => "standing",
            Direction::Forward => "forward",
        }
    }
}

/// An integer that is not the code of a family or a direction.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum CodeError {
    /// Not 0, 1 or 2.
    #[error("family code {0} is not 0, 1 or 2")]
    Family(u8),
    /// Not −1, 0 or 1.
    #[error("direction code {0} is not -1, 0 or 1")]
    Direction(i8),
}

impl From<Family> for u8 {
    fn from(f: Family) -> u8 {
        f.code()
    }
}

impl TryFrom<u8> for Family {
    type Error = CodeError;
    fn try_from(code: u8) -> Result<Self, CodeError> {
        Family::from_code(code).ok_or(CodeError::Family(code))
    }
}

impl From<Direction> for i8 {
    fn from(d: Direction) -> i8 {
        d.code()
    }
}

impl TryFrom<i8> for Direction {
    type Error = CodeError;
    fn try_from(code: i8) -> Result<Self, CodeError> {
        Direction::from_code(code).ok_or(CodeError::Direction(code))
    }
}

/// Writes the code, as the modal table does (`1`).
impl fmt::Display for Family {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt::Display::fmt(&self.code(), f)
    }
}

/// Writes the code, as the modal table does (`-1`, `0`, `1`).
impl fmt::Display for Direction {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt::Display::fmt(&self.code(), f)
    }
}
