//! A call-sequence fuzzer of the C ABI (issue 13), kept as a regression test: seeded random
//! calls of all 44 functions on instances of both models in both interfaces, with valid and
//! invalid value references, NaN, infinite, huge and negative values, NULL for every pointer
//! argument, wrong array lengths (always consistent with the buffers passed), illegal call
//! orders, stale and foreign handles, FMU states taken, restored, freed, serialized and
//! deserialized (truncated, corrupted, and re-sealed with a valid checksum after a random or
//! field-aware edit), input and output derivatives, and debug logging switched on and off.
//!
//! After every call it checks:
//! - no fmi2Fatal (a panic caught inside the FMU) and no status outside fmi2OK..fmi2Error;
//! - no fmi2OK or fmi2Warning for a clearly invalid call: a NULL pointer with n > 0, an
//!   unknown value reference, a NaN or infinite value, a variable not settable in the state,
//!   an input outside its declared range, a wrong nx, an illegal call per the table of
//!   `src/fmi/calls.rs`, a status kind outside 0..=3, a stale or foreign handle, a corrupted
//!   blob, or one re-sealed with a NaN, a bad flag or count, or an instance state this FMU's
//!   interface never enters, a step past stopTime or longer than `MAX_COMMUNICATION_STEP`;
//! - every value a getter returned with fmi2OK is finite, and a refused getter wrote nothing;
//! - a refused call (fmi2Error, fmi2Discard) leaves the serialized FMU state of the instance
//!   byte for byte as it was (taken with fmi2GetFMUstate, fmi2SerializeFMUstate and
//!   fmi2FreeFMUstate, or from the instance directly where the FMI calls refuse);
//! - a blob the FMU serialized deserializes into an instance of the same model and type;
//! - the logger is called with the format "%s" and a message, for the instance called, in a
//!   category the host enabled, and every fmi2Error comes with a message (unless the host
//!   switched `logStatusError` off by name);
//! - fmi2DoStep takes at most `step_budget(h)` + 24 integrator attempts (RODAS4's budget and
//!   ETDRK4's `max_steps`), counted by `Instance::stats`;
//! - the instance's state, time, stopTime and open FMU states are those the calls made.
//!
//! `VEHICLE_FMU_FUZZ_SEED` and `VEHICLE_FMU_FUZZ_CALLS` choose the run; `cargo xtask fuzz
//! [--seed N] [--calls M]` runs it in release mode for long campaigns. A failure names the
//! seed, the call's index, function and arguments, and the calls before it; the run is
//! deterministic, so `VEHICLE_FMU_FUZZ_CALLS=<index + 1>` replays it up to that call.

mod common;

use std::cell::RefCell;
use std::collections::{BTreeMap, BTreeSet, VecDeque};
use std::ffi::{c_char, c_int, c_void, CStr, CString};
use std::fmt::Write as _;
use std::ptr;
use std::time::{Duration, Instant};

use common::Lcg;
use vehicle_fmu::fmi::calls::{Func, State};
use vehicle_fmu::fmi::exports::*;
use vehicle_fmu::fmi::instance::Instance;
use vehicle_fmu::fmi::snapshot::{FORMAT_VERSION, HEADER_LEN, MAGIC};
use vehicle_fmu::fmi::types::*;
use vehicle_fmu::fmi::variables::{BaseType, Causality, Initial, VarInfo, Variability};
use vehicle_fmu::models::ode::{step_budget, MAX_COMMUNICATION_STEP};
use vehicle_fmu::models::wire::fnv1a64;
use vehicle_fmu::models::{ModelInfo, MODELS};

/// Issue 13.
const DEFAULT_SEED: u64 = 13;
/// About 10 s in the dev profile on this 2-core machine (120,000 calls took 2.9 s).
const DEFAULT_CALLS: u64 = 400_000;
/// Live instances at most; more are freed first.
const MAX_LIVE: usize = 6;
/// Calls shown before a failing one.
const HISTORY: usize = 12;
/// Distinct failures reported at most (one per check and function).
const MAX_FAILURES: usize = 40;
/// ETDRK4's attempts per call (`Etdrk4::max_steps`) before RODAS4 takes the call over.
const ETDRK4_ATTEMPTS: u64 = 24;
/// A NaN bit pattern the FMU never writes: output buffers are filled with it first.
const SENTINEL: u64 = 0x7ff8_dead_beef_0013;
const SENTINEL_I32: i32 = -0x1313_1313;
const SENTINEL_BYTE: u8 = 0xa5;

const SPECIAL: [f64; 16] = [
    f64::NAN,
    f64::INFINITY,
    f64::NEG_INFINITY,
    1e300,
    -1e300,
    f64::MAX,
    f64::MIN,
    1e-300,
    -1e-300,
    5e-324,
    -0.0,
    0.0,
    -1.0,
    1e20,
    -1e20,
    1e6,
];

// ----- the host's logger ---------------------------------------------------------------

struct Msg {
    env: usize,
    name: String,
    status: i32,
    category: String,
    text: String,
}

#[derive(Default)]
struct Log {
    msgs: Vec<Msg>,
    /// Calls of the logger that break the contract (format, NULL strings, status).
    bad: Vec<String>,
}

thread_local! {
    static LOG: RefCell<Log> = RefCell::new(Log::default());
    /// The call in progress, for the panic hook (a panic unwinding out of the FMU aborts).
    static CURRENT: RefCell<String> = const { RefCell::new(String::new()) };
}

fn take_log() -> Log {
    LOG.with(|l| std::mem::take(&mut *l.borrow_mut()))
}

/// The logger, with a fixed argument list: the real type is variadic, and on the C ABI of
/// our targets a call through it passes the same registers. It must not panic (that would
/// abort the process): what is wrong is recorded and checked after the call.
unsafe extern "C" fn logger(
    env: *mut c_void,
    name: Fmi2String,
    status: i32,
    category: Fmi2String,
    fmt: Fmi2String,
    msg: Fmi2String,
) {
    let text = |p: Fmi2String| (!p.is_null()).then(|| unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned());
    let (name, category, fmt, msg) = (text(name), text(category), text(fmt), text(msg));
    LOG.with(|l| {
        let Ok(mut l) = l.try_borrow_mut() else { return };
        if fmt.as_deref() != Some("%s") {
            l.bad.push(format!("the format argument is {fmt:?}, not \"%s\" (message {msg:?})"));
        }
        if name.is_none() || category.is_none() || msg.is_none() {
            l.bad.push(format!("NULL string: instanceName {name:?}, category {category:?}, message {msg:?}"));
        }
        if !(0..=4).contains(&status) {
            l.bad.push(format!("status {status} is not an fmi2Status (message {msg:?})"));
        }
        l.msgs.push(Msg {
            env: env as usize,
            name: name.unwrap_or_default(),
            status,
            category: category.unwrap_or_default(),
            text: msg.unwrap_or_default(),
        });
    });
}

fn callbacks(env: usize, with_logger: bool) -> Fmi2CallbackFunctions {
    // SAFETY: the FMU always calls the logger with exactly one argument after the format.
    let logger: Fmi2CallbackLogger = unsafe {
        std::mem::transmute::<
            unsafe extern "C" fn(*mut c_void, Fmi2String, i32, Fmi2String, Fmi2String, Fmi2String),
            Fmi2CallbackLogger,
        >(logger)
    };
    Fmi2CallbackFunctions {
        logger: with_logger.then_some(logger),
        allocate_memory: None,
        free_memory: None,
        step_finished: None,
        component_environment: env as *mut c_void,
    }
}

// ----- random numbers ----------------------------------------------------------------

struct Rng(Lcg);

impl Rng {
    fn new(seed: u64) -> Rng {
        // splitmix64, so that neighbouring seeds give unrelated runs.
        let mut z = seed.wrapping_add(0x9e37_79b9_7f4a_7c15);
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        Rng(Lcg(z ^ (z >> 31)))
    }
    fn f(&mut self) -> f64 {
        self.0.next()
    }
    fn chance(&mut self, p: f64) -> bool {
        self.f() < p
    }
    fn below(&mut self, n: usize) -> usize {
        ((self.f() * n as f64) as usize).min(n.saturating_sub(1))
    }
    fn pick<T: Copy>(&mut self, v: &[T]) -> T {
        v[self.below(v.len())]
    }
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        self.0.range(lo, hi)
    }
    fn log_uniform(&mut self, lo: f64, hi: f64) -> f64 {
        (lo.ln() + (hi.ln() - lo.ln()) * self.f()).exp()
    }
    fn u64(&mut self) -> u64 {
        ((self.f() * 4294967296.0) as u64) << 32 | (self.f() * 4294967296.0) as u64
    }
    /// A small count: mostly 0 to 3, sometimes up to 12, rarely up to `max`.
    fn count(&mut self, max: usize) -> usize {
        let r = self.f();
        if r < 0.85 {
            self.below(4)
        } else if r < 0.97 {
            4 + self.below(9)
        } else {
            self.below(max + 1)
        }
    }
}

// ----- what the fuzzer knows of each model ---------------------------------------------

struct Meta {
    info: &'static ModelInfo,
    guid: CString,
    nx: usize,
    nu: usize,
    reals: Vec<u32>,
    ints: Vec<u32>,
    inputs: Vec<u32>,
    outputs: Vec<u32>,
    states: Vec<u32>,
    derivatives: Vec<u32>,
    others: Vec<u32>,
}

impl Meta {
    fn new(info: &'static ModelInfo) -> Meta {
        let model = (info.new)();
        let vr_at = |i: &usize| info.variables[*i].vr;
        let vars = info.variables;
        let with = |p: &dyn Fn(&VarInfo) -> bool| vars.iter().filter(|v| p(v)).map(|v| v.vr).collect::<Vec<_>>();
        Meta {
            info,
            guid: CString::new(info.guid).unwrap(),
            nx: model.state_indices().len(),
            nu: model.input_indices().len(),
            reals: with(&|v| v.base == BaseType::Real),
            ints: with(&|v| matches!(v.base, BaseType::Integer | BaseType::Enumeration)),
            inputs: model.input_indices().iter().map(vr_at).collect(),
            outputs: with(&|v| v.base == BaseType::Real && v.causality == Causality::Output),
            states: model.state_indices().iter().map(vr_at).collect(),
            derivatives: model.derivative_indices().iter().map(vr_at).collect(),
            others: with(&|v| {
                v.base == BaseType::Real && matches!(v.causality, Causality::Parameter | Causality::Local)
            }),
        }
    }

    /// The variable of base type `base` (Integer covers Enumeration) with value reference `vr`.
    fn var(&self, base: BaseType, vr: u32) -> Option<&'static VarInfo> {
        self.info.variables.iter().find(|v| {
            v.vr == vr
                && match base {
                    BaseType::Integer | BaseType::Enumeration => {
                        matches!(v.base, BaseType::Integer | BaseType::Enumeration)
                    }
                    b => v.base == b,
                }
        })
    }

    fn category(&self, name: &str) -> Option<usize> {
        self.info.log_categories.iter().position(|c| *c == name)
    }
}

/// Whether FMI 2.0 (sections 3.2.3 and 4.2.4) lets a variable be set in `state`.
fn settable(state: State, v: &VarInfo) -> bool {
    if v.variability == Variability::Constant {
        return false;
    }
    let input = v.causality == Causality::Input;
    match state {
        State::Instantiated => input || matches!(v.initial, Initial::Exact | Initial::Approx),
        State::InitializationMode => input || v.initial == Initial::Exact,
        State::EventMode | State::StepComplete => {
            input || (v.causality == Causality::Parameter && v.variability == Variability::Tunable)
        }
        State::ContinuousTimeMode => input && v.variability == Variability::Continuous,
        _ => false,
    }
}

fn fmu_type(kind: i32) -> FmuType {
    if kind == 0 {
        FmuType::ModelExchange
    } else {
        FmuType::CoSimulation
    }
}

fn status_name(s: Option<i32>) -> String {
    match s {
        None => "(no status)".into(),
        Some(0) => "fmi2OK".into(),
        Some(1) => "fmi2Warning".into(),
        Some(2) => "fmi2Discard".into(),
        Some(3) => "fmi2Error".into(),
        Some(4) => "fmi2Fatal".into(),
        Some(5) => "fmi2Pending".into(),
        Some(s) => format!("status {s}"),
    }
}

// ----- the layout of a serialized FMU state (src/fmi/snapshot.rs, format 6) -----------

#[derive(Clone, Copy, PartialEq, Debug)]
enum FieldKind {
    /// A u32 length or count.
    Len,
    /// The fmuType byte.
    Type,
    /// The u16 instance-state code.
    StateCode,
    /// A byte that must be 0 or 1.
    Bool,
    /// An f64 that must be finite.
    Finite,
    /// The payload of an optional f64 whose flag byte is at `flag`: NaN is refused when the
    /// flag is 1 (stopTime, tolerance), anything when it is 0 (ignored).
    Optional { flag: usize },
    /// The largest step size: any value > 0, +Inf too.
    Positive,
    /// A u64 (step sizes' counters, caps, rests).
    Count,
}

#[derive(Clone, Copy, Debug)]
struct Field {
    off: usize,
    kind: FieldKind,
    name: &'static str,
    index: usize,
}

impl Field {
    fn size(&self) -> usize {
        match self.kind {
            FieldKind::Len => 4,
            FieldKind::Type | FieldKind::Bool => 1,
            FieldKind::StateCode => 2,
            _ => 8,
        }
    }
}

struct Walker {
    fields: Vec<Field>,
    off: usize,
}

