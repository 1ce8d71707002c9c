//! The C API of an FMI 2.0 co-simulation slave (FMI 2.0 §2.1 common functions, §4.2 the
//! co-simulation ones), over a [`Fmu`].
//!
//! Nothing panics across the boundary: each function runs under `catch_unwind`, and every
//! error (a refused step, a parameter the scenario refuses, a plant failure, a panic) goes to the
//! importer's logger with `fmi2Error`. Errors are logged whether or not debug logging is on;
//! the rest (category `logAll`) only when it is.
//!
//! The FMU state ([`fmi2GetFMUstate`]) is a copy of the slave: the environment (its state, noise
//! generators, faults' memory) or the controller, the held inputs and the ticks. Its serialised
//! form is the words of [`Slave::visit_bits`] (the snapshot's exact bits) behind a header that
//! counts them and hashes their names, so that the words of another FMU are refused.

use crate::{Fmu, Slave};
use dualarm_model::bits::BitsVisitor;
use std::ffi::{CStr, CString, c_char, c_int, c_void};
use std::panic::{AssertUnwindSafe, catch_unwind};

/// `fmi2Status`.
pub type Status = c_int;
/// `fmi2OK`.
pub const OK: Status = 0;
/// `fmi2Warning`.
pub const WARNING: Status = 1;
/// `fmi2Discard`.
pub const DISCARD: Status = 2;
/// `fmi2Error`.
pub const ERROR: Status = 3;

/// `fmi2CallbackLogger`: (environment, instance name, status, category, format, ...).
pub type Logger =
    unsafe extern "C" fn(*mut c_void, *const c_char, Status, *const c_char, *const c_char, ...);

/// `fmi2CallbackFunctions`.
#[repr(C)]
pub struct CallbackFunctions {
    /// The logger.
    pub logger: Option<Logger>,
    /// `allocateMemory` (unused: the FMU allocates with Rust's allocator).
    pub allocate_memory: Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>,
    /// `freeMemory` (unused).
    pub free_memory: Option<unsafe extern "C" fn(*mut c_void)>,
    /// `stepFinished` (unused: steps are synchronous).
    pub step_finished: Option<unsafe extern "C" fn(*mut c_void, Status)>,
    /// Passed back to the logger.
    pub component_environment: *mut c_void,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Mode {
    Instantiated,
    Initialization,
    Stepping,
    /// After an error or `fmi2Terminate`: values can be read, the FMU reset or freed.
    Stopped,
}

/// One instance: the slave and what the C API keeps of it.
struct Instance {
    name: CString,
    logger: Option<Logger>,
    environment: *mut c_void,
    logging_on: bool,
    resources: (String, String),
    fmu: Fmu,
    mode: Mode,
    start_time: f64,
    ticks: u64,
    values: Vec<f64>,
    stale: bool,
}

/// What an FMU state holds: the slave's copy, the ticks and the start time.
struct State {
    slave: Box<dyn Slave>,
    start_time: f64,
    ticks: u64,
}

fn log_to(
    logger: Option<Logger>,
    environment: *mut c_void,
    name: &CStr,
    status: Status,
    message: &str,
) {
    let Some(logger) = logger else { return };
    let category = match status {
        ERROR.. => c"logStatusError",
        WARNING => c"logStatusWarning",
        _ => c"logAll",
    };
    // The message is the format itself, its '%' doubled: a logger that formats prints it as
    // is, and one that does not (fmpy declares no variadic arguments) still gets the text.
    let text = CString::new(message.replace('\0', " ").replace('%', "%%")).unwrap_or_default();
    // SAFETY: the importer gave this logger for this environment.
    unsafe {
        logger(
            environment,
            name.as_ptr(),
            status,
            category.as_ptr(),
            text.as_ptr(),
        )
    };
}

impl Instance {
    fn log(&self, status: Status, message: &str) {
        if status >= ERROR || self.logging_on {
            log_to(self.logger, self.environment, &self.name, status, message);
        }
    }

    fn error(&mut self, message: &str) -> Status {
        self.log(ERROR, message);
        ERROR
    }

