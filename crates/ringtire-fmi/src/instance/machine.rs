//! The FMI 2.0 Co-Simulation state machine (FMI 2.0.4 §4.2.4): the states, the calls and which
//! call each state allows.

use super::{CallResult, Instance, err};
use serde::{Deserialize, Serialize};

/// States of the FMI 2.0 CS state machine (StepCanceled/StepInProgress never occur: no async step).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum FmiState {
    Instantiated,
    InitializationMode,
    StepComplete,
    StepFailed,
    Terminated,
    Error,
}

/// Which FMI function is being called (for the allowed-state check and log lines).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Call {
    SetDebugLogging,
    SetupExperiment,
    EnterInitializationMode,
    ExitInitializationMode,
    Terminate,
    Reset,
    Get,
    Set,
    GetFMUstate,
    SetFMUstate,
    FreeFMUstate,
    Serialize,
    DeSerialize,
    GetDirectionalDerivative,
    SetRealInputDerivatives,
    GetRealOutputDerivatives,
    DoStep,
    CancelStep,
    GetStatus,
    FreeInstance,
}

impl Call {
    /// Allowed states per function (FMI 2.0.4 §4.2.4 table; Reference-FMUs' masks).
    pub fn allowed(self, s: FmiState) -> bool {
        use FmiState as S;
        let all = true;
        match self {
            Call::SetDebugLogging | Call::Reset | Call::FreeInstance => all,
            Call::GetFMUstate
            | Call::SetFMUstate
            | Call::FreeFMUstate
            | Call::Serialize
            | Call::DeSerialize => all,
            Call::SetupExperiment | Call::EnterInitializationMode => s == S::Instantiated,
            Call::ExitInitializationMode => s == S::InitializationMode,
            Call::Terminate => matches!(s, S::StepComplete | S::StepFailed),
            Call::Get | Call::GetDirectionalDerivative => s != S::Instantiated,
            Call::Set | Call::SetRealInputDerivatives => {
                matches!(s, S::Instantiated | S::InitializationMode | S::StepComplete)
            }
            Call::GetRealOutputDerivatives => {
                matches!(
                    s,
                    S::StepComplete | S::StepFailed | S::Terminated | S::Error
                )
            }
            Call::DoStep => s == S::StepComplete,
            Call::CancelStep => false, // only after fmi2DoStep returned fmi2Pending: never here
            Call::GetStatus => matches!(s, S::StepComplete | S::StepFailed | S::Terminated),
        }
    }
}

impl Instance {
    /// Check the state machine for `call`; a wrong state is an fmi2Error.
    pub fn check_state(&self, call: Call) -> CallResult {
        if call.allowed(self.data.state) {
            Ok(())
        } else {
            Err(err(format!(
                "fmi2{call:?} is not allowed in state {:?}",
                self.data.state
            )))
        }
    }
}