impl Walker {
    fn push(&mut self, kind: FieldKind, name: &'static str, index: usize) {
        let field = Field { off: self.off, kind, name, index };
        self.off += field.size();
        self.fields.push(field);
    }
    /// A u32 count, then `n` elements.
    fn array(&mut self, n: usize, kind: FieldKind, name: &'static str) {
        self.push(FieldKind::Len, name, usize::MAX);
        for i in 0..n {
            self.push(kind, name, i);
        }
    }
}

/// The fields of a serialized state of a model with `nvars` variables, `nx` states and `nu`
/// inputs, or `None` if `b` does not have that layout.
fn fields(b: &[u8], nvars: usize, nx: usize, nu: usize) -> Option<Vec<Field>> {
    let u32_at = |o: usize| b.get(o..o + 4).map(|s| u32::from_le_bytes(s.try_into().unwrap()) as usize);
    let mut w = Walker { fields: Vec::new(), off: HEADER_LEN };
    for name in ["model identifier length", "GUID length"] {
        let n = u32_at(w.off)?;
        w.push(FieldKind::Len, name, 0);
        w.off += n;
    }
    w.push(FieldKind::Type, "fmuType", 0);
    w.push(FieldKind::StateCode, "instance state", 0);
    w.push(FieldKind::Finite, "time", 0);
    for name in ["stopTime", "tolerance"] {
        let flag = w.off;
        w.push(FieldKind::Bool, name, 0);
        w.push(FieldKind::Optional { flag }, name, 1);
    }
    w.push(FieldKind::Bool, "outputs-stale flag", 0);
    w.array(nvars, FieldKind::Finite, "values");
    w.array(nu, FieldKind::Bool, "input-derivative flags");
    // The exponential integrator's kept linearization: a flag, then (if 1) the Jacobian
    // block over the states before the pose (K = nx - 3: 5 and 11) and its first step size.
    let kept = b.get(w.off) == Some(&1);
    w.push(FieldKind::Bool, "model: ETDRK4 kept-linearization flag", 0);
    if kept {
        w.array((nx - 3) * (nx - 3), FieldKind::Finite, "model: ETDRK4 kept Jacobian block");
        w.push(FieldKind::Finite, "model: ETDRK4 kept first step size", 0);
    }
    w.array(nx, FieldKind::Finite, "model: continuous states");
    w.push(FieldKind::Finite, "model: RODAS4 rtol", 0);
    w.array(nx, FieldKind::Finite, "model: RODAS4 atol");
    w.push(FieldKind::Positive, "model: RODAS4 h_max", 0);
    w.push(FieldKind::Count, "model: RODAS4 max_steps", 0);
    w.push(FieldKind::Finite, "model: RODAS4 h", 0);
    w.push(FieldKind::Finite, "model: RODAS4 h_first", 0);
    for i in 0..8 {
        w.push(FieldKind::Count, "model: RODAS4 counters", i);
    }
    w.push(FieldKind::Finite, "model: ETDRK4 h", 0);
    w.push(FieldKind::Finite, "model: ETDRK4 h_first", 0);
    for i in 0..8 {
        w.push(FieldKind::Count, "model: ETDRK4 counters", i);
    }
    for i in 0..3 {
        w.push(FieldKind::Count, "model: fallbacks, rest, backoff", i);
    }
    w.array(nu, FieldKind::Finite, "model: input derivatives");
    (w.off == b.len()).then_some(w.fields)
}

/// What lies at byte `off` of a blob of the model `meta`.
fn field_at(b: &[u8], meta: &Meta, off: usize) -> String {
    if off < HEADER_LEN {
        return match off {
            0..=7 => "magic",
            8..=11 => "format version",
            12..=19 => "length",
            _ => "checksum",
        }
        .into();
    }
    match fields(b, meta.info.variables.len(), meta.nx, meta.nu) {
        Some(fs) => match fs.iter().find(|f| (f.off..f.off + f.size()).contains(&off)) {
            Some(f) if f.name == "values" && f.index != usize::MAX => {
                format!("values[{}] ({})", f.index, meta.info.variables[f.index].name)
            }
            Some(f) => format!("{}[{}]", f.name, f.index),
            None => "model identifier or GUID".into(),
        },
        None => "(unknown layout)".into(),
    }
}

fn reseal(b: &mut [u8]) {
    if b.len() >= HEADER_LEN {
        let sum = fnv1a64(&b[HEADER_LEN..]);
        b[20..28].copy_from_slice(&sum.to_le_bytes());
    }
}

// ----- the fuzzer's picture of the instances ------------------------------------------

/// What an open FMU state holds, as far as the calls tell.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Snap {
    state: State,
    time: f64,
    stop: Option<f64>,
}

struct Inst {
    id: usize,
    c: Fmi2Component,
    m: usize,
    kind: i32,
    name: String,
    snap: Snap,
    logging_on: bool,
    log: Vec<bool>,
    /// fmi2SetDebugLogging(fmi2False, 0, NULL) was the last word on logStatusError.
    silenced: bool,
    /// Open FMU states by handle.
    open: Vec<(usize, Snap)>,
    /// Where the instance's current state came from (instantiation, reset, a restored
    /// FMU state and its own origin), for the failure reports.
    origin: String,
    /// The last calls on this instance.
    history: VecDeque<String>,
}

impl Inst {
    fn env(&self) -> usize {
        self.id + 1
    }
}

/// Where a call goes.
#[derive(Clone)]
struct Tgt {
    c: Fmi2Component,
    live: Option<usize>,
    m: usize,
    kind: i32,
    snap: Snap,
    open: Vec<usize>,
    label: String,
    /// The live instance's logger environment, name and enabled categories.
    env: usize,
    name: String,
    log: Vec<bool>,
    silenced: bool,
}

struct Blob {
    bytes: Vec<u8>,
    m: usize,
    kind: i32,
    snap: Snap,
    origin: String,
}

enum Effect {
    Snap(Snap),
    State(State),
    Time(f64),
    Reset,
    Logging {
        on: bool,
        list: Vec<usize>,
    },
    /// A new or overwritten open state (`None`: read what the instance holds), and where
    /// it came from.
    Open(usize, Option<Snap>, String),
    Close(usize),
    Restore(Snap, usize),
    Freed,
}

#[derive(Default)]
struct Outcome {
    status: Option<i32>,
    /// Why the call is clearly invalid (then it must not succeed).
    invalid: Vec<String>,
    /// A call that must succeed, and why.
    must_succeed: Option<String>,
    /// Failed checks of the call's own results: (check, detail).
    problems: Vec<(String, String)>,
    effects: Vec<Effect>,
}

impl Outcome {
    fn invalid_if(&mut self, cond: bool, why: impl Into<String>) {
        if cond {
            self.invalid.push(why.into());
        }
    }
    fn problem(&mut self, check: &str, detail: impl Into<String>) {
        self.problems.push((check.into(), detail.into()));
    }
    fn ok(&self) -> bool {
        matches!(self.status, Some(0 | 1))
    }
    fn refused(&self) -> bool {
        matches!(self.status, Some(2 | 3))
    }
}

struct Failure {
    key: String,
    count: u64,
    text: String,
}

#[derive(Default, Clone, Copy)]
struct Tally {
    calls: u64,
    by_status: [u64; 5],
}

fn fv(v: &[f64]) -> String {
    let mut s = String::from("[");
    for (i, x) in v.iter().take(5).enumerate() {
        if i > 0 {
            s.push_str(", ");
        }
        let _ = write!(s, "{x:e}");
    }
    if v.len() > 5 {
        let _ = write!(s, ", … {} more", v.len() - 5);
    }
    s.push(']');
    s
}

fn uv<T: std::fmt::Display>(v: &[T]) -> String {
    let mut s = String::from("[");
    for (i, x) in v.iter().take(8).enumerate() {
        if i > 0 {
            s.push_str(", ");
        }
        let _ = write!(s, "{x}");
    }
    if v.len() > 8 {
        let _ = write!(s, ", … {} more", v.len() - 8);
    }
    s.push(']');
    s
}

fn arr(null: bool, s: String) -> String {
    if null {
        "NULL".into()
    } else {
        s
    }
}

fn ptr_or_null<T>(null: bool, v: &[T]) -> *const T {
    if null {
        ptr::null()
    } else {
        v.as_ptr()
    }
}

fn mut_or_null<T>(null: bool, v: &mut [T]) -> *mut T {
    if null {
        ptr::null_mut()
    } else {
        v.as_mut_ptr()
    }
}

/// The instance's accepted and rejected integrator steps; `Err` if reading them panicked
/// (their sum overflowed).
fn stats(c: Fmi2Component) -> Option<Result<(u64, u64), String>> {
    // SAFETY: one thread, no call in progress.
    let r = std::panic::catch_unwind(|| unsafe { with_instance(c, Instance::stats) });
    match r {
        Ok(s) => s.map(|s| Ok((s.steps, s.rejected))),
        Err(p) => Some(Err(p
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| p.downcast_ref::<String>().cloned())
            .unwrap_or_default())),
    }
}

struct Fuzzer {
    seed: u64,
    rng: Rng,
    index: u64,
    metas: &'static [Meta],
    insts: Vec<Inst>,
    next_id: usize,
    freed: Vec<usize>,
    freed_states: Vec<usize>,
    seen: BTreeSet<usize>,
    blobs: Vec<Blob>,
    history: VecDeque<String>,
    tally: Vec<Tally>,
    failures: Vec<Failure>,
    compared: u64,
    compared_direct: u64,
    budget_checks: u64,
    most_attempts: (u64, u64),
    resealed_accepted: u64,
    notes: Vec<(String, String)>,
    /// Where each open FMU state came from.
    origins: BTreeMap<usize, String>,
    /// The origin and the last calls of the instance of the call being checked.
    focus: Option<(String, Vec<String>)>,
    /// The FMU's last warning or error message in the call being checked.
    said: String,
    elapsed: Duration,
    slowest: (Duration, String),
}

impl Fuzzer {
    fn new(seed: u64) -> Fuzzer {
        let metas: Vec<Meta> = MODELS.iter().map(|m| Meta::new(m)).collect();
        Fuzzer {
            seed,
            rng: Rng::new(seed),
            index: 0,
            metas: Box::leak(metas.into_boxed_slice()),
            insts: Vec::new(),
            next_id: 0,
            freed: Vec::new(),
            freed_states: Vec::new(),
            seen: BTreeSet::new(),
            blobs: Vec::new(),
            history: VecDeque::new(),
            tally: vec![Tally::default(); Func::ALL.len()],
            failures: Vec::new(),
            compared: 0,
            compared_direct: 0,
            budget_checks: 0,
            most_attempts: (0, 0),
            resealed_accepted: 0,
            notes: Vec::new(),
            origins: BTreeMap::new(),
            focus: None,
            said: String::new(),
            elapsed: Duration::ZERO,
            slowest: (Duration::ZERO, String::new()),
        }
    }

    // ----- choosing the call -----------------------------------------------------------

    fn weight(f: Func) -> f64 {
        use Func::*;
        match f {
            DoStep => 6.0,
            SetReal | GetReal => 4.0,
            GetFmuState | SetFmuState | SerializeFmuState | DeSerializeFmuState => 2.0,
            SetRealInputDerivatives
            | GetRealOutputDerivatives
            | SetContinuousStates
            | GetDerivatives
            | GetDirectionalDerivative => 2.0,
            EnterInitializationMode | ExitInitializationMode | SetupExperiment => 1.5,
            Instantiate => 0.6,
            Reset | Terminate => 0.4,
            FreeInstance => 0.25,
            _ => 1.0,
        }
    }

    fn weighted(&mut self, fs: &[Func]) -> Func {
        let total: f64 = fs.iter().map(|&f| Self::weight(f)).sum();
        let mut r = self.rng.f() * total;
        for &f in fs {
            r -= Self::weight(f);
            if r < 0.0 {
                return f;
            }
        }
        fs[fs.len() - 1]
    }

    fn choose(&mut self) -> (Func, Tgt) {
        if self.insts.is_empty() {
            return (Func::Instantiate, self.nowhere());
        }
        let t = self.target();
        let f = match t.live {
            Some(i) if self.rng.chance(0.4) => {
                let (kind, state) = (fmu_type(self.insts[i].kind), self.insts[i].snap.state);
                let legal: Vec<Func> = Func::ALL
                    .iter()
                    .copied()
                    .filter(|f| *f != Func::Instantiate && f.belongs_to(kind) && f.allowed_in(state))
                    .collect();
                if legal.is_empty() {
                    self.weighted(Func::ALL)
                } else {
                    self.weighted(&legal)
                }
            }
            _ => self.weighted(Func::ALL),
        };
        if f == Func::Instantiate {
            if self.insts.len() >= MAX_LIVE {
                let i = self.rng.below(self.insts.len());
                return (Func::FreeInstance, self.live_target(i));
            }
            return (f, self.nowhere());
        }
        (f, t)
    }

    fn nowhere(&mut self) -> Tgt {
        Tgt {
            c: ptr::null_mut(),
            live: None,
            m: self.rng.below(self.metas.len()),
            kind: self.rng.below(2) as i32,
            snap: Snap { state: State::StartAndEnd, time: 0.0, stop: None },
            open: Vec::new(),
            label: "NULL".into(),
            env: 0,
            name: String::new(),
            log: Vec::new(),
            silenced: false,
        }
    }

    fn live_target(&self, i: usize) -> Tgt {
        let inst = &self.insts[i];
        Tgt {
            c: inst.c,
            live: Some(i),
            m: inst.m,
            kind: inst.kind,
            snap: inst.snap,
            open: inst.open.iter().map(|o| o.0).collect(),
            label: format!(
                "c#{} ({} {}, {})",
                inst.id,
                self.metas[inst.m].info.model_identifier,
                if inst.kind == 0 { "ME" } else { "CS" },
                inst.snap.state.name()
            ),
            env: inst.env(),
            name: inst.name.clone(),
            log: inst.log.clone(),
            silenced: inst.silenced,
        }
    }