    fn time(&self) -> f64 {
        self.start_time + self.ticks as f64 * self.fmu.slave.control_period()
    }

    fn values(&mut self) -> &[f64] {
        if self.stale {
            self.fmu.slave.values(&mut self.values);
            self.values.push(0.0);
            self.stale = false;
        }
        let n = self.values.len();
        self.values[n - 1] = self.time();
        &self.values
    }

    fn state(&self) -> State {
        State {
            slave: self.fmu.slave.boxed_clone(),
            start_time: self.start_time,
            ticks: self.ticks,
        }
    }

    fn step(&mut self, point: f64, step: f64) -> Status {
        if self.mode != Mode::Stepping {
            return self.error(
                "fmi2DoStep: the initialisation has not ended (call \
                 fmi2ExitInitializationMode first)",
            );
        }
        let dt = self.fmu.slave.control_period();
        let n = (step / dt).round();
        if !(step.is_finite() && n >= 1.0 && (step / dt - n).abs() <= 1e-6) {
            return self.error(&format!(
                "fmi2DoStep: communication step {step} s is not a whole number of control \
                 periods ({dt} s): the FMU steps one period at a time and does not interpolate"
            ));
        }
        let now = self.time();
        if (point - now).abs() > 1e-3 * dt {
            return self.error(&format!(
                "fmi2DoStep: communication point {point} s is not the FMU's time {now} s (it \
                 counts its periods; set an FMU state to go back)"
            ));
        }
        self.stale = true;
        for _ in 0..n as u64 {
            if let Err(e) = self.fmu.slave.tick() {
                self.mode = Mode::Stopped;
                return self.error(&e);
            }
            self.ticks += 1;
            for w in self.fmu.slave.take_warnings() {
                self.log(WARNING, &w);
            }
        }
        OK
    }
}

/// Runs `f` on the instance `c` under `catch_unwind`: a panic is logged and becomes `fmi2Error`,
/// after which the instance only answers reads, resets and its freeing.
fn guard(c: *mut c_void, function: &str, f: impl FnOnce(&mut Instance) -> Status) -> Status {
    if c.is_null() {
        return ERROR;
    }
    // SAFETY: `c` is a component fmi2Instantiate returned and the importer has not freed.
    let instance = unsafe { &mut *(c as *mut Instance) };
    match catch_unwind(AssertUnwindSafe(|| f(&mut *instance))) {
        Ok(status) => status,
        Err(panic) => {
            let why = panic
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| panic.downcast_ref::<String>().cloned())
                .unwrap_or_default();
            instance.mode = Mode::Stopped;
            instance.error(&format!("{function}: internal error ({why})"))
        }
    }
}

/// The slice of `n` values at `p` (empty for n = 0, whatever `p`).
///
/// # Safety
/// `p` points to `n` values when `n > 0`.
unsafe fn slice<'a, T>(p: *const T, n: usize) -> &'a [T] {
    if n == 0 || p.is_null() {
        &[]
    } else {
        // SAFETY: as the caller promises.
        unsafe { std::slice::from_raw_parts(p, n) }
    }
}

/// As [`slice`], to write.
///
/// # Safety
/// `p` points to `n` writable values when `n > 0`.
unsafe fn slice_mut<'a, T>(p: *mut T, n: usize) -> &'a mut [T] {
    if n == 0 || p.is_null() {
        &mut []
    } else {
        // SAFETY: as the caller promises.
        unsafe { std::slice::from_raw_parts_mut(p, n) }
    }
}

/// The local path of a `file:` URI (`file:///a/b`, `file://localhost/a/b`, `file:/a/b`), with
/// its `%XX` escapes decoded.
pub fn uri_path(uri: &str) -> Option<String> {
    let rest = uri.strip_prefix("file:")?;
    let rest = rest
        .strip_prefix("//localhost")
        .or_else(|| rest.strip_prefix("//"))
        .unwrap_or(rest);
    let bytes = rest.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' && i + 2 < bytes.len() + 1 {
            let hex = std::str::from_utf8(bytes.get(i + 1..i + 3)?).ok()?;
            out.push(u8::from_str_radix(hex, 16).ok()?);
            i += 3;
        } else {
            out.push(bytes[i]);
            i += 1;
        }
    }
    String::from_utf8(out).ok()
}

