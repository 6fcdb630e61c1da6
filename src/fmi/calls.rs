//! The legal call sequence of FMI 2.0 (sections 3.2.3 and 4.2.4) as a table: for each
//! function, the mask of instance states in which it may be called, and the interfaces
//! (model exchange, co-simulation) it belongs to. The state `terminated` is shared by both
//! state machines, so the state alone does not tell a co-simulation status query from a
//! legal call.

/// The state of an instance in the FMI 2.0 state machines (ME and CS together).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u16)]
pub enum State {
    StartAndEnd = 1 << 0,
    Instantiated = 1 << 1,
    InitializationMode = 1 << 2,
    EventMode = 1 << 3,
    ContinuousTimeMode = 1 << 4,
    StepComplete = 1 << 5,
    StepInProgress = 1 << 6,
    StepFailed = 1 << 7,
    StepCanceled = 1 << 8,
    Terminated = 1 << 9,
    Error = 1 << 10,
    Fatal = 1 << 11,
}

impl State {
    /// Every state, in the order of their bits.
    pub const ALL: [State; 12] = [
        State::StartAndEnd,
        State::Instantiated,
        State::InitializationMode,
        State::EventMode,
        State::ContinuousTimeMode,
        State::StepComplete,
        State::StepInProgress,
        State::StepFailed,
        State::StepCanceled,
        State::Terminated,
        State::Error,
        State::Fatal,
    ];

    pub fn name(self) -> &'static str {
        match self {
            State::StartAndEnd => "startAndEnd",
            State::Instantiated => "instantiated",
            State::InitializationMode => "initializationMode",
            State::EventMode => "eventMode",
            State::ContinuousTimeMode => "continuousTimeMode",
            State::StepComplete => "stepComplete",
            State::StepInProgress => "stepInProgress",
            State::StepFailed => "stepFailed",
            State::StepCanceled => "stepCanceled",
            State::Terminated => "terminated",
            State::Error => "error",
            State::Fatal => "fatal",
        }
    }
}

const START_AND_END: u16 = State::StartAndEnd as u16;
const INSTANTIATED: u16 = State::Instantiated as u16;
const INIT: u16 = State::InitializationMode as u16;
const EVENT: u16 = State::EventMode as u16;
const CONT: u16 = State::ContinuousTimeMode as u16;
const STEP_COMPLETE: u16 = State::StepComplete as u16;
const STEP_IN_PROGRESS: u16 = State::StepInProgress as u16;
const STEP_FAILED: u16 = State::StepFailed as u16;
const STEP_CANCELED: u16 = State::StepCanceled as u16;
const TERMINATED: u16 = State::Terminated as u16;
const ERROR: u16 = State::Error as u16;
const FATAL: u16 = State::Fatal as u16;

const ANY: u16 = START_AND_END
    | INSTANTIATED
    | INIT
    | EVENT
    | CONT
    | STEP_COMPLETE
    | STEP_IN_PROGRESS
    | STEP_FAILED
    | STEP_CANCELED
    | TERMINATED
    | ERROR
    | FATAL;
const ANY_BUT_FATAL_AND_START: u16 = ANY & !FATAL & !START_AND_END;
const FREE: u16 = INSTANTIATED | INIT | EVENT | CONT | STEP_COMPLETE | STEP_FAILED | STEP_CANCELED | TERMINATED | ERROR;
/// Interfaces: a bit per `FmuType`.
pub const ME: u8 = 1;
pub const CS: u8 = 2;
const BOTH: u8 = ME | CS;

const GET: u16 = INIT | EVENT | CONT | STEP_COMPLETE | STEP_FAILED | STEP_CANCELED | TERMINATED | ERROR;

macro_rules! functions {
    ($($variant:ident = $name:literal, $mask:expr, $interfaces:expr;)*) => {
        /// Every function of `fmi2Functions.h`.
        #[derive(Debug, Clone, Copy, PartialEq, Eq)]
        pub enum Func { $($variant),* }

        impl Func {
            /// The function's C name.
            pub fn name(self) -> &'static str {
                match self { $(Func::$variant => $name),* }
            }
            /// The states in which the standard allows the call.
            pub fn allowed(self) -> u16 {
                match self { $(Func::$variant => $mask),* }
            }
            /// The interfaces the function belongs to ([`ME`], [`CS`] or both).
            pub fn interfaces(self) -> u8 {
                match self { $(Func::$variant => $interfaces),* }
            }
            /// All functions, for the tests.
            pub const ALL: &'static [Func] = &[$(Func::$variant),*];
        }
    };
}