    fn target(&mut self) -> Tgt {
        let r = self.rng.f();
        let mut t = self.nowhere();
        if r < 0.03 && !self.freed.is_empty() {
            let h = self.rng.pick(&self.freed);
            t.c = h as Fmi2Component;
            t.label = format!("freed c{h:#x}");
        } else if r < 0.045 {
            // NULL, as made by nowhere().
        } else if r < 0.06 {
            let h = self.bogus_handle();
            t.c = h as Fmi2Component;
            t.label = format!("bogus c{h:#x}");
        } else {
            let i = self.rng.below(self.insts.len());
            return self.live_target(i);
        }
        t
    }

    /// A handle that is no live instance: an FMU state's, or one never handed out.
    fn bogus_handle(&mut self) -> usize {
        let states: Vec<usize> = self
            .insts
            .iter()
            .flat_map(|i| i.open.iter().map(|o| o.0))
            .chain(self.freed_states.iter().copied())
            .collect();
        if !states.is_empty() && self.rng.chance(0.5) {
            return self.rng.pick(&states);
        }
        self.rng.pick(&[0x11, 1 << 60, usize::MAX & !15, 8, usize::MAX])
    }

    /// An FMU-state handle for a call on `t`: (value, description, whether it is an open
    /// state of `t`).
    fn state_arg(&mut self, t: &Tgt, p_own: f64) -> (usize, String, bool) {
        let r = self.rng.f();
        if r < p_own && !t.open.is_empty() {
            let h = self.rng.pick(&t.open);
            return (h, format!("s{h:#x}"), true);
        }
        if r < p_own + (1.0 - p_own) * 0.35 && !self.freed_states.is_empty() {
            let h = self.rng.pick(&self.freed_states);
            return (h, format!("freed s{h:#x}"), false);
        }
        let foreign: Vec<usize> =
            self.insts.iter().filter(|i| Some(i.c) != Some(t.c)).flat_map(|i| i.open.iter().map(|o| o.0)).collect();
        if r < p_own + (1.0 - p_own) * 0.7 && !foreign.is_empty() {
            let h = self.rng.pick(&foreign);
            return (h, format!("another instance's s{h:#x}"), false);
        }
        if self.rng.chance(0.5) {
            return (0, "NULL".into(), false);
        }
        let h = if self.rng.chance(0.5) { t.c as usize } else { self.rng.pick(&[0x11, 1 << 60, usize::MAX & !15]) };
        (h, format!("bogus s{h:#x}"), false)
    }

    // ----- values --------------------------------------------------------------------

    fn typical(&mut self, v: &VarInfo) -> f64 {
        let n = v.name;
        match v.causality {
            // The initial conditions: a motion a car can have (most start at 0, which a
            // relative spread would keep).
            _ if n == "v_init" => self.rng.range(0.0, 40.0),
            _ if n == "x_init" || n == "y_init" => self.rng.range(-100.0, 100.0),
            _ if n == "psi_init" => self.rng.range(-3.0, 3.0),
            _ if n.ends_with("_init") => self.rng.range(-0.1, 0.1),
            Causality::Parameter if v.base == BaseType::Real => v.start.unwrap_or(1.0) * self.rng.range(0.8, 1.25),
            Causality::Parameter => v.start.unwrap_or(1.0),
            Causality::Input if n.starts_with("delta") => self.rng.range(-0.1, 0.1),
            Causality::Input if n.starts_with("tau_drive") => self.rng.range(-2000.0, 2000.0),
            Causality::Input if n.starts_with("tau_brake") => self.rng.range(0.0, 3000.0),
            Causality::Input if n.starts_with("mu") => self.rng.range(0.2, 1.2),
            _ => self.rng.range(-0.1, 0.1),
        }
    }

    fn real_value(&mut self, v: Option<&'static VarInfo>) -> f64 {
        let r = self.rng.f();
        if r < 0.07 {
            return self.rng.pick(&SPECIAL);
        }
        let Some(v) = v else { return self.rng.range(-10.0, 10.0) };
        if r < 0.12 {
            let lo = v.min.unwrap_or(-1e7);
            let hi = v.max.unwrap_or(1e7);
            let eps = |x: f64| 1e-9 * x.abs().max(1.0);
            return self.rng.pick(&[lo, hi, lo - eps(lo), hi + eps(hi), v.start.unwrap_or(0.0)]);
        }
        if r < 0.2 {
            if let (Some(lo), Some(hi)) = (v.min, v.max) {
                return self.rng.range(lo, hi);
            }
        }
        self.typical(v)
    }

    /// `n` value references: mostly from `valid`, sometimes from `near` (valid elsewhere),
    /// sometimes unknown to the model.
    fn vrs(&mut self, valid: &[u32], near: &[u32], n: usize, p_valid: f64) -> Vec<u32> {
        (0..n)
            .map(|_| {
                let r = self.rng.f();
                if r < p_valid && !valid.is_empty() {
                    self.rng.pick(valid)
                } else if r < p_valid + (1.0 - p_valid) * 0.6 && !near.is_empty() {
                    self.rng.pick(near)
                } else {
                    {
                        let random = self.rng.u64() as u32;
                        self.rng.pick(&[u32::MAX, 1000, 500, 150, 64, 0x8000_0000, random])
                    }
                }
            })
            .collect()
    }

    // ----- snapshots of an instance ------------------------------------------------------

    /// The serialized FMU state of `c` through the FMI calls, or from the instance itself
    /// where they refuse (a state not serializable in the instance's state).
    fn snapshot(&mut self, c: Fmi2Component) -> Option<(Vec<u8>, bool)> {
        // SAFETY: one thread; every buffer is as long as the size passed.
        unsafe {
            let mut s: Fmi2FmuState = ptr::null_mut();
            if fmi2GetFMUstate(c, &mut s) == 0 {
                let mut n = 0usize;
                let mut bytes = Vec::new();
                let ok = fmi2SerializedFMUstateSize(c, s, &mut n) == 0 && {
                    bytes = vec![0u8; n];
                    fmi2SerializeFMUstate(c, s, bytes.as_mut_ptr() as *mut Fmi2Byte, n) == 0
                };
                fmi2FreeFMUstate(c, &mut s);
                if ok {
                    return Some((bytes, false));
                }
            }
            with_instance(c, |i| i.get_fmu_state().serialize()).map(|b| (b, true))
        }
    }

    /// What the instance holds: (state, time, stopTime, open states).
    fn actual(c: Fmi2Component) -> Option<(Snap, Vec<(usize, Snap)>)> {
        // SAFETY: one thread, no call in progress.
        unsafe {
            with_instance(c, |i| {
                let s = i.get_fmu_state();
                let open = i
                    .open_states
                    .iter()
                    .map(|(h, o)| (*h, Snap { state: o.state, time: o.time, stop: o.stop_time }))
                    .collect();
                (Snap { state: i.state, time: i.time(), stop: s.stop_time }, open)
            })
        }
    }

    // ----- one call ------------------------------------------------------------------

    fn ffi<R>(&mut self, desc: &str, call: impl FnOnce() -> R) -> R {
        take_log();
        let index = self.index;
        CURRENT.with(|c| {
            let mut c = c.borrow_mut();
            c.clear();
            let _ = write!(c, "call #{index} {desc}");
        });
        let t0 = Instant::now();
        let r = call();
        self.elapsed = t0.elapsed();
        CURRENT.with(|c| c.borrow_mut().clear());
        r
    }

    fn one(&mut self) {
        let (f, t) = self.choose();
        let before = match t.live {
            Some(_) if f != Func::FreeInstance => self.snapshot(t.c),
            _ => None,
        };
        let (desc, mut out) = self.exec(f, &t);
        let log = take_log();
        let fi = Func::ALL.iter().position(|g| *g == f).unwrap();
        self.tally[fi].calls += 1;
        if let Some(s) = out.status {
            if let Some(slot) = self.tally[fi].by_status.get_mut(s as usize) {
                *slot += 1;
            }
        }
        if self.elapsed > self.slowest.0 {
            self.slowest = (self.elapsed, format!("#{} {desc} -> {}", self.index, status_name(out.status)));
        }
        self.focus = self
            .insts
            .iter()
            .find(|x| x.c == t.c && !x.c.is_null())
            .map(|x| (x.origin.clone(), x.history.iter().cloned().collect()));
        self.check(f, &t, &desc, &mut out, before, &log);
        let mut line = format!("#{} {desc} -> {}", self.index, status_name(out.status));
        if let Some(m) = log.msgs.iter().rev().find(|m| m.status >= 2) {
            let _ = write!(line, " \"{}\"", m.text.chars().take(160).collect::<String>());
        }
        if let Some(inst) = self.insts.iter_mut().find(|x| x.c == t.c && !x.c.is_null()) {
            if inst.history.len() == HISTORY {
                inst.history.pop_front();
            }
            inst.history.push_back(line.clone());
        }
        if self.history.len() == HISTORY / 2 {
            self.history.pop_front();
        }
        self.history.push_back(line);
        self.index += 1;
    }

    fn fail(&mut self, check: &str, f: Func, desc: &str, status: Option<i32>, detail: &str) {
        let key = format!("{check} [{}]", f.name());
        if let Some(x) = self.failures.iter_mut().find(|x| x.key == key) {
            x.count += 1;
            return;
        }
        if self.failures.len() >= MAX_FAILURES {
            return;
        }
        let mut text = format!("{key}: call #{} {desc} -> {}: {detail}\n", self.index, status_name(status));
        if !self.said.is_empty() {
            let _ = writeln!(text, "  the FMU said: {}", self.said);
        }
        if let Some((origin, history)) = &self.focus {
            let _ = writeln!(text, "  the instance's state: {origin}\n  its last calls before it:");
            for h in history {
                let _ = writeln!(text, "    {h}");
            }
        }
        let _ = writeln!(text, "  the last calls before it (all instances):");
        for h in &self.history {
            let _ = writeln!(text, "    {h}");
        }
        self.failures.push(Failure { key, count: 1, text });
    }

    fn note(&mut self, key: &str, text: String) {
        if !self.notes.iter().any(|n| n.0 == key) {
            self.notes.push((key.into(), format!("call #{}: {text}", self.index)));
        }
    }

    fn check(&mut self, f: Func, t: &Tgt, desc: &str, out: &mut Outcome, before: Option<(Vec<u8>, bool)>, log: &Log) {
        let status = out.status;
        self.said = log.msgs.iter().rev().find(|m| m.status >= 1).map(|m| m.text.clone()).unwrap_or_default();
        for (check, detail) in std::mem::take(&mut out.problems) {
            self.fail(&check, f, desc, status, &detail);
        }
        match status {
            Some(4) => {
                let why = log.msgs.iter().find(|m| m.status == 4).map(|m| m.text.clone()).unwrap_or_default();
                self.fail("fmi2Fatal (a panic inside the FMU)", f, desc, status, &why);
            }
            Some(s) if !(0..=3).contains(&s) => self.fail("status outside fmi2OK..fmi2Error", f, desc, status, ""),
            _ => {}
        }
        if out.ok() && !out.invalid.is_empty() {
            let why = out.invalid.join("; ");
            self.fail("clearly invalid call accepted", f, desc, status, &why);
        }
        if let Some(why) = out.must_succeed.clone() {
            if !out.ok() {
                self.fail(&why, f, desc, status, "refused (the FMU's message below)");
            }
        }
        for b in &log.bad {
            self.fail("logger called wrongly", f, desc, status, b);
        }
        if t.live.is_some() {
            let (env, name, meta, shadow_log) = (t.env, &t.name, &self.metas[t.m], &t.log);
            for m in &log.msgs {
                if m.env != env || m.name != *name {
                    let d = format!(
                        "message {:?} came with env {} and instanceName {:?}, expected {env} and {name:?}",
                        m.text, m.env, m.name
                    );
                    self.fail("log message for another instance", f, desc, status, &d);
                }
                if let Some(k) = meta.category(&m.category) {
                    if !shadow_log[k] {
                        let d = format!("category {} is switched off, message {:?}", m.category, m.text);
                        self.fail("log message in a disabled category", f, desc, status, &d);
                    }
                }
            }
            let error_logging = meta.category("logStatusError").is_none_or(|k| shadow_log[k]);
            if status == Some(3) && error_logging && !log.msgs.iter().any(|m| m.status == 3) {
                if t.silenced {
                    // One cause for every function: reported once.
                    let d = "the host's last fmi2SetDebugLogging was (fmi2False, 0, NULL), which switches debug logging off, as \
                             fmi2Instantiate with loggingOn = fmi2False does, and that keeps the error messages";
                    self.fail(
                        "fmi2Error without a log message after fmi2SetDebugLogging(c, fmi2False, 0, NULL)",
                        Func::SetDebugLogging,
                        desc,
                        status,
                        d,
                    );
                } else {
                    self.fail(
                        "fmi2Error without a log message",
                        f,
                        desc,
                        status,
                        "logStatusError is on (the host did not switch it off by name)",
                    );
                }
            }
        }
        if out.ok() {
            for e in std::mem::take(&mut out.effects) {
                self.apply(t, e);
            }
        } else {
            // An instantiation that failed hands nothing out; nothing else takes effect.
            out.effects.clear();
        }
        if let (Some(_), true, Some((before, direct_before))) = (t.live, out.refused(), before) {
            if let Some((after, direct_after)) = self.snapshot(t.c) {
                if direct_before || direct_after {
                    self.compared_direct += 1;
                } else {
                    self.compared += 1;
                }
                if after != before && direct_before == direct_after {
                    let meta = &self.metas[t.m];
                    // The first difference past the header (whose checksum differs with it).
                    let first =
                        |from: usize| before.iter().zip(&after).skip(from).position(|(a, b)| a != b).map(|k| k + from);
                    let d = match first(HEADER_LEN).or_else(|| first(0)) {
                        Some(k) => format!("byte {k} ({}) of the serialized state changed", field_at(&before, meta, k)),
                        None => format!("the serialized state changed length {} -> {}", before.len(), after.len()),
                    };
                    self.fail("refused call changed the instance", f, desc, status, &d);
                }
            }
        }
        self.verify(f, t, desc, status);
    }