/// The two resource files' texts.
fn read_resources(location: &str) -> Result<(String, String), String> {
    let dir = uri_path(location)
        .ok_or_else(|| format!("fmuResourceLocation: not a file: URI, got {location:?}"))?;
    let dir = std::path::Path::new(&dir);
    let read = |name: &str| {
        std::fs::read_to_string(dir.join(name)).map_err(|e| {
            format!(
                "resources/{name}: cannot be read from {}: {e}",
                dir.display()
            )
        })
    };
    Ok((read("fmu.toml")?, read("scenario.toml")?))
}

fn c_str(p: *const c_char) -> String {
    if p.is_null() {
        String::new()
    } else {
        // SAFETY: the importer passes NUL-terminated strings.
        unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
    }
}

/// `fmi2GetTypesPlatform`: "default".
#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    c"default".as_ptr()
}

/// `fmi2GetVersion`: "2.0".
#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetVersion() -> *const c_char {
    c"2.0".as_ptr()
}

/// `fmi2Instantiate`: reads the resources, builds the slave and checks the GUID; null (the
/// reason logged) on any error, or for Model Exchange.
///
/// # Safety
/// The arguments as FMI 2.0 §2.1.5 states them: NUL-terminated strings, `functions` valid.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Instantiate(
    instance_name: *const c_char,
    fmu_type: c_int,
    guid: *const c_char,
    resource_location: *const c_char,
    functions: *const CallbackFunctions,
    _visible: c_int,
    logging_on: c_int,
) -> *mut c_void {
    let name = CString::new(c_str(instance_name)).unwrap_or_default();
    // SAFETY: as the importer promises.
    let callbacks = unsafe { functions.as_ref() };
    let logger = callbacks.and_then(|f| f.logger);
    let environment = callbacks.map_or(std::ptr::null_mut(), |f| f.component_environment);
    let fail = |message: &str| {
        log_to(logger, environment, &name, ERROR, message);
        std::ptr::null_mut()
    };
    let built = catch_unwind(AssertUnwindSafe(|| -> Result<Instance, String> {
        if fmu_type != 1 {
            return Err("fmi2Instantiate: this FMU is for co-simulation only \
                        (fmuType = fmi2CoSimulation)"
                .into());
        }
        let resources = read_resources(&c_str(resource_location))?;
        let fmu = Fmu::from_resources(&resources.0, &resources.1)?;
        let expected = fmu.guid();
        let given = c_str(guid);
        if given != expected {
            return Err(format!(
                "fmi2Instantiate: GUID {given} is not this binary's {expected} for these \
                 resources (an FMU of another version or another scenario)"
            ));
        }
        Ok(Instance {
            name: name.clone(),
            logger,
            environment,
            logging_on: logging_on != 0,
            resources,
            fmu,
            mode: Mode::Instantiated,
            start_time: 0.0,
            ticks: 0,
            values: Vec::new(),
            stale: true,
        })
    }));
    match built {
        Ok(Ok(instance)) => Box::into_raw(Box::new(instance)) as *mut c_void,
        Ok(Err(e)) => fail(&e),
        Err(_) => fail("fmi2Instantiate: internal error"),
    }
}

/// `fmi2FreeInstance`.
///
/// # Safety
/// `c` is a component of fmi2Instantiate, not freed before.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2FreeInstance(c: *mut c_void) {
    if !c.is_null() {
        // SAFETY: as the importer promises.
        let _ = catch_unwind(|| drop(unsafe { Box::from_raw(c as *mut Instance) }));
    }
}

/// `fmi2SetDebugLogging`: switches the non-error messages on or off (categories ignored).
///
/// # Safety
/// `c` is a live component.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetDebugLogging(
    c: *mut c_void,
    logging_on: c_int,
    _n: usize,
    _categories: *const *const c_char,
) -> Status {
    guard(c, "fmi2SetDebugLogging", |i| {
        i.logging_on = logging_on != 0;
        OK
    })
}