functions! {
    GetTypesPlatform = "fmi2GetTypesPlatform", ANY, BOTH;
    GetVersion = "fmi2GetVersion", ANY, BOTH;
    SetDebugLogging = "fmi2SetDebugLogging", ANY_BUT_FATAL_AND_START, BOTH;
    Instantiate = "fmi2Instantiate", START_AND_END, BOTH;
    FreeInstance = "fmi2FreeInstance", FREE, BOTH;
    SetupExperiment = "fmi2SetupExperiment", INSTANTIATED, BOTH;
    EnterInitializationMode = "fmi2EnterInitializationMode", INSTANTIATED, BOTH;
    ExitInitializationMode = "fmi2ExitInitializationMode", INIT, BOTH;
    Terminate = "fmi2Terminate", EVENT | CONT | STEP_COMPLETE | STEP_FAILED, BOTH;
    Reset = "fmi2Reset", FREE, BOTH;
    GetReal = "fmi2GetReal", GET, BOTH;
    GetInteger = "fmi2GetInteger", GET, BOTH;
    GetBoolean = "fmi2GetBoolean", GET, BOTH;
    GetString = "fmi2GetString", GET, BOTH;
    SetReal = "fmi2SetReal", INSTANTIATED | INIT | EVENT | CONT | STEP_COMPLETE, BOTH;
    SetInteger = "fmi2SetInteger", INSTANTIATED | INIT | EVENT | STEP_COMPLETE, BOTH;
    SetBoolean = "fmi2SetBoolean", INSTANTIATED | INIT | EVENT | STEP_COMPLETE, BOTH;
    SetString = "fmi2SetString", INSTANTIATED | INIT | EVENT | STEP_COMPLETE, BOTH;
    GetFmuState = "fmi2GetFMUstate", FREE, BOTH;
    SetFmuState = "fmi2SetFMUstate", FREE, BOTH;
    FreeFmuState = "fmi2FreeFMUstate", FREE, BOTH;
    SerializedFmuStateSize = "fmi2SerializedFMUstateSize", FREE, BOTH;
    SerializeFmuState = "fmi2SerializeFMUstate", FREE, BOTH;
    DeSerializeFmuState = "fmi2DeSerializeFMUstate", FREE, BOTH;
    GetDirectionalDerivative = "fmi2GetDirectionalDerivative", GET, BOTH;
    EnterEventMode = "fmi2EnterEventMode", EVENT | CONT, ME;
    NewDiscreteStates = "fmi2NewDiscreteStates", EVENT, ME;
    EnterContinuousTimeMode = "fmi2EnterContinuousTimeMode", EVENT, ME;
    CompletedIntegratorStep = "fmi2CompletedIntegratorStep", CONT, ME;
    SetTime = "fmi2SetTime", EVENT | CONT, ME;
    SetContinuousStates = "fmi2SetContinuousStates", CONT, ME;
    GetDerivatives = "fmi2GetDerivatives", EVENT | CONT | TERMINATED | ERROR, ME;
    GetEventIndicators = "fmi2GetEventIndicators", INIT | EVENT | CONT | TERMINATED | ERROR, ME;
    GetContinuousStates = "fmi2GetContinuousStates", INIT | EVENT | CONT | TERMINATED | ERROR, ME;
    GetNominalsOfContinuousStates = "fmi2GetNominalsOfContinuousStates", INSTANTIATED | EVENT | CONT | TERMINATED | ERROR, ME;
    SetRealInputDerivatives = "fmi2SetRealInputDerivatives", INSTANTIATED | INIT | STEP_COMPLETE, CS;
    GetRealOutputDerivatives = "fmi2GetRealOutputDerivatives", STEP_COMPLETE | STEP_FAILED | STEP_CANCELED | TERMINATED | ERROR, CS;
    DoStep = "fmi2DoStep", STEP_COMPLETE, CS;
    CancelStep = "fmi2CancelStep", STEP_IN_PROGRESS, CS;
    GetStatus = "fmi2GetStatus", STEP_COMPLETE | STEP_IN_PROGRESS | STEP_FAILED | TERMINATED, CS;
    GetRealStatus = "fmi2GetRealStatus", STEP_COMPLETE | STEP_IN_PROGRESS | STEP_FAILED | TERMINATED, CS;
    GetIntegerStatus = "fmi2GetIntegerStatus", STEP_COMPLETE | STEP_IN_PROGRESS | STEP_FAILED | TERMINATED, CS;
    GetBooleanStatus = "fmi2GetBooleanStatus", STEP_COMPLETE | STEP_IN_PROGRESS | STEP_FAILED | TERMINATED, CS;
    GetStringStatus = "fmi2GetStringStatus", STEP_COMPLETE | STEP_IN_PROGRESS | STEP_FAILED | TERMINATED, CS;
}