    /// The instance's state, time, stopTime and open states against the calls' effects.
    fn verify(&mut self, f: Func, t: &Tgt, desc: &str, status: Option<i32>) {
        // After fmi2Fatal (reported) the instance is fatal: follow it.
        let fatal = status == Some(4);
        let Some(i) = self.insts.iter().position(|x| x.c == t.c) else { return };
        let Some((snap, open)) = Self::actual(t.c) else {
            self.fail("instance vanished", f, desc, status, "the handle is no longer live");
            self.insts.remove(i);
            return;
        };
        let inst = &mut self.insts[i];
        let mut expected = inst.open.clone();
        expected.sort_by_key(|o| o.0);
        let same_time = |a: f64, b: f64| a == b || (a.is_nan() && b.is_nan());
        let same = |a: &Snap, b: &Snap| {
            a.state == b.state && same_time(a.time, b.time) && a.stop.map(f64::to_bits) == b.stop.map(f64::to_bits)
        };
        let mut detail = String::new();
        if !same(&snap, &inst.snap) {
            detail = format!("the instance is {:?}, the calls made it {:?}", snap, inst.snap);
        } else if expected.len() != open.len()
            || expected.iter().zip(&open).any(|(a, b)| a.0 != b.0 || !same(&a.1, &b.1))
        {
            detail = format!("the open FMU states are {open:?}, the calls made them {expected:?}");
        }
        inst.snap = snap;
        inst.open = open;
        if !detail.is_empty() && !fatal {
            self.fail("instance differs from what the calls did", f, desc, status, &detail);
        }
    }

    fn apply(&mut self, t: &Tgt, e: Effect) {
        let Some(i) = self.insts.iter().position(|x| x.c == t.c) else { return };
        let (metas, index) = (self.metas, self.index);
        let inst = &mut self.insts[i];
        match e {
            Effect::Snap(s) => inst.snap = s,
            Effect::State(s) => inst.snap.state = s,
            Effect::Time(time) => inst.snap.time = time,
            Effect::Reset => {
                inst.snap = Snap { state: State::Instantiated, time: 0.0, stop: None };
                inst.origin = format!("reset at #{index}");
                let cats = metas[inst.m].info.log_categories;
                inst.log =
                    cats.iter().map(|c| inst.logging_on || matches!(*c, "logStatusError" | "logStatusFatal")).collect();
                inst.silenced = false;
            }
            Effect::Logging { on, list } => {
                let cats = metas[inst.m].info.log_categories;
                let error = metas[inst.m].category("logStatusError");
                if list.is_empty() {
                    inst.silenced = !on;
                } else if error.is_some_and(|k| list.contains(&k)) {
                    inst.silenced = false;
                }
                if list.is_empty() {
                    // Debug logging on or off as fmi2Instantiate's loggingOn sets it: off
                    // keeps the error and fatal messages.
                    for (k, c) in cats.iter().enumerate() {
                        inst.log[k] = on || matches!(*c, "logStatusError" | "logStatusFatal");
                    }
                } else {
                    for k in list {
                        inst.log[k] = on;
                    }
                }
            }
            Effect::Open(h, snap, origin) => {
                self.origins.insert(h, origin.chars().take(600).collect());
                let snap =
                    snap.or_else(|| Self::actual(inst.c).and_then(|(_, o)| o.iter().find(|o| o.0 == h).map(|o| o.1)));
                if let Some(snap) = snap {
                    match inst.open.iter_mut().find(|o| o.0 == h) {
                        Some(o) => o.1 = snap,
                        None => inst.open.push((h, snap)),
                    }
                }
            }
            Effect::Close(h) => {
                inst.open.retain(|o| o.0 != h);
                self.origins.remove(&h);
                self.freed_states.push(h);
            }
            Effect::Restore(s, h) => {
                inst.snap = s;
                let from = self.origins.get(&h).map_or("?", String::as_str);
                inst.origin = format!("restored at #{index} from s{h:#x}, {from}").chars().take(600).collect();
            }
            Effect::Freed => {
                let inst = self.insts.remove(i);
                self.freed.push(inst.c as usize);
                for &(h, _) in &inst.open {
                    self.origins.remove(&h);
                    self.freed_states.push(h);
                }
            }
        }
        for list in [&mut self.freed, &mut self.freed_states] {
            if list.len() > 64 {
                list.drain(..list.len() - 64);
            }
        }
    }

    // ----- the calls ---------------------------------------------------------------------