/// `fmi2SetupExperiment`: the start time (the tolerance and stop time are not used).
///
/// # Safety
/// `c` is a live component.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetupExperiment(
    c: *mut c_void,
    _tolerance_defined: c_int,
    _tolerance: f64,
    start_time: f64,
    _stop_time_defined: c_int,
    _stop_time: f64,
) -> Status {
    guard(c, "fmi2SetupExperiment", |i| {
        if i.mode != Mode::Instantiated {
            return i.error("fmi2SetupExperiment: only before the initialisation");
        }
        if !start_time.is_finite() {
            return i.error(&format!(
                "fmi2SetupExperiment: startTime must be finite, got {start_time}"
            ));
        }
        i.start_time = start_time;
        OK
    })
}

/// `fmi2EnterInitializationMode`.
///
/// # Safety
/// `c` is a live component.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2EnterInitializationMode(c: *mut c_void) -> Status {
    guard(c, "fmi2EnterInitializationMode", |i| {
        if i.mode != Mode::Instantiated {
            return i.error("fmi2EnterInitializationMode: only once, after fmi2Instantiate");
        }
        i.mode = Mode::Initialization;
        OK
    })
}

/// `fmi2ExitInitializationMode`: applies the parameters; a value the scenario refuses is
/// logged with its message.
///
/// # Safety
/// `c` is a live component.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2ExitInitializationMode(c: *mut c_void) -> Status {
    guard(c, "fmi2ExitInitializationMode", |i| {
        if i.mode != Mode::Initialization {
            return i.error("fmi2ExitInitializationMode: not in the initialisation mode");
        }
        i.stale = true;
        match i.fmu.slave.initialize() {
            Ok(()) => {
                i.mode = Mode::Stepping;
                OK
            }
            Err(e) => i.error(&format!("fmi2ExitInitializationMode: {e}")),
        }
    })
}

/// `fmi2Terminate`.
///
/// # Safety
/// `c` is a live component.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Terminate(c: *mut c_void) -> Status {
    guard(c, "fmi2Terminate", |i| {
        i.mode = Mode::Stopped;
        OK
    })
}

/// `fmi2Reset`: the FMU as instantiated.
///
/// # Safety
/// `c` is a live component.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Reset(c: *mut c_void) -> Status {
    guard(c, "fmi2Reset", |i| {
        match Fmu::from_resources(&i.resources.0, &i.resources.1) {
            Ok(fmu) => i.fmu = fmu,
            Err(e) => return i.error(&format!("fmi2Reset: {e}")),
        }
        i.mode = Mode::Instantiated;
        i.start_time = 0.0;
        i.ticks = 0;
        i.stale = true;
        OK
    })
}

/// `fmi2GetReal`.
///
/// # Safety
/// `c` is a live component; `vr` and `value` hold `nvr` entries.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetReal(
    c: *mut c_void,
    vr: *const u32,
    nvr: usize,
    value: *mut f64,
) -> Status {
    guard(c, "fmi2GetReal", |i| {
        // SAFETY: as the importer promises.
        let (vr, value) = unsafe { (slice(vr, nvr), slice_mut(value, nvr)) };
        let values = i.values();
        let mut bad = None;
        for (r, x) in vr.iter().zip(value.iter_mut()) {
            match values.get(*r as usize) {
                Some(v) => *x = *v,
                None => bad = Some(*r),
            }
        }
        match bad {
            Some(r) => i.error(&format!("fmi2GetReal: no variable has value reference {r}")),
            None => OK,
        }
    })
}