impl Func {
    /// Whether the function belongs to the interface an instance of type `t` serves.
    pub fn belongs_to(self, t: super::types::FmuType) -> bool {
        let bit = match t {
            super::types::FmuType::ModelExchange => ME,
            super::types::FmuType::CoSimulation => CS,
        };
        self.interfaces() & bit != 0
    }

    /// Whether the call is legal in `state`.
    pub fn allowed_in(self, state: State) -> bool {
        self.allowed() & state as u16 != 0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn co_simulation_sequence_of_the_standard_is_legal() {
        use Func::*;
        use State::*;
        let legal = [
            (Instantiated, SetupExperiment),
            (Instantiated, SetReal),
            (Instantiated, EnterInitializationMode),
            (InitializationMode, SetReal),
            (InitializationMode, GetReal),
            (InitializationMode, ExitInitializationMode),
            (StepComplete, SetReal),
            (StepComplete, DoStep),
            (StepComplete, GetReal),
            (StepComplete, Terminate),
            (Terminated, GetReal),
            (Terminated, FreeInstance),
            (Terminated, Reset),
        ];
        for (s, f) in legal {
            assert!(f.allowed_in(s), "{} in {}", f.name(), s.name());
        }
    }

    #[test]
    fn illegal_calls_are_refused() {
        use Func::*;
        use State::*;
        let illegal = [
            (Instantiated, DoStep),
            (Instantiated, GetReal),
            (InitializationMode, DoStep),
            (StepComplete, SetupExperiment),
            (StepComplete, EnterInitializationMode),
            (Terminated, DoStep),
            (Terminated, SetReal),
            (Fatal, FreeInstance),
            (Fatal, GetReal),
        ];
        for (s, f) in illegal {
            assert!(!f.allowed_in(s), "{} in {}", f.name(), s.name());
        }
    }

    #[test]
    fn each_interface_has_its_own_functions() {
        use super::super::types::FmuType::*;
        use Func::*;
        for f in [
            DoStep,
            CancelStep,
            GetStatus,
            GetRealStatus,
            GetIntegerStatus,
            GetBooleanStatus,
            GetStringStatus,
            SetRealInputDerivatives,
            GetRealOutputDerivatives,
        ] {
            assert!(f.belongs_to(CoSimulation) && !f.belongs_to(ModelExchange), "{}", f.name());
        }
        for f in
            [SetTime, SetContinuousStates, GetDerivatives, GetContinuousStates, EnterEventMode, CompletedIntegratorStep]
        {
            assert!(f.belongs_to(ModelExchange) && !f.belongs_to(CoSimulation), "{}", f.name());
        }
        for f in [GetReal, SetReal, Terminate, GetFmuState, GetDirectionalDerivative, FreeInstance] {
            assert!(f.belongs_to(ModelExchange) && f.belongs_to(CoSimulation), "{}", f.name());
        }
    }

    #[test]
    fn names_are_unique_fmi2_names() {
        for (i, a) in Func::ALL.iter().enumerate() {
            assert!(a.name().starts_with("fmi2"));
            for b in &Func::ALL[..i] {
                assert_ne!(a.name(), b.name());
            }
        }
        assert_eq!(Func::ALL.len(), 44);
    }
}