    fn exec(&mut self, f: Func, t: &Tgt) -> (String, Outcome) {
        let mut o = Outcome::default();
        let c = t.c;
        let meta: &'static Meta = &self.metas[t.m];
        if f != Func::Instantiate && !matches!(f, Func::GetTypesPlatform | Func::GetVersion) {
            match t.live {
                Some(_) => {
                    let legal = f.belongs_to(fmu_type(t.kind)) && f.allowed_in(t.snap.state);
                    o.invalid_if(
                        !legal,
                        format!(
                            "illegal call sequence: {} in state {} of a {} instance",
                            f.name(),
                            t.snap.state.name(),
                            if t.kind == 0 { "model-exchange" } else { "co-simulation" }
                        ),
                    );
                }
                None => o.invalid.push(format!("{} is not a live instance", t.label)),
            }
        }
        let l = &t.label;
        let desc;
        // SAFETY, for every call below: one thread; every pointer is NULL or points to as
        // many elements as the count passed with it, alive for the call.
        unsafe {
            match f {
                Func::GetTypesPlatform | Func::GetVersion => {
                    let (p, want) = if f == Func::GetTypesPlatform {
                        desc = "fmi2GetTypesPlatform()".to_string();
                        (self.ffi(&desc, || fmi2GetTypesPlatform()), "default")
                    } else {
                        desc = "fmi2GetVersion()".to_string();
                        (self.ffi(&desc, || fmi2GetVersion()), "2.0")
                    };
                    let got = (!p.is_null()).then(|| CStr::from_ptr(p).to_string_lossy().into_owned());
                    if got.as_deref() != Some(want) {
                        o.problem("wrong constant string", format!("{got:?}, expected {want:?}"));
                    }
                }
                Func::Instantiate => desc = self.instantiate(&mut o),
                Func::FreeInstance => {
                    desc = format!("fmi2FreeInstance({l})");
                    self.ffi(&desc, || fmi2FreeInstance(c));
                    if t.live.is_some() {
                        // No status to wait for: the effect applies now.
                        o.status = None;
                        self.apply(t, Effect::Freed);
                        if with_instance(c, |_| ()).is_some() {
                            o.problem("fmi2FreeInstance left the instance live", "");
                        }
                    }
                    o.invalid.clear();
                }
                Func::SetDebugLogging => {
                    let on = self.rng.pick(&[0, 1, 1, 2]);
                    let n = if self.rng.chance(0.35) { 0 } else { 1 + self.rng.below(4) };
                    let cats = meta.info.log_categories;
                    let names: Vec<Option<CString>> = (0..n)
                        .map(|_| {
                            let r = self.rng.f();
                            if r < 0.85 {
                                Some(CString::new(self.rng.pick(cats)).unwrap())
                            } else if r < 0.95 {
                                Some(
                                    CString::new(self.rng.pick(&[
                                        "logAll",
                                        "",
                                        "logstatuserror",
                                        "logEvents",
                                        "logStatusError ",
                                    ]))
                                    .unwrap(),
                                )
                            } else {
                                None
                            }
                        })
                        .collect();
                    let ptrs: Vec<*const c_char> =
                        names.iter().map(|s| s.as_ref().map_or(ptr::null(), |s| s.as_ptr())).collect();
                    let null = self.rng.chance(0.04);
                    desc = format!(
                        "fmi2SetDebugLogging({l}, loggingOn={on}, n={n}, categories={})",
                        arr(
                            null,
                            format!(
                                "{:?}",
                                names
                                    .iter()
                                    .map(|s| s.as_ref().map(|s| s.to_string_lossy().into_owned()))
                                    .collect::<Vec<_>>()
                            )
                        )
                    );
                    o.invalid_if(null && n > 0, "categories is NULL with n > 0");
                    o.invalid_if(!null && names.iter().any(Option::is_none), "a category is NULL");
                    let list: Vec<usize> =
                        names.iter().flatten().filter_map(|s| meta.category(&s.to_string_lossy())).collect();
                    o.invalid_if(!null && list.len() < names.iter().flatten().count(), "an unknown log category");
                    o.status = Some(self.ffi(&desc, || fmi2SetDebugLogging(c, on, n, ptr_or_null(null, &ptrs))));
                    o.effects.push(Effect::Logging { on: on != 0, list });
                }
                Func::SetupExperiment => {
                    let tol_def = self.rng.pick(&[0, 1, 1, 1, 2]);
                    let tol = if self.rng.chance(0.8) {
                        self.rng.log_uniform(1e-9, 1e-3)
                    } else {
                        self.rng.pick(&[0.0, -1e-6, 1.0, 2.0, 1e-300, f64::NAN, f64::INFINITY, 0.5])
                    };
                    let start = if self.rng.chance(0.7) {
                        0.0
                    } else if self.rng.chance(0.7) {
                        self.rng.range(-100.0, 1000.0)
                    } else {
                        self.rng.pick(&[1e7, 1e9, 1e15, -1e9, f64::NAN, f64::INFINITY, f64::NEG_INFINITY])
                    };
                    let stop_def = self.rng.pick(&[0, 0, 1]);
                    let stop = if self.rng.chance(0.85) {
                        start + self.rng.log_uniform(1e-3, 1e3)
                    } else {
                        self.rng.pick(&[start, start - 1.0, f64::NAN, f64::INFINITY, f64::NEG_INFINITY])
                    };
                    desc = format!(
                        "fmi2SetupExperiment({l}, toleranceDefined={tol_def}, tolerance={tol:e}, startTime={start:e}, stopTimeDefined={stop_def}, stopTime={stop:e})"
                    );
                    o.invalid_if(
                        tol_def != 0 && !(tol > 0.0 && tol.is_finite()),
                        "tolerance is not a finite number > 0",
                    );
                    o.invalid_if(!start.is_finite(), "startTime is not finite");
                    o.invalid_if(stop_def != 0 && !(stop >= start), "stopTime is NaN or before startTime");
                    o.status = Some(self.ffi(&desc, || fmi2SetupExperiment(c, tol_def, tol, start, stop_def, stop)));
                    let stop = (stop_def != 0).then_some(stop);
                    o.effects.push(Effect::Snap(Snap { state: t.snap.state, time: start, stop }));
                }
                Func::EnterInitializationMode => {
                    desc = format!("fmi2EnterInitializationMode({l})");
                    o.status = Some(self.ffi(&desc, || fmi2EnterInitializationMode(c)));
                    o.effects.push(Effect::State(State::InitializationMode));
                }
                Func::ExitInitializationMode => {
                    desc = format!("fmi2ExitInitializationMode({l})");
                    o.status = Some(self.ffi(&desc, || fmi2ExitInitializationMode(c)));
                    o.effects.push(Effect::State(if t.kind == 0 { State::EventMode } else { State::StepComplete }));
                }
                Func::Terminate => {
                    desc = format!("fmi2Terminate({l})");
                    o.status = Some(self.ffi(&desc, || fmi2Terminate(c)));
                    o.effects.push(Effect::State(State::Terminated));
                }
                Func::Reset => {
                    desc = format!("fmi2Reset({l})");
                    o.status = Some(self.ffi(&desc, || fmi2Reset(c)));
                    o.effects.push(Effect::Reset);
                }
                Func::GetReal | Func::GetInteger | Func::GetBoolean | Func::GetString => desc = self.get(f, t, &mut o),
                Func::SetReal | Func::SetInteger | Func::SetBoolean | Func::SetString => desc = self.set(f, t, &mut o),
                Func::GetFmuState => {
                    let null = self.rng.chance(0.04);
                    let (init, what, own) =
                        if self.rng.chance(0.6) { (0, "NULL".to_string(), false) } else { self.state_arg(t, 0.5) };
                    let mut s = init as Fmi2FmuState;
                    desc =
                        format!("fmi2GetFMUstate({l}, {})", if null { "NULL".to_string() } else { format!("&{what}") });
                    o.invalid_if(null, "FMUstate is NULL");
                    o.invalid_if(init != 0 && !own, "*FMUstate is not an open state of this instance");
                    let p: *mut Fmi2FmuState = if null { ptr::null_mut() } else { &mut s };
                    o.status = Some(self.ffi(&desc, || fmi2GetFMUstate(c, p)));
                    let h = s as usize;
                    if o.ok() && !null {
                        if init == 0 {
                            if h == 0 || !self.seen.insert(h) {
                                o.problem("FMU-state handle not fresh", format!("fmi2GetFMUstate returned {h:#x}"));
                            }
                        } else if h != init {
                            o.problem("FMU state not overwritten in place", format!("{init:#x} became {h:#x}"));
                        }
                        let from = t.live.map_or(String::new(), |i| self.insts[i].origin.clone());
                        o.effects.push(Effect::Open(
                            h,
                            Some(t.snap),
                            format!("taken at #{} from {}, whose state was {from}", self.index, t.label),
                        ));
                    } else if h != init {
                        o.problem("refused call wrote its output", format!("*FMUstate {init:#x} became {h:#x}"));
                    }
                }
                Func::SetFmuState => {
                    let (h, what, own) = self.state_arg(t, 0.75);
                    desc = format!("fmi2SetFMUstate({l}, {what})");
                    o.invalid_if(!own, "FMUstate is not an open state of this instance");
                    o.status = Some(self.ffi(&desc, || fmi2SetFMUstate(c, h as Fmi2FmuState)));
                    if let Some(i) = t.live {
                        if let Some(snap) = self.insts[i].open.iter().find(|x| x.0 == h).map(|x| x.1) {
                            o.effects.push(Effect::Restore(snap, h));
                        }
                    }
                }
                Func::FreeFmuState => {
                    let null = self.rng.chance(0.04);
                    let (init, what, own) =
                        if self.rng.chance(0.15) { (0, "NULL".into(), false) } else { self.state_arg(t, 0.7) };
                    let mut s = init as Fmi2FmuState;
                    desc = format!(
                        "fmi2FreeFMUstate({l}, {})",
                        if null { "NULL".to_string() } else { format!("&{what}") }
                    );
                    o.invalid_if(null, "FMUstate is NULL");
                    o.invalid_if(init != 0 && !own, "*FMUstate is not an open state of this instance");
                    let p: *mut Fmi2FmuState = if null { ptr::null_mut() } else { &mut s };
                    o.status = Some(self.ffi(&desc, || fmi2FreeFMUstate(c, p)));
                    if o.ok() && init != 0 {
                        if !s.is_null() {
                            o.problem("freed FMU state not set to NULL", format!("*FMUstate = {:#x}", s as usize));
                        }
                        o.effects.push(Effect::Close(init));
                    } else if !o.ok() && s as usize != init {
                        o.problem(
                            "refused call wrote its output",
                            format!("*FMUstate {init:#x} became {:#x}", s as usize),
                        );
                    }
                }
                Func::SerializedFmuStateSize => {
                    let (h, what, own) = self.state_arg(t, 0.8);
                    let null = self.rng.chance(0.04);
                    let mut n = usize::MAX;
                    desc = format!("fmi2SerializedFMUstateSize({l}, {what}, {})", if null { "NULL" } else { "&size" });
                    o.invalid_if(!own, "FMUstate is not an open state of this instance");
                    o.invalid_if(null, "size is NULL");
                    let p: *mut usize = if null { ptr::null_mut() } else { &mut n };
                    o.status = Some(self.ffi(&desc, || fmi2SerializedFMUstateSize(c, h as Fmi2FmuState, p)));
                    if o.ok() && !(HEADER_LEN..1 << 20).contains(&n) {
                        o.problem("implausible serialized size", format!("{n}"));
                    }
                    if !o.ok() && n != usize::MAX {
                        o.problem("refused call wrote its output", format!("size = {n}"));
                    }
                }
                Func::SerializeFmuState => desc = self.serialize(t, &mut o),
                Func::DeSerializeFmuState => desc = self.deserialize(t, &mut o),
                Func::GetDirectionalDerivative => desc = self.directional(t, &mut o),
                Func::EnterEventMode => {
                    desc = format!("fmi2EnterEventMode({l})");
                    o.status = Some(self.ffi(&desc, || fmi2EnterEventMode(c)));
                    o.effects.push(Effect::State(State::EventMode));
                }
                Func::NewDiscreteStates => {
                    let null = self.rng.chance(0.05);
                    let mut info =
                        Fmi2EventInfo { new_discrete_states_needed: 7, terminate_simulation: 7, ..Default::default() };
                    desc = format!("fmi2NewDiscreteStates({l}, {})", if null { "NULL" } else { "&eventInfo" });
                    o.invalid_if(null, "eventInfo is NULL");
                    let p: *mut Fmi2EventInfo = if null { ptr::null_mut() } else { &mut info };
                    o.status = Some(self.ffi(&desc, || fmi2NewDiscreteStates(c, p)));
                    if o.ok() && !null && (info.new_discrete_states_needed > 1 || info.terminate_simulation > 1) {
                        o.problem("fmi2EventInfo not written", format!("{info:?}"));
                    }
                }
                Func::EnterContinuousTimeMode => {
                    desc = format!("fmi2EnterContinuousTimeMode({l})");
                    o.status = Some(self.ffi(&desc, || fmi2EnterContinuousTimeMode(c)));
                    o.effects.push(Effect::State(State::ContinuousTimeMode));
                }
                Func::CompletedIntegratorStep => {
                    let (ne, nt) = (self.rng.chance(0.05), self.rng.chance(0.05));
                    let prior = self.rng.pick(&[0, 1]);
                    let (mut e, mut term) = (7, 7);
                    desc = format!(
                        "fmi2CompletedIntegratorStep({l}, {prior}, {}, {})",
                        if ne { "NULL" } else { "&enterEventMode" },
                        if nt { "NULL" } else { "&terminateSimulation" }
                    );
                    o.invalid_if(ne || nt, "an output pointer is NULL");
                    let pe: *mut Fmi2Boolean = if ne { ptr::null_mut() } else { &mut e };
                    let pt: *mut Fmi2Boolean = if nt { ptr::null_mut() } else { &mut term };
                    o.status = Some(self.ffi(&desc, || fmi2CompletedIntegratorStep(c, prior, pe, pt)));
                    if o.ok() && !(matches!(e, 0 | 1) && matches!(term, 0 | 1)) {
                        o.problem("outputs not written", format!("enterEventMode = {e}, terminateSimulation = {term}"));
                    }
                }
                Func::SetTime => {
                    let now = t.snap.time;
                    let time = match self.rng.below(10) {
                        0..=6 => now + self.rng.range(0.0, 0.01),
                        7 => now,
                        8 => now - self.rng.range(0.0, 1.0),
                        _ => self.rng.pick(&[f64::NAN, f64::INFINITY, f64::NEG_INFINITY, 1e300, -1e300]),
                    };
                    desc = format!("fmi2SetTime({l}, {time:e})");
                    o.invalid_if(!time.is_finite(), "time is not finite");
                    o.status = Some(self.ffi(&desc, || fmi2SetTime(c, time)));
                    o.effects.push(Effect::Time(time));
                }
                Func::SetContinuousStates => {
                    let nx = self.nx(meta);
                    let mut x = vec![0.0; nx];
                    // SAFETY: one thread, no call in progress.
                    let now: Option<Vec<f64>> = with_instance(c, |i| {
                        let mut s = vec![0.0; meta.nx];
                        i.get_fmu_state().model.states(&mut s);
                        s
                    });
                    // Mostly near the current state; sometimes anywhere in the state's
                    // declared range (or beyond, where it has none), rarely special.
                    let wide = self.rng.chance(0.1);
                    for (k, xk) in x.iter_mut().enumerate() {
                        let base = now.as_ref().and_then(|n| n.get(k).copied()).unwrap_or(0.0);
                        let var = meta.states.get(k).and_then(|&r| meta.var(BaseType::Real, r));
                        let (lo, hi) =
                            (var.and_then(|v| v.min).unwrap_or(-200.0), var.and_then(|v| v.max).unwrap_or(200.0));
                        let r = self.rng.f();
                        *xk = if wide && r < 0.6 {
                            self.rng.range(lo, hi)
                        } else if r < 0.93 {
                            base * (1.0 + self.rng.range(-0.01, 0.01)) + self.rng.range(-0.01, 0.01)
                        } else if r < 0.98 {
                            self.rng.range(-200.0, 200.0)
                        } else {
                            self.rng.pick(&SPECIAL)
                        };
                    }
                    let null = self.rng.chance(0.04);
                    desc = format!("fmi2SetContinuousStates({l}, x={}, nx={nx})", arr(null, fv(&x)));
                    o.invalid_if(null && nx > 0, "x is NULL with nx > 0");
                    o.invalid_if(nx != meta.nx, format!("nx = {nx}, the model has {}", meta.nx));
                    o.invalid_if(!null && x.iter().any(|v| !v.is_finite()), "a state is not finite");
                    o.status = Some(self.ffi(&desc, || fmi2SetContinuousStates(c, ptr_or_null(null, &x), nx)));
                }
                Func::GetDerivatives | Func::GetContinuousStates | Func::GetNominalsOfContinuousStates => {
                    let nx = self.nx(meta);
                    let null = self.rng.chance(0.04);
                    let mut x = vec![f64::from_bits(SENTINEL); nx];
                    desc = format!("{}({l}, {}, nx={nx})", f.name(), if null { "NULL" } else { "buffer" });
                    o.invalid_if(null && nx > 0, "the output array is NULL with nx > 0");
                    o.invalid_if(nx != meta.nx, format!("nx = {nx}, the model has {}", meta.nx));
                    let p = mut_or_null(null, &mut x);
                    o.status = Some(self.ffi(&desc, || match f {
                        Func::GetDerivatives => fmi2GetDerivatives(c, p, nx),
                        Func::GetContinuousStates => fmi2GetContinuousStates(c, p, nx),
                        _ => fmi2GetNominalsOfContinuousStates(c, p, nx),
                    }));
                    Self::check_out(&mut o, &x);
                }
                Func::GetEventIndicators => {
                    let ni = if self.rng.chance(0.7) { 0 } else { 1 + self.rng.below(3) };
                    let null = self.rng.chance(0.2);
                    let mut z = vec![f64::from_bits(SENTINEL); ni];
                    desc = format!("fmi2GetEventIndicators({l}, {}, ni={ni})", if null { "NULL" } else { "buffer" });
                    o.invalid_if(ni > 0, format!("ni = {ni}, the model has no event indicators"));
                    o.status = Some(self.ffi(&desc, || fmi2GetEventIndicators(c, mut_or_null(null, &mut z), ni)));
                }
                Func::SetRealInputDerivatives => desc = self.input_derivatives(t, &mut o),
                Func::GetRealOutputDerivatives => desc = self.output_derivatives(t, &mut o),
                Func::DoStep => desc = self.do_step(t, &mut o),
                Func::CancelStep => {
                    desc = format!("fmi2CancelStep({l})");
                    o.status = Some(self.ffi(&desc, || fmi2CancelStep(c)));
                }
                Func::GetStatus
                | Func::GetRealStatus
                | Func::GetIntegerStatus
                | Func::GetBooleanStatus
                | Func::GetStringStatus => {
                    let kind: c_int = if self.rng.chance(0.8) {
                        self.rng.below(4) as c_int
                    } else {
                        self.rng.pick(&[4, 5, -1, c_int::MIN, c_int::MAX])
                    };
                    let null = self.rng.chance(0.05);
                    desc = format!("{}({l}, kind={kind}, {})", f.name(), if null { "NULL" } else { "&value" });
                    o.invalid_if(!(0..=3).contains(&kind), format!("status kind {kind} is not an fmi2StatusKind"));
                    o.invalid_if(null, "value is NULL");
                    let (mut st, mut re, mut int, mut b, mut s) =
                        (SENTINEL_I32, f64::from_bits(SENTINEL), SENTINEL_I32, SENTINEL_I32, 0x13 as Fmi2String);
                    o.status = Some(self.ffi(&desc, || match f {
                        Func::GetStatus => fmi2GetStatus(c, kind, if null { ptr::null_mut() } else { &mut st }),
                        Func::GetRealStatus => fmi2GetRealStatus(c, kind, if null { ptr::null_mut() } else { &mut re }),
                        Func::GetIntegerStatus => {
                            fmi2GetIntegerStatus(c, kind, if null { ptr::null_mut() } else { &mut int })
                        }
                        Func::GetBooleanStatus => {
                            fmi2GetBooleanStatus(c, kind, if null { ptr::null_mut() } else { &mut b })
                        }
                        _ => fmi2GetStringStatus(c, kind, if null { ptr::null_mut() } else { &mut s }),
                    }));
                    if o.ok() {
                        match f {
                            Func::GetRealStatus if !(re.is_finite() && re == t.snap.time) => o.problem(
                                "wrong fmi2LastSuccessfulTime",
                                format!("{re:e}, the time is {:e}", t.snap.time),
                            ),
                            Func::GetBooleanStatus if !matches!(b, 0 | 1) => {
                                o.problem("boolean status not written", format!("{b}"))
                            }
                            _ => {}
                        }
                    } else if re.to_bits() != SENTINEL || b != SENTINEL_I32 || st != SENTINEL_I32 || int != SENTINEL_I32
                    {
                        o.problem("refused call wrote its output", "");
                    }
                }
            }
        }
        (desc, o)
    }

    /// nx: mostly the model's, sometimes off by one, 0, or the other model's.
    fn nx(&mut self, meta: &Meta) -> usize {
        match self.rng.below(20) {
            0 => meta.nx + 1,
            1 => meta.nx - 1,
            2 => 0,
            3 => self.metas[self.rng.below(self.metas.len())].nx,
            _ => meta.nx,
        }
    }

    /// Values a getter wrote: all finite after fmi2OK, untouched after a refusal.
    fn check_out(o: &mut Outcome, v: &[f64]) {
        if o.ok() {
            if let Some(k) = v.iter().position(|x| !x.is_finite()) {
                let what = if v[k].to_bits() == SENTINEL { "not written".to_string() } else { format!("{:e}", v[k]) };
                o.problem(
                    "getter returned fmi2OK with a non-finite value",
                    format!("element {k} of {}: {what}", v.len()),
                );
            }
        } else if v.iter().any(|x| x.to_bits() != SENTINEL) {
            o.problem("refused call wrote its output", fv(v));
        }
    }