/// `fmi2SetReal`: inputs at any time, parameters before the initialisation ends. Values that
/// are not finite are refused, naming the variable.
///
/// # Safety
/// `c` is a live component; `vr` and `value` hold `nvr` entries.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetReal(
    c: *mut c_void,
    vr: *const u32,
    nvr: usize,
    value: *const f64,
) -> Status {
    guard(c, "fmi2SetReal", |i| {
        use crate::variables::Causality;
        // SAFETY: as the importer promises.
        let (vr, value) = unsafe { (slice(vr, nvr), slice(value, nvr)) };
        let mut pairs = Vec::with_capacity(nvr);
        for (&r, &x) in vr.iter().zip(value) {
            let Some(v) = i.fmu.variables.get(r as usize) else {
                return i.error(&format!(
                    "fmi2SetReal: no input or parameter has value reference {r}"
                ));
            };
            let settable = match v.causality {
                Causality::Input => true,
                Causality::Parameter => {
                    matches!(i.mode, Mode::Instantiated | Mode::Initialization)
                }
                Causality::Output => false,
            };
            if !settable {
                let why = format!(
                    "fmi2SetReal: {} cannot be set now (an output, or a parameter after the \
                     initialisation)",
                    v.name
                );
                return i.error(&why);
            }
            if !x.is_finite() {
                let why = format!("fmi2SetReal: {}: must be finite, got {x}", v.name);
                return i.error(&why);
            }
            pairs.push((r as usize, x));
        }
        i.fmu.slave.set(&pairs);
        i.stale = true;
        OK
    })
}

/// Refuses any value reference: the FMUs have Real variables only.
fn no_variables(c: *mut c_void, function: &str, kind: &str, nvr: usize) -> Status {
    guard(c, function, |i| {
        if nvr == 0 {
            OK
        } else {
            i.error(&format!("{function}: this FMU has no {kind} variable"))
        }
    })
}

/// The get and set functions of the types the FMUs have no variable of, each refusing any value
/// reference ([`no_variables`]): (name, type, the values' C type).
macro_rules! without_variables {
    ($($name:ident, $kind:literal, $value:ty;)*) => {$(
        #[doc = concat!("`", stringify!($name), "`: no ", $kind, " variables.")]
        ///
        /// # Safety
        /// `c` is a live component.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $name(
            c: *mut c_void,
            _vr: *const u32,
            nvr: usize,
            _value: $value,
        ) -> Status {
            no_variables(c, stringify!($name), $kind, nvr)
        }
    )*};
}

without_variables! {
    fmi2GetInteger, "Integer", *mut c_int;
    fmi2SetInteger, "Integer", *const c_int;
    fmi2GetBoolean, "Boolean", *mut c_int;
    fmi2SetBoolean, "Boolean", *const c_int;
    fmi2GetString, "String", *mut *const c_char;
    fmi2SetString, "String", *const *const c_char;
}

/// `fmi2GetFMUstate`: a copy of the slave (a new state, or `*state` overwritten).
///
/// # Safety
/// `c` is a live component; `state` points to null or to a state of this FMU.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetFMUstate(c: *mut c_void, state: *mut *mut c_void) -> Status {
    guard(c, "fmi2GetFMUstate", |i| {
        if state.is_null() {
            return i.error("fmi2GetFMUstate: the state pointer is null");
        }
        let new = Box::new(i.state());
        // SAFETY: as the importer promises.
        unsafe {
            if !(*state).is_null() {
                drop(Box::from_raw(*state as *mut State));
            }
            *state = Box::into_raw(new) as *mut c_void;
        }
        OK
    })
}

/// `fmi2SetFMUstate`: the slave becomes the state's copy.
///
/// # Safety
/// `c` is a live component; `state` is a state of this FMU's.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetFMUstate(c: *mut c_void, state: *mut c_void) -> Status {
    guard(c, "fmi2SetFMUstate", |i| {
        // SAFETY: as the importer promises.
        let Some(s) = (unsafe { (state as *const State).as_ref() }) else {
            return i.error("fmi2SetFMUstate: the state is null");
        };
        i.fmu.slave = s.slave.boxed_clone();
        i.start_time = s.start_time;
        i.ticks = s.ticks;
        i.stale = true;
        if i.mode == Mode::Stopped {
            i.mode = Mode::Stepping;
        }
        OK
    })
}