    unsafe fn instantiate(&mut self, o: &mut Outcome) -> String {
        let m = self.rng.below(self.metas.len());
        let meta: &'static Meta = &self.metas[m];
        let id = self.next_id;
        self.next_id += 1;
        let name = format!("fuzz#{id}");
        let cname = CString::new(name.clone()).unwrap();
        let long = CString::new("x".repeat(5000)).unwrap();
        let empty = CString::new("").unwrap();
        let (name_p, name_d): (*const c_char, String) = match self.rng.below(100) {
            0..=2 => (ptr::null(), "NULL".into()),
            3 => (empty.as_ptr(), "\"\"".into()),
            4 => (long.as_ptr(), "\"xxx…\" (5000 bytes)".into()),
            _ => (cname.as_ptr(), format!("{name:?}")),
        };
        let kind: c_int =
            if self.rng.chance(0.92) { self.rng.below(2) as c_int } else { self.rng.pick(&[2, -1, 7, c_int::MIN]) };
        let bad_guid = CString::new("{00000000-0000-0000-0000-000000000000}").unwrap();
        let other = CString::new(meta.info.guid.to_uppercase()).unwrap();
        let (guid_p, guid_d): (*const c_char, String) = match self.rng.below(100) {
            0..=2 => (ptr::null(), "NULL".into()),
            3..=4 => (bad_guid.as_ptr(), format!("{bad_guid:?}")),
            5 => (empty.as_ptr(), "\"\"".into()),
            6 => (other.as_ptr(), format!("{other:?}")),
            _ => (meta.guid.as_ptr(), format!("{} GUID", meta.info.model_identifier)),
        };
        let res = CString::new("file:///tmp/fuzz").unwrap();
        let res_p = if self.rng.chance(0.8) { res.as_ptr() } else { ptr::null() };
        let env = id + 1;
        let r = self.rng.below(100);
        let cb = callbacks(env, r >= 3);
        let cb_p: *const Fmi2CallbackFunctions = if r < 2 { ptr::null() } else { &cb };
        let (visible, logging_on) = (self.rng.pick(&[0, 1]), self.rng.pick(&[0, 0, 1]));
        let desc = format!(
            "fmi2Instantiate({name_d}, fmuType={kind}, {guid_d}, resourceLocation={}, functions={}, visible={visible}, loggingOn={logging_on})",
            if res_p.is_null() { "NULL" } else { "\"file:///tmp/fuzz\"" },
            match r {
                0..=1 => "NULL",
                2 => "{logger: NULL}",
                _ => "{logger}",
            }
        );
        let guid_ok = guid_p == meta.guid.as_ptr();
        o.invalid_if(name_p.is_null(), "instanceName is NULL");
        o.invalid_if(!guid_ok, "the GUID is no model's");
        o.invalid_if(!(0..=1).contains(&kind), "fmuType is neither 0 nor 1");
        o.invalid_if(r < 3, "no logger");
        let c = self.ffi(&desc, || fmi2Instantiate(name_p, kind, guid_p, res_p, cb_p, visible, logging_on));
        let log = LOG.with(|l| l.borrow().msgs.iter().filter(|m| m.env == env && m.status == 3).count());
        if !o.invalid.is_empty() {
            if !c.is_null() {
                o.problem(
                    "clearly invalid call accepted",
                    format!("returned {:#x}: {}", c as usize, o.invalid.join("; ")),
                );
                fmi2FreeInstance(c);
            } else if r >= 3 && log == 0 {
                o.problem("refused fmi2Instantiate without a log message", o.invalid.join("; "));
            }
            return desc;
        }
        if c.is_null() {
            let msg = LOG.with(|l| l.borrow().msgs.last().map(|m| m.text.clone()).unwrap_or_default());
            o.problem("valid fmi2Instantiate refused", msg);
            return desc;
        }
        if !self.seen.insert(c as usize) {
            o.problem("instance handle reused", format!("{:#x}", c as usize));
        }
        let on = logging_on != 0;
        let inst = Inst {
            id,
            c,
            m,
            kind,
            name: if name_p == cname.as_ptr() {
                name
            } else if name_p == empty.as_ptr() {
                String::new()
            } else {
                "x".repeat(5000)
            },
            snap: Snap { state: State::Instantiated, time: 0.0, stop: None },
            logging_on: on,
            silenced: false,
            log: meta
                .info
                .log_categories
                .iter()
                .map(|c| on || matches!(*c, "logStatusError" | "logStatusFatal"))
                .collect(),
            open: Vec::new(),
            origin: format!("instantiated at #{}", self.index),
            history: VecDeque::new(),
        };
        self.insts.push(inst);
        desc
    }

    unsafe fn get(&mut self, f: Func, t: &Tgt, o: &mut Outcome) -> String {
        let meta: &'static Meta = &self.metas[t.m];
        let base = match f {
            Func::GetReal => BaseType::Real,
            Func::GetInteger => BaseType::Integer,
            Func::GetBoolean => BaseType::Boolean,
            _ => BaseType::String,
        };
        let n = self.rng.count(meta.reals.len());
        let valid: &[u32] = match base {
            BaseType::Real => &meta.reals,
            BaseType::Integer => &meta.ints,
            _ => &[],
        };
        let vr = self.vrs(valid, &meta.reals, n, 0.9);
        let (null_vr, null_v) = (self.rng.chance(0.03), self.rng.chance(0.03));
        let l = &t.label;
        let desc = format!(
            "{}({l}, vr={}, n={n}, value={})",
            f.name(),
            arr(null_vr, uv(&vr)),
            if null_v { "NULL" } else { "buffer" }
        );
        o.invalid_if(null_vr && n > 0, "vr is NULL with n > 0");
        o.invalid_if(null_v && n > 0, "value is NULL with n > 0");
        if let Some(&bad) = vr.iter().find(|&&r| meta.var(base, r).is_none()) {
            o.invalid.push(format!("value reference {bad} is no {base:?} variable's"));
        }
        let c = t.c;
        let vp = ptr_or_null(null_vr, &vr);
        match base {
            BaseType::Real => {
                let mut v = vec![f64::from_bits(SENTINEL); n];
                o.status = Some(self.ffi(&desc, || fmi2GetReal(c, vp, n, mut_or_null(null_v, &mut v))));
                Self::check_out(o, &v);
            }
            BaseType::Integer | BaseType::Boolean => {
                let mut v = vec![SENTINEL_I32; n];
                let p = mut_or_null(null_v, &mut v);
                o.status = Some(self.ffi(&desc, || {
                    if base == BaseType::Integer {
                        fmi2GetInteger(c, vp, n, p)
                    } else {
                        fmi2GetBoolean(c, vp, n, p)
                    }
                }));
                if o.ok() && v.contains(&SENTINEL_I32) {
                    o.problem("getter returned fmi2OK without writing", uv(&v));
                }
                if !o.ok() && v.iter().any(|&x| x != SENTINEL_I32) {
                    o.problem("refused call wrote its output", uv(&v));
                }
            }
            _ => {
                let mut v: Vec<Fmi2String> = vec![0x13 as Fmi2String; n];
                o.status = Some(self.ffi(&desc, || fmi2GetString(c, vp, n, mut_or_null(null_v, &mut v))));
                if !o.ok() && v.iter().any(|&p| p as usize != 0x13) {
                    o.problem("refused call wrote its output", "");
                }
            }
        }
        desc
    }

    unsafe fn set(&mut self, f: Func, t: &Tgt, o: &mut Outcome) -> String {
        let meta: &'static Meta = &self.metas[t.m];
        let base = match f {
            Func::SetReal => BaseType::Real,
            Func::SetInteger => BaseType::Integer,
            Func::SetBoolean => BaseType::Boolean,
            _ => BaseType::String,
        };
        let n = self.rng.count(meta.reals.len());
        // Mostly inputs, then anything.
        let pool: Vec<u32> =
            if base == BaseType::Real && self.rng.chance(0.6) { meta.inputs.clone() } else { meta.reals.clone() };
        let valid: &[u32] = match base {
            BaseType::Real => &pool,
            BaseType::Integer => &meta.ints,
            _ => &[],
        };
        let vr = self.vrs(valid, &meta.reals, n, 0.93);
        let (null_vr, null_v) = (self.rng.chance(0.03), self.rng.chance(0.03));
        o.invalid_if(null_vr && n > 0, "vr is NULL with n > 0");
        o.invalid_if(null_v && n > 0, "value is NULL with n > 0");
        let vars: Vec<Option<&'static VarInfo>> = vr.iter().map(|&r| meta.var(base, r)).collect();
        if let Some(k) = vars.iter().position(Option::is_none) {
            o.invalid.push(format!("value reference {} is no {base:?} variable's", vr[k]));
        }
        if let Some(v) = vars.iter().flatten().find(|v| !settable(t.snap.state, v)) {
            o.invalid.push(format!(
                "{} ({:?}, {:?}, initial {:?}) cannot be set in state {}",
                v.name,
                v.causality,
                v.variability,
                v.initial,
                t.snap.state.name()
            ));
        }
        let (c, l) = (t.c, &t.label);
        let vp = ptr_or_null(null_vr, &vr);
        match base {
            BaseType::Real => {
                let v: Vec<f64> = vars.iter().map(|&var| self.real_value(var)).collect();
                if !null_v {
                    if let Some(x) = v.iter().find(|x| !x.is_finite()) {
                        o.invalid.push(format!("value {x} is not finite"));
                    }
                    for (var, &x) in vars.iter().zip(&v) {
                        if let Some(var) = var {
                            if var.causality != Causality::Parameter && var.out_of_range(x).is_some() {
                                o.invalid
                                    .push(format!("{} = {x:e} is outside [{:?}, {:?}]", var.name, var.min, var.max));
                            }
                        }
                    }
                }
                let desc =
                    format!("fmi2SetReal({l}, vr={}, n={n}, value={})", arr(null_vr, uv(&vr)), arr(null_v, fv(&v)));
                o.status = Some(self.ffi(&desc, || fmi2SetReal(c, vp, n, ptr_or_null(null_v, &v))));
                desc
            }
            BaseType::Integer | BaseType::Boolean => {
                let v: Vec<i32> = (0..n)
                    .map(|_| {
                        if self.rng.chance(0.85) {
                            1 + self.rng.below(4) as i32
                        } else {
                            self.rng.pick(&[0, -1, 5, 99, i32::MIN, i32::MAX])
                        }
                    })
                    .collect();
                let desc =
                    format!("{}({l}, vr={}, n={n}, value={})", f.name(), arr(null_vr, uv(&vr)), arr(null_v, uv(&v)));
                let p = ptr_or_null(null_v, &v);
                o.status = Some(self.ffi(&desc, || {
                    if base == BaseType::Integer {
                        fmi2SetInteger(c, vp, n, p)
                    } else {
                        fmi2SetBoolean(c, vp, n, p)
                    }
                }));
                desc
            }
            _ => {
                let s = CString::new("fuzz").unwrap();
                let v: Vec<Fmi2String> =
                    (0..n).map(|_| if self.rng.chance(0.8) { s.as_ptr() } else { ptr::null() }).collect();
                let desc = format!(
                    "fmi2SetString({l}, vr={}, n={n}, value={})",
                    arr(null_vr, uv(&vr)),
                    if null_v { "NULL" } else { "strings" }
                );
                o.status = Some(self.ffi(&desc, || fmi2SetString(c, vp, n, ptr_or_null(null_v, &v))));
                desc
            }
        }
    }

    unsafe fn serialize(&mut self, t: &Tgt, o: &mut Outcome) -> String {
        let (h, what, own) = self.state_arg(t, 0.8);
        let c = t.c;
        let mut needed = 256usize;
        if own {
            let mut n = 0usize;
            if fmi2SerializedFMUstateSize(c, h as Fmi2FmuState, &mut n) == 0 {
                needed = n;
            }
        }
        let (size, null) = match self.rng.below(100) {
            0..=64 => (needed, false),
            65..=74 => (needed + 1 + self.rng.below(64), false),
            75..=89 => (self.rng.below(needed), false),
            90..=94 => (0, self.rng.chance(0.5)),
            _ => (needed, true),
        };
        let mut buf = vec![SENTINEL_BYTE; size];
        let desc = format!(
            "fmi2SerializeFMUstate({}, {what}, {}, size={size})",
            t.label,
            if null { "NULL" } else { "buffer" }
        );
        o.invalid_if(!own, "FMUstate is not an open state of this instance");
        o.invalid_if(null && size > 0, "serializedState is NULL with size > 0");
        o.invalid_if(
            own && size < needed,
            format!("size = {size} is below the {needed} bytes fmi2SerializedFMUstateSize gave"),
        );
        let p = mut_or_null(null, &mut buf) as *mut Fmi2Byte;
        o.status = Some(self.ffi(&desc, || fmi2SerializeFMUstate(c, h as Fmi2FmuState, p, size)));
        if o.ok() && !null && size >= needed {
            let blob = buf[..needed].to_vec();
            if blob[..8] != MAGIC[..]
                || blob[8..12] != FORMAT_VERSION.to_le_bytes()
                || blob[12..20] != (needed as u64).to_le_bytes()
            {
                o.problem(
                    "serialized state has a wrong header",
                    format!("{:02x?}", &blob[..HEADER_LEN.min(blob.len())]),
                );
            }
            if buf[needed..].iter().any(|&b| b != SENTINEL_BYTE) {
                o.problem("fmi2SerializeFMUstate wrote past the serialized size", "");
            }
            let snap = t.live.and_then(|i| self.insts[i].open.iter().find(|x| x.0 == h).map(|x| x.1));
            if let Some(snap) = snap {
                let from = self.origins.get(&h).map_or("?", String::as_str);
                let origin = format!("serialized at #{} from s{h:#x}, {from}", self.index).chars().take(600).collect();
                let b = Blob { bytes: blob, m: t.m, kind: t.kind, snap, origin };
                if self.blobs.len() < 24 {
                    self.blobs.push(b);
                } else {
                    let k = self.rng.below(self.blobs.len());
                    self.blobs[k] = b;
                }
            }
        } else if !o.ok() && buf.iter().any(|&b| b != SENTINEL_BYTE) {
            o.problem("refused call wrote its output", "");
        }
        desc
    }