/// `fmi2FreeFMUstate`.
///
/// # Safety
/// `c` is a live component; `state` points to null or to a state not freed before.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2FreeFMUstate(c: *mut c_void, state: *mut *mut c_void) -> Status {
    guard(c, "fmi2FreeFMUstate", |_| {
        // SAFETY: as the importer promises.
        unsafe {
            if !state.is_null() && !(*state).is_null() {
                drop(Box::from_raw(*state as *mut State));
                *state = std::ptr::null_mut();
            }
        }
        OK
    })
}

/// Serialised states start with these 8 bytes, then the count of words and the hash of their
/// names (little-endian u64 each), then the words.
const MAGIC: &[u8; 8] = b"dualarm1";

/// FNV-1a over the words' names, so that words of another FMU's state are refused.
struct NameHash(u64);

impl NameHash {
    fn add(&mut self, name: &str) {
        for b in name.bytes().chain([0]) {
            self.0 ^= u64::from(b);
            self.0 = self.0.wrapping_mul(0x100000001b3);
        }
    }
}

const FNV_OFFSET: u64 = 0xcbf29ce484222325;

/// Reads every word of a visit with its names' hash.
struct Saver {
    words: Vec<u64>,
    hash: NameHash,
}

impl BitsVisitor for Saver {
    fn word(&mut self, name: &dyn Fn() -> String, word: &mut u64) {
        self.hash.add(&name());
        self.words.push(*word);
    }
}

/// Writes saved words in order, hashing the names the visit gives them.
struct Loader<'a> {
    words: &'a [u64],
    at: usize,
    hash: NameHash,
}

impl BitsVisitor for Loader<'_> {
    fn word(&mut self, name: &dyn Fn() -> String, word: &mut u64) {
        self.hash.add(&name());
        if let Some(w) = self.words.get(self.at) {
            *word = *w;
        }
        self.at += 1;
    }
}

fn visit_state(s: &mut State, v: &mut dyn BitsVisitor) -> Result<(), String> {
    let mut start = s.start_time.to_bits();
    v.word(&|| "fmu.start_time".into(), &mut start);
    s.start_time = f64::from_bits(start);
    v.word(&|| "fmu.ticks".into(), &mut s.ticks);
    s.slave.visit_bits(v)
}

fn serialize(state: &State) -> Result<Vec<u8>, String> {
    let mut copy = State {
        slave: state.slave.boxed_clone(),
        start_time: state.start_time,
        ticks: state.ticks,
    };
    let mut saver = Saver {
        words: Vec::new(),
        hash: NameHash(FNV_OFFSET),
    };
    visit_state(&mut copy, &mut saver)?;
    let mut bytes = Vec::with_capacity(24 + 8 * saver.words.len());
    bytes.extend_from_slice(MAGIC);
    bytes.extend_from_slice(&(saver.words.len() as u64).to_le_bytes());
    bytes.extend_from_slice(&saver.hash.0.to_le_bytes());
    for w in &saver.words {
        bytes.extend_from_slice(&w.to_le_bytes());
    }
    Ok(bytes)
}

fn deserialize(i: &Instance, bytes: &[u8]) -> Result<State, String> {
    let refuse = |why: &str| format!("fmi2DeSerializeFMUstate: {why}");
    if bytes.len() < 24 || &bytes[..8] != MAGIC {
        return Err(refuse("not a serialised state of a dualarm FMU"));
    }
    let word = |k: usize| u64::from_le_bytes(bytes[8 * k..8 * k + 8].try_into().unwrap_or([0; 8]));
    let (count, hash) = (word(1) as usize, word(2));
    if bytes.len() != 24 + 8 * count {
        return Err(refuse(&format!(
            "{} bytes, where its header counts {count} words ({} bytes)",
            bytes.len(),
            24 + 8 * count
        )));
    }
    let words: Vec<u64> = (0..count).map(|k| word(3 + k)).collect();
    let mut state = i.state();
    let mut loader = Loader {
        words: &words,
        at: 0,
        hash: NameHash(FNV_OFFSET),
    };
    visit_state(&mut state, &mut loader).map_err(|e| refuse(&e))?;
    if loader.at != count || loader.hash.0 != hash {
        return Err(refuse(
            "the state is of another FMU (another scenario, controller or version)",
        ));
    }
    Ok(state)
}