    /// A blob to deserialize into `t`: (bytes, description, clearly invalid why, what it
    /// holds if it is unedited, where it came from).
    fn blob_for(&mut self, t: &Tgt) -> (Vec<u8>, String, Vec<String>, Option<Snap>, String) {
        let own: Vec<usize> =
            (0..self.blobs.len()).filter(|&k| self.blobs[k].m == t.m && self.blobs[k].kind == t.kind).collect();
        if self.blobs.is_empty() || self.rng.chance(0.02) {
            let n = self.rng.below(80);
            let mut b: Vec<u8> = (0..n).map(|_| self.rng.below(256) as u8).collect();
            if n >= 8 && self.rng.chance(0.5) {
                b[..8].copy_from_slice(MAGIC);
            }
            return (b, format!("{n} random bytes"), vec!["random bytes".into()], None, String::new());
        }
        let k = if !own.is_empty() && self.rng.chance(0.8) {
            self.rng.pick(&own)
        } else {
            self.rng.below(self.blobs.len())
        };
        let (mut b, bm, bkind, snap) =
            (self.blobs[k].bytes.clone(), self.blobs[k].m, self.blobs[k].kind, self.blobs[k].snap);
        let from = self.blobs[k].origin.clone();
        let meta: &'static Meta = &self.metas[bm];
        let mut invalid = Vec::new();
        let origin = format!(
            "blob of {} {} ({} bytes)",
            meta.info.model_identifier,
            if bkind == 0 { "ME" } else { "CS" },
            b.len()
        );
        if bm != t.m {
            invalid.push(format!("a {origin}"));
        }
        // The fmuType byte, after the model identifier and the GUID: an edit may change it.
        let type_at = fields(&b, meta.info.variables.len(), meta.nx, meta.nu)
            .and_then(|fs| fs.iter().find(|f| f.kind == FieldKind::Type).map(|f| f.off));
        let foreign_type = |b: &[u8], invalid: &mut Vec<String>| {
            if let Some(k) = type_at.filter(|&k| k < b.len()) {
                if b[k] as i32 != t.kind {
                    invalid.push(format!("fmuType {} is not the instance's", b[k]));
                }
            }
        };
        let r = self.rng.f();
        if r < 0.4 {
            foreign_type(&b, &mut invalid);
            return (b, origin, invalid, Some(snap), from);
        }
        let len = b.len();
        let what = if r < 0.5 {
            let n = self.rng.below(len);
            b.truncate(n);
            invalid.push("truncated".into());
            format!("truncated to {n}")
        } else if r < 0.54 {
            let n = 1 + self.rng.below(8);
            b.extend((0..n).map(|_| self.rng.below(256) as u8));
            invalid.push("longer than its header says".into());
            format!("{n} bytes appended")
        } else if r < 0.64 {
            let k = self.rng.below(len);
            let name = field_at(&b, meta, k);
            b[k] ^= 1 << self.rng.below(8);
            invalid.push("corrupted, checksum not updated".into());
            format!("bit flipped at byte {k} ({name})")
        } else if r < 0.74 {
            let k = HEADER_LEN + self.rng.below(len - HEADER_LEN);
            let name = field_at(&b, meta, k);
            let v = self.rng.below(256) as u8;
            let old = b[k];
            b[k] = v;
            reseal(&mut b);
            format!("byte {k} ({name}) {old:#04x} -> {v:#04x}, re-sealed")
        } else {
            match fields(&b, meta.info.variables.len(), meta.nx, meta.nu) {
                Some(fs) => {
                    let fd = self.rng.pick(&fs);
                    let what = self.edit_field(&mut b, &fd, &mut invalid, t.kind);
                    reseal(&mut b);
                    format!(
                        "{}[{}] := {what}, re-sealed",
                        fd.name,
                        if fd.index == usize::MAX { "count".to_string() } else { fd.index.to_string() }
                    )
                }
                None => {
                    self.note(
                        "layout",
                        "the serialized state's layout is not format 6's as this test knows it: field edits are off"
                            .into(),
                    );
                    foreign_type(&b, &mut invalid);
                    return (b, origin, invalid, Some(snap), from);
                }
            }
        };
        foreign_type(&b, &mut invalid);
        invalid.dedup();
        (b, format!("{origin}, {what}"), invalid, None, from)
    }

    /// Writes an interesting value into field `fd` of `b`, for an instance of type `kind`,
    /// and says why the result is clearly invalid, if it is.
    fn edit_field(&mut self, b: &mut [u8], fd: &Field, invalid: &mut Vec<String>, kind: i32) -> String {
        let at = fd.off;
        match fd.kind {
            FieldKind::Len => {
                let old = u32::from_le_bytes(b[at..at + 4].try_into().unwrap());
                let new = self.rng.pick(&[old.wrapping_add(1), old.wrapping_sub(1), 0, u32::MAX, old ^ 0x100]);
                b[at..at + 4].copy_from_slice(&new.to_le_bytes());
                invalid.push(format!("a length or count changed from {old} to {new}"));
                format!("{new}")
            }
            FieldKind::Type => {
                // Checked against the instance's type by the caller.
                let new = self.rng.pick(&[0u8, 1, 2, 255]);
                b[at] = new;
                format!("{new}")
            }
            FieldKind::StateCode => {
                let codes: Vec<u16> = State::ALL.iter().map(|s| *s as u16).chain([0, 3, 1 << 12, u16::MAX]).collect();
                let new = self.rng.pick(&codes);
                match State::ALL.iter().find(|s| **s as u16 == new) {
                    None => invalid.push(format!("instance state code {new} is unknown")),
                    Some(s @ (State::StartAndEnd | State::Fatal)) => {
                        invalid.push(format!("instance state {} cannot be restored", s.name()))
                    }
                    // The states an instance of this FMU can be in: its interface's, without
                    // stepInProgress (fmi2DoStep is synchronous), stepFailed, stepCanceled and
                    // error (a refused call keeps the state).
                    Some(&s) if !Self::reachable(kind).contains(&s) => invalid.push(format!(
                        "instance state {} is not one a {} instance of this FMU can be in",
                        s.name(),
                        if kind == 0 { "model-exchange" } else { "co-simulation" }
                    )),
                    Some(_) => {}
                }
                b[at..at + 2].copy_from_slice(&new.to_le_bytes());
                format!("{new}")
            }
            FieldKind::Bool => {
                let new = self.rng.pick(&[0u8, 1, 2, 255]);
                if new > 1 {
                    invalid.push(format!("a flag byte is {new}"));
                }
                b[at] = new;
                format!("{new}")
            }
            FieldKind::Count => {
                let old = u64::from_le_bytes(b[at..at + 8].try_into().unwrap());
                let new = self.rng.pick(&[u64::MAX, u64::MAX - 1, 1 << 63, 0, 1, 65, 1_000_001, old.wrapping_add(1)]);
                b[at..at + 8].copy_from_slice(&new.to_le_bytes());
                format!("{new}")
            }
            FieldKind::Finite | FieldKind::Optional { .. } | FieldKind::Positive => {
                let old = f64::from_le_bytes(b[at..at + 8].try_into().unwrap());
                let new = if self.rng.chance(0.5) {
                    self.rng.pick(&SPECIAL)
                } else {
                    self.rng.pick(&[
                        old * (1.0 + 1e-9),
                        -old,
                        old * 10.0,
                        150.5,
                        20.5,
                        1.0e4 + 1.0,
                        1.0 - 1e-12,
                        old + 1.0,
                    ])
                };
                let flagged = match fd.kind {
                    FieldKind::Optional { flag } => b[flag] == 1,
                    _ => true,
                };
                if new.is_nan() && flagged {
                    invalid.push("a NaN".into());
                }
                if new.is_infinite() && fd.kind == FieldKind::Finite {
                    invalid.push(format!("{new} where a finite number is required"));
                }
                b[at..at + 8].copy_from_slice(&new.to_le_bytes());
                format!("{new:e}")
            }
        }
    }