/// `fmi2SerializedFMUstateSize`.
///
/// # Safety
/// `c` is a live component; `state` a state of its; `size` writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
    c: *mut c_void,
    state: *mut c_void,
    size: *mut usize,
) -> Status {
    guard(c, "fmi2SerializedFMUstateSize", |i| {
        // SAFETY: as the importer promises.
        let (Some(s), false) = (unsafe { (state as *const State).as_ref() }, size.is_null()) else {
            return i.error("fmi2SerializedFMUstateSize: a null state or size");
        };
        match serialize(s) {
            Ok(bytes) => {
                // SAFETY: checked non-null above.
                unsafe { *size = bytes.len() };
                OK
            }
            Err(e) => i.error(&format!("fmi2SerializedFMUstateSize: {e}")),
        }
    })
}

/// `fmi2SerializeFMUstate`.
///
/// # Safety
/// `c` is a live component; `state` a state of its; `bytes` holds `size` writable bytes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SerializeFMUstate(
    c: *mut c_void,
    state: *mut c_void,
    bytes: *mut u8,
    size: usize,
) -> Status {
    guard(c, "fmi2SerializeFMUstate", |i| {
        // SAFETY: as the importer promises.
        let Some(s) = (unsafe { (state as *const State).as_ref() }) else {
            return i.error("fmi2SerializeFMUstate: the state is null");
        };
        match serialize(s) {
            Ok(data) if data.len() == size => {
                // SAFETY: as the importer promises.
                unsafe { slice_mut(bytes, size) }.copy_from_slice(&data);
                OK
            }
            Ok(data) => i.error(&format!(
                "fmi2SerializeFMUstate: the state takes {} bytes, given {size} \
                 (fmi2SerializedFMUstateSize)",
                data.len()
            )),
            Err(e) => i.error(&format!("fmi2SerializeFMUstate: {e}")),
        }
    })
}

/// `fmi2DeSerializeFMUstate`: a new state from the bytes, checked against this FMU.
///
/// # Safety
/// `c` is a live component; `bytes` holds `size` bytes; `state` writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
    c: *mut c_void,
    bytes: *const u8,
    size: usize,
    state: *mut *mut c_void,
) -> Status {
    guard(c, "fmi2DeSerializeFMUstate", |i| {
        if state.is_null() {
            return i.error("fmi2DeSerializeFMUstate: the state pointer is null");
        }
        // SAFETY: as the importer promises.
        let data = unsafe { slice(bytes, size) };
        match deserialize(i, data) {
            Ok(s) => {
                // SAFETY: as the importer promises.
                unsafe {
                    if !(*state).is_null() {
                        drop(Box::from_raw(*state as *mut State));
                    }
                    *state = Box::into_raw(Box::new(s)) as *mut c_void;
                }
                OK
            }
            Err(e) => i.error(&e),
        }
    })
}

/// `fmi2GetDirectionalDerivative`: not provided (`providesDirectionalDerivative="false"`).
///
/// # Safety
/// `c` is a live component.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
    c: *mut c_void,
    _unknown: *const u32,
    _n_unknown: usize,
    _known: *const u32,
    _n_known: usize,
    _dv_known: *const f64,
    _dv_unknown: *mut f64,
) -> Status {
    guard(c, "fmi2GetDirectionalDerivative", |i| {
        i.error("fmi2GetDirectionalDerivative: not provided by this FMU")
    })
}

/// `fmi2SetRealInputDerivatives`: refused (`canInterpolateInputs="false"`).
///
/// # Safety
/// `c` is a live component.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
    c: *mut c_void,
    _vr: *const u32,
    _nvr: usize,
    _order: *const c_int,
    _value: *const f64,
) -> Status {
    guard(c, "fmi2SetRealInputDerivatives", |i| {
        i.error("fmi2SetRealInputDerivatives: the inputs are held over each period")
    })
}

/// `fmi2GetRealOutputDerivatives`: refused (`maxOutputDerivativeOrder="0"`).
///
/// # Safety
/// `c` is a live component.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
    c: *mut c_void,
    _vr: *const u32,
    _nvr: usize,
    _order: *const c_int,
    _value: *mut f64,
) -> Status {
    guard(c, "fmi2GetRealOutputDerivatives", |i| {
        i.error("fmi2GetRealOutputDerivatives: not provided by this FMU")
    })
}

/// `fmi2DoStep`: a whole number of control periods from the FMU's own time.
///
/// # Safety
/// `c` is a live component.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2DoStep(
    c: *mut c_void,
    current_communication_point: f64,
    communication_step_size: f64,
    _no_set_fmu_state_prior: c_int,
) -> Status {
    guard(c, "fmi2DoStep", |i| {
        i.step(current_communication_point, communication_step_size)
    })
}

/// `fmi2CancelStep`: steps are synchronous, nothing to cancel.
///
/// # Safety
/// `c` is a live component.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2CancelStep(c: *mut c_void) -> Status {
    guard(c, "fmi2CancelStep", |i| {
        i.log(WARNING, "fmi2CancelStep: steps are synchronous");
        WARNING
    })
}

/// `fmi2GetStatus`: `fmi2DoStepStatus` is always OK (steps are synchronous); other kinds are
/// discarded.
///
/// # Safety
/// `c` is a live component; `value` writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetStatus(c: *mut c_void, kind: c_int, value: *mut Status) -> Status {
    guard(c, "fmi2GetStatus", |_| {
        if kind == 0 && !value.is_null() {
            // SAFETY: as the importer promises.
            unsafe { *value = OK };
            OK
        } else {
            DISCARD
        }
    })
}

/// `fmi2GetRealStatus`: `fmi2LastSuccessfulTime` is the FMU's time.
///
/// # Safety
/// `c` is a live component; `value` writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetRealStatus(c: *mut c_void, kind: c_int, value: *mut f64) -> Status {
    guard(c, "fmi2GetRealStatus", |i| {
        if kind == 2 && !value.is_null() {
            // SAFETY: as the importer promises.
            unsafe { *value = i.time() };
            OK
        } else {
            DISCARD
        }
    })
}

/// `fmi2GetIntegerStatus`: no such status.
///
/// # Safety
/// `c` is a live component.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetIntegerStatus(
    c: *mut c_void,
    _kind: c_int,
    _value: *mut c_int,
) -> Status {
    guard(c, "fmi2GetIntegerStatus", |_| DISCARD)
}

/// `fmi2GetBooleanStatus`: `fmi2Terminated` is false (the FMU never asks to stop).
///
/// # Safety
/// `c` is a live component; `value` writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetBooleanStatus(
    c: *mut c_void,
    kind: c_int,
    value: *mut c_int,
) -> Status {
    guard(c, "fmi2GetBooleanStatus", |_| {
        if kind == 3 && !value.is_null() {
            // SAFETY: as the importer promises.
            unsafe { *value = 0 };
            OK
        } else {
            DISCARD
        }
    })
}

/// `fmi2GetStringStatus`: no such status.
///
/// # Safety
/// `c` is a live component.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetStringStatus(
    c: *mut c_void,
    _kind: c_int,
    _value: *mut *const c_char,
) -> Status {
    guard(c, "fmi2GetStringStatus", |_| DISCARD)
}

#[cfg(test)]
mod tests {
    use super::uri_path;

    #[test]
    fn resource_uris_of_the_three_forms_give_the_path_with_escapes_decoded() {
        for uri in [
            "file:///tmp/a%20b/resources/",
            "file://localhost/tmp/a%20b/resources/",
            "file:/tmp/a%20b/resources/",
        ] {
            assert_eq!(
                uri_path(uri).as_deref(),
                Some("/tmp/a b/resources/"),
                "{uri}"
            );
        }
        assert_eq!(uri_path("http://x/"), None);
    }
}