    fn reachable(kind: i32) -> &'static [State] {
        if kind == 0 {
            &[
                State::Instantiated,
                State::InitializationMode,
                State::EventMode,
                State::ContinuousTimeMode,
                State::Terminated,
            ]
        } else {
            &[State::Instantiated, State::InitializationMode, State::StepComplete, State::Terminated]
        }
    }

    unsafe fn deserialize(&mut self, t: &Tgt, o: &mut Outcome) -> String {
        let (b, what, invalid, pristine, from) = self.blob_for(t);
        let origin = format!("deserialized at #{} from a {what} ({from})", self.index);
        let null_bytes = self.rng.chance(0.03) && !b.is_empty();
        let null_state = self.rng.chance(0.03);
        let (init, swhat, own) =
            if self.rng.chance(0.8) { (0, "NULL".to_string(), false) } else { self.state_arg(t, 0.75) };
        let mut s = init as Fmi2FmuState;
        let desc = format!(
            "fmi2DeSerializeFMUstate({}, {}, size={}, {})",
            t.label,
            if null_bytes { "NULL".to_string() } else { what },
            b.len(),
            if null_state { "NULL".to_string() } else { format!("&{swhat}") }
        );
        let mut inv = invalid;
        inv.retain(|_| !null_bytes);
        o.invalid_if(null_bytes, "serializedState is NULL with size > 0");
        o.invalid_if(b.is_empty(), "an empty blob");
        o.invalid_if(null_state, "FMUstate is NULL");
        o.invalid_if(init != 0 && !own, "*FMUstate is neither NULL nor an open state of this instance");
        let others_invalid = !o.invalid.is_empty();
        let clean = inv.is_empty();
        o.invalid.extend(inv);
        if pristine.is_some() && clean && !others_invalid {
            o.must_succeed = Some("a blob the FMU serialized was refused by an instance of its model and type".into());
        }
        let bp = if null_bytes { ptr::null() } else { b.as_ptr() as *const Fmi2Byte };
        let sp: *mut Fmi2FmuState = if null_state { ptr::null_mut() } else { &mut s };
        o.status = Some(self.ffi(&desc, || fmi2DeSerializeFMUstate(t.c, bp, b.len(), sp)));
        let h = s as usize;
        if o.ok() && !null_state {
            if init == 0 && (h == 0 || !self.seen.insert(h)) {
                o.problem("FMU-state handle not fresh", format!("{h:#x}"));
            }
            if init != 0 && h != init {
                o.problem("FMU state not overwritten in place", format!("{init:#x} became {h:#x}"));
            }
            if pristine.is_none() {
                self.resealed_accepted += 1;
            }
            o.effects.push(Effect::Open(h, if clean { pristine } else { None }, origin));
        } else if !o.ok() && h != init {
            o.problem("refused call wrote its output", format!("*FMUstate {init:#x} became {h:#x}"));
        }
        desc
    }

    /// A value reference of one of `pools` (chosen by weight), or an unknown one.
    fn vr_from(&mut self, pools: &[(&[u32], f64)]) -> u32 {
        let mut r = self.rng.f();
        for (pool, w) in pools {
            r -= w;
            if r < 0.0 && !pool.is_empty() {
                return self.rng.pick(pool);
            }
        }
        self.rng.pick(&[u32::MAX, 1000, 500, 0x8000_0000])
    }

    unsafe fn directional(&mut self, t: &Tgt, o: &mut Outcome) -> String {
        let meta: &'static Meta = &self.metas[t.m];
        let (nu, nk) = (self.rng.count(20), self.rng.count(20));
        let unknown: Vec<u32> = (0..nu)
            .map(|_| {
                self.vr_from(&[
                    (meta.outputs.as_slice(), 0.4),
                    (meta.derivatives.as_slice(), 0.3),
                    (meta.states.as_slice(), 0.15),
                    (meta.others.as_slice(), 0.05),
                    (meta.inputs.as_slice(), 0.05),
                ])
            })
            .collect();
        let known: Vec<u32> = (0..nk)
            .map(|_| {
                self.vr_from(&[
                    (meta.states.as_slice(), 0.45),
                    (meta.inputs.as_slice(), 0.4),
                    (meta.outputs.as_slice(), 0.05),
                    (meta.others.as_slice(), 0.05),
                ])
            })
            .collect();
        let dv: Vec<f64> = (0..nk)
            .map(|_| if self.rng.chance(0.93) { self.rng.range(-1.0, 1.0) } else { self.rng.pick(&SPECIAL) })
            .collect();
        let nulls: Vec<bool> = (0..4).map(|_| self.rng.chance(0.02)).collect();
        let mut du = vec![f64::from_bits(SENTINEL); nu];
        let desc = format!(
            "fmi2GetDirectionalDerivative({}, vUnknown={}, nUnknown={nu}, vKnown={}, nKnown={nk}, dvKnown={}, dvUnknown={})",
            t.label,
            arr(nulls[0], uv(&unknown)),
            arr(nulls[1], uv(&known)),
            arr(nulls[2], fv(&dv)),
            if nulls[3] { "NULL" } else { "buffer" }
        );
        o.invalid_if((nulls[0] || nulls[3]) && nu > 0, "an unknowns' array is NULL with nUnknown > 0");
        o.invalid_if((nulls[1] || nulls[2]) && nk > 0, "a knowns' array is NULL with nKnown > 0");
        if let Some(&bad) = unknown.iter().chain(&known).find(|&&r| meta.var(BaseType::Real, r).is_none()) {
            o.invalid.push(format!("value reference {bad} is no Real variable's"));
        }
        o.invalid_if(!nulls[2] && dv.iter().any(|x| !x.is_finite()), "a dvKnown is not finite");
        if t.snap.state != State::InitializationMode {
            if let Some(&k) = known.iter().find(|&&r| {
                meta.var(BaseType::Real, r).is_some() && !meta.states.contains(&r) && !meta.inputs.contains(&r)
            }) {
                o.invalid.push(format!("known {k} is neither a state nor an input"));
            }
        }
        let ps = (
            ptr_or_null(nulls[0], &unknown),
            ptr_or_null(nulls[1], &known),
            ptr_or_null(nulls[2], &dv),
            mut_or_null(nulls[3], &mut du),
        );
        let c = t.c;
        o.status = Some(self.ffi(&desc, || fmi2GetDirectionalDerivative(c, ps.0, nu, ps.1, nk, ps.2, ps.3)));
        Self::check_out(o, &du);
        desc
    }

    unsafe fn input_derivatives(&mut self, t: &Tgt, o: &mut Outcome) -> String {
        let meta: &'static Meta = &self.metas[t.m];
        let n = self.rng.count(meta.nu);
        let vr: Vec<u32> =
            (0..n).map(|_| self.vr_from(&[(meta.inputs.as_slice(), 0.85), (meta.reals.as_slice(), 0.1)])).collect();
        let order: Vec<i32> =
            (0..n).map(|_| if self.rng.chance(0.85) { 1 } else { self.rng.pick(&[0, 2, 3, -1, i32::MIN]) }).collect();
        let value: Vec<f64> = vr
            .iter()
            .map(|&r| {
                if self.rng.chance(0.07) {
                    return self.rng.pick(&SPECIAL);
                }
                let name = meta.var(BaseType::Real, r).map_or("", |v| v.name);
                let scale = if name.starts_with("delta") {
                    0.5
                } else if name.starts_with("tau") {
                    5000.0
                } else {
                    1.0
                };
                self.rng.range(-scale, scale)
            })
            .collect();
        let nulls: Vec<bool> = (0..3).map(|_| self.rng.chance(0.02)).collect();
        let desc = format!(
            "fmi2SetRealInputDerivatives({}, vr={}, n={n}, order={}, value={})",
            t.label,
            arr(nulls[0], uv(&vr)),
            arr(nulls[1], uv(&order)),
            arr(nulls[2], fv(&value))
        );
        o.invalid_if(nulls.iter().any(|&x| x) && n > 0, "an array is NULL with n > 0");
        if let Some(&bad) = vr.iter().find(|r| !meta.inputs.contains(r)) {
            o.invalid.push(format!("value reference {bad} is no continuous real input's"));
        }
        o.invalid_if(!nulls[1] && order.iter().any(|&k| k < 1), "an order below 1");
        o.invalid_if(!nulls[2] && value.iter().any(|x| !x.is_finite()), "a derivative is not finite");
        let c = t.c;
        let p = (ptr_or_null(nulls[0], &vr), ptr_or_null(nulls[1], &order), ptr_or_null(nulls[2], &value));
        o.status = Some(self.ffi(&desc, || fmi2SetRealInputDerivatives(c, p.0, n, p.1, p.2)));
        desc
    }

    unsafe fn output_derivatives(&mut self, t: &Tgt, o: &mut Outcome) -> String {
        let meta: &'static Meta = &self.metas[t.m];
        let n = self.rng.count(meta.outputs.len());
        let vr: Vec<u32> =
            (0..n).map(|_| self.vr_from(&[(meta.outputs.as_slice(), 0.85), (meta.reals.as_slice(), 0.1)])).collect();
        let order: Vec<i32> =
            (0..n).map(|_| if self.rng.chance(0.88) { 1 } else { self.rng.pick(&[0, 2, -1, i32::MAX]) }).collect();
        let nulls: Vec<bool> = (0..3).map(|_| self.rng.chance(0.02)).collect();
        let mut v = vec![f64::from_bits(SENTINEL); n];
        let desc = format!(
            "fmi2GetRealOutputDerivatives({}, vr={}, n={n}, order={}, value={})",
            t.label,
            arr(nulls[0], uv(&vr)),
            arr(nulls[1], uv(&order)),
            if nulls[2] { "NULL" } else { "buffer" }
        );
        o.invalid_if(nulls.iter().any(|&x| x) && n > 0, "an array is NULL with n > 0");
        if let Some(&bad) = vr.iter().find(|r| !meta.outputs.contains(r)) {
            o.invalid.push(format!("value reference {bad} is no output's"));
        }
        o.invalid_if(
            !nulls[1] && order.iter().any(|&k| k != 1),
            "an order other than 1 (maxOutputDerivativeOrder = 1)",
        );
        let c = t.c;
        let p = (ptr_or_null(nulls[0], &vr), ptr_or_null(nulls[1], &order), mut_or_null(nulls[2], &mut v));
        o.status = Some(self.ffi(&desc, || fmi2GetRealOutputDerivatives(c, p.0, n, p.1, p.2)));
        Self::check_out(o, &v);
        desc
    }

    unsafe fn do_step(&mut self, t: &Tgt, o: &mut Outcome) -> String {
        let now = t.snap.time;
        let tt = match self.rng.below(100) {
            0..=89 => now,
            90..=94 => now + now.abs() * 1e-15,
            95..=97 => now + self.rng.pick(&[1.0, -0.5, 1e-3, 0.1]),
            _ => self.rng.pick(&[f64::NAN, f64::INFINITY, f64::NEG_INFINITY, -1e300]),
        };
        let r = self.rng.f();
        let h = if r < 0.88 {
            self.rng.log_uniform(1e-3, 1e-1)
        } else if r < 0.92 {
            self.rng.log_uniform(1e-9, 1e-3)
        } else if r < 0.95 {
            self.rng.pick(&[
                0.0,
                -0.01,
                -1e-300,
                f64::NAN,
                f64::INFINITY,
                f64::NEG_INFINITY,
                1e9,
                1e20,
                MAX_COMMUNICATION_STEP * (1.0 + 1e-12),
                61.0,
                f64::MAX,
            ])
        } else if r < 0.9985 {
            self.rng.log_uniform(0.1, 2.0)
        } else if self.rng.chance(0.3) {
            MAX_COMMUNICATION_STEP
        } else {
            self.rng.log_uniform(2.0, MAX_COMMUNICATION_STEP)
        };
        let prior = self.rng.pick(&[0, 1]);
        let desc =
            format!("fmi2DoStep({}, currentCommunicationPoint={tt:e}, communicationStepSize={h:e}, {prior})", t.label);
        o.invalid_if(!(h.is_finite() && h > 0.0), "the step size is not a finite number > 0");
        o.invalid_if(
            h > MAX_COMMUNICATION_STEP,
            format!("the step size is above MAX_COMMUNICATION_STEP = {MAX_COMMUNICATION_STEP} s"),
        );
        o.invalid_if(!tt.is_finite(), "the communication point is not finite");
        o.invalid_if(
            (tt - now).abs() > 1e-6 * now.abs().max(1.0),
            format!("the communication point is not the FMU's time {now:e}"),
        );
        if let Some(stop) = t.snap.stop {
            o.invalid_if(tt + h > stop + 1e-6 * stop.abs().max(1.0), format!("t + h passes stopTime = {stop:e}"));
        }
        let c = t.c;
        let before = t.live.and_then(|_| stats(c));
        o.status = Some(self.ffi(&desc, || fmi2DoStep(c, tt, h, prior)));
        let after = t.live.and_then(|_| stats(c));
        for s in [&before, &after] {
            if let Some(Err(e)) = s {
                o.problem("Instance::stats panicked", e.clone());
            }
        }
        if let (Some(Ok(b)), Some(Ok(a))) = (before, after) {
            let attempts = (a.0.wrapping_add(a.1)).wrapping_sub(b.0.wrapping_add(b.1));
            let bound = step_budget(h) + ETDRK4_ATTEMPTS;
            self.budget_checks += 1;
            if attempts > self.most_attempts.0 {
                self.most_attempts = (attempts, bound);
            }
            if attempts > bound {
                o.problem(
                    "fmi2DoStep exceeded its step budget",
                    format!(
                        "{attempts} integrator attempts, the bound is {bound} (step_budget(h) + {ETDRK4_ATTEMPTS})"
                    ),
                );
            }
        }
        o.effects.push(Effect::Time(tt + h));
        desc
    }

    // ----- the end -------------------------------------------------------------------

    fn teardown(&mut self) {
        for inst in std::mem::take(&mut self.insts) {
            // SAFETY: a live instance, one thread.
            unsafe { fmi2FreeInstance(inst.c) };
        }
    }

    fn summary(&self, elapsed: Duration) -> String {
        let total: Tally = self.tally.iter().fold(Tally::default(), |mut a, t| {
            a.calls += t.calls;
            for k in 0..5 {
                a.by_status[k] += t.by_status[k];
            }
            a
        });
        let [ok, warning, discard, error, fatal] = total.by_status;
        let mut s = format!(
            "fuzz_abi: seed {} ({:#x}), {} calls in {:.1} s: {ok} OK, {warning} Warning, {discard} Discard, {error} Error, {fatal} Fatal; \
             {} refusals compared by FMI serialization, {} directly; {} steps bounded (most {} attempts, bound {}); {} edited blobs accepted; \
             slowest call {:.1} ms ({}); {} distinct failures | per function (calls ok/warn/discard/error):",
            self.seed,
            self.seed,
            total.calls,
            elapsed.as_secs_f64(),
            self.compared,
            self.compared_direct,
            self.budget_checks,
            self.most_attempts.0,
            self.most_attempts.1,
            self.resealed_accepted,
            self.slowest.0.as_secs_f64() * 1e3,
            self.slowest.1.chars().take(200).collect::<String>(),
            self.failures.len(),
        );
        for (f, t) in Func::ALL.iter().zip(&self.tally) {
            let b = t.by_status;
            let _ =
                write!(s, " {} {} {}/{}/{}/{};", f.name().trim_start_matches("fmi2"), t.calls, b[0], b[1], b[2], b[3]);
        }
        s
    }

    /// A run long enough must have reached every function's success (or, for the status
    /// queries that never succeed here, its fmi2Discard), or the generator is broken.
    fn coverage(&mut self, calls: u64) {
        if calls < 50_000 {
            return;
        }
        for (k, f) in Func::ALL.iter().enumerate() {
            let t = self.tally[k];
            let reached = match f {
                Func::GetTypesPlatform | Func::GetVersion | Func::FreeInstance | Func::Instantiate => t.calls > 0,
                Func::CancelStep => t.by_status[3] > 0,
                Func::GetStatus | Func::GetIntegerStatus | Func::GetStringStatus => t.by_status[2] > 0,
                _ => t.by_status[0] + t.by_status[1] > 0,
            };
            if !reached {
                let key = format!("coverage [{}]", f.name());
                let text = format!(
                    "{key}: {} calls, none reached the expected result ({:?}): the generator misses it",
                    t.calls, t.by_status
                );
                self.failures.push(Failure { key, count: 1, text });
            }
        }
    }

    fn report(&self) -> String {
        let mut s = format!(
            "the fuzzer found {} distinct problem(s) with seed {} (replay: VEHICLE_FMU_FUZZ_SEED={} VEHICLE_FMU_FUZZ_CALLS=<call index + 1> cargo test --test fuzz_abi -- --nocapture):\n",
            self.failures.len(),
            self.seed,
            self.seed
        );
        for (k, x) in self.failures.iter().enumerate() {
            let _ =
                writeln!(s, "\n[{}] ({} occurrence{}) {}", k + 1, x.count, if x.count == 1 { "" } else { "s" }, x.text);
        }
        s
    }
}

fn env_u64(name: &str, default: u64) -> u64 {
    match std::env::var(name) {
        Ok(s) if !s.trim().is_empty() => {
            let s = s.trim();
            let v = match s.strip_prefix("0x") {
                Some(h) => u64::from_str_radix(h, 16),
                None => s.parse(),
            };
            v.unwrap_or_else(|e| panic!("{name} = {s:?}: {e}"))
        }
        _ => default,
    }
}

#[test]
fn random_call_sequences_keep_every_promise_of_the_c_abi() {
    let seed = env_u64("VEHICLE_FMU_FUZZ_SEED", DEFAULT_SEED);
    let calls = env_u64("VEHICLE_FMU_FUZZ_CALLS", DEFAULT_CALLS);
    let default_hook = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        default_hook(info);
        let current = CURRENT.try_with(|c| c.borrow().clone()).unwrap_or_default();
        if !current.is_empty() {
            eprintln!("fuzz_abi: the panic above happened in {current} (seed {seed})");
        }
    }));
    let mut fz = Fuzzer::new(seed);
    let start = Instant::now();
    for _ in 0..calls {
        fz.one();
    }
    fz.teardown();
    println!("{}", fz.summary(start.elapsed()));
    for (_, n) in &fz.notes {
        println!("fuzz_abi: note: {n}");
    }
    fz.coverage(calls);
    assert!(fz.failures.is_empty(), "{}", fz.report());
}
