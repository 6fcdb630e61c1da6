//! FMU states (fmi2GetFMUstate and friends) and their serialized form.
//!
//! A snapshot holds everything the continuation depends on: the call-sequence state,
//! the time, every value (inputs, parameters, start values, outputs), the experiment's
//! stop time and tolerance, which input derivatives were set at the current communication
//! point, and the model (continuous state, integrator step-size proposals and counters,
//! input derivatives).
//!
//! The serialized form holds no pointers; every number is little-endian:
//!
//! ```text
//! offset  size  field
//!      0     8  magic "VFMUSTAT"
//!      8     4  format version (u32, currently 6)
//!     12     8  total length in bytes, header included (u64)
//!     20     8  FNV-1a 64 checksum of every byte from offset 28 on (u64)
//!     28        model identifier (u32 length + UTF-8), GUID (u32 length + UTF-8),
//!               fmuType (u8), state (u16), time (f64), stopTime (u8 defined + f64),
//!               tolerance (u8 defined + f64), outputs stale (u8),
//!               values (u32 count + f64 each), input derivatives set at this
//!               communication point (u32 count + u8 each), then the model's part
//! ```

use super::calls::State;
use super::types::FmuType;
use crate::models::wire::{fnv1a64, Reader, Writer};
use crate::models::{Model, ModelInfo};

/// First bytes of a serialized FMU state.
pub const MAGIC: &[u8; 8] = b"VFMUSTAT";
/// Version of the serialized format this library writes and reads.
/// 5: the exponential integrator's kept linearization and the call it is keyed to (issue 16).
/// 6: the kept linearization alone (kept by its drift from the Jacobian, not by the
/// call's inputs), and two more work counters, the linear parts and the phi-function sets
/// made.
pub const FORMAT_VERSION: u32 = 6;
/// Bytes before the checksummed part.
pub const HEADER_LEN: usize = 28;

/// A copy of an instance's complete state.
pub struct FmuState {
    pub info: &'static ModelInfo,
    pub fmu_type: FmuType,
    pub state: State,
    pub time: f64,
    pub stop_time: Option<f64>,
    pub tolerance: Option<f64>,
    pub outputs_stale: bool,
    pub values: Vec<f64>,
    /// Per continuous input: its derivative was set at this communication point.
    pub derivative_fresh: Vec<bool>,
    pub model: Box<dyn Model>,
}

impl Clone for FmuState {
    fn clone(&self) -> Self {
        FmuState {
            info: self.info,
            fmu_type: self.fmu_type,
            state: self.state,
            time: self.time,
            stop_time: self.stop_time,
            tolerance: self.tolerance,
            outputs_stale: self.outputs_stale,
            values: self.values.clone(),
            derivative_fresh: self.derivative_fresh.clone(),
            model: self.model.clone_box(),
        }
    }
}

impl FmuState {
    /// The serialized form.
    pub fn serialize(&self) -> Vec<u8> {
        let mut w = Writer::default();
        w.bytes.extend_from_slice(MAGIC);
        w.u32(FORMAT_VERSION);
        w.u64(0); // length, patched below
        w.u64(0); // checksum, patched below
        w.str(self.info.model_identifier);
        w.str(self.info.guid);
        w.u8(match self.fmu_type {
            FmuType::ModelExchange => 0,
            FmuType::CoSimulation => 1,
        });
        w.u16(self.state as u16);
        w.f64(self.time);
        w.opt_f64(self.stop_time);
        w.opt_f64(self.tolerance);
        w.u8(self.outputs_stale as u8);
        w.f64s(&self.values);
        w.u32(self.derivative_fresh.len() as u32);
        for &fresh in &self.derivative_fresh {
            w.u8(fresh as u8);
        }
        self.model.write(&mut w);
        let mut b = w.bytes;
        let len = b.len() as u64;
        b[12..20].copy_from_slice(&len.to_le_bytes());
        let sum = fnv1a64(&b[HEADER_LEN..]);
        b[20..28].copy_from_slice(&sum.to_le_bytes());
        b
    }

    /// Reads a serialized state of model `info` for an instance of type `fmu_type`.
    /// The error says what is wrong with the bytes.
    pub fn deserialize(bytes: &[u8], info: &'static ModelInfo, fmu_type: FmuType) -> Result<FmuState, String> {
        if bytes.len() < HEADER_LEN {
            return Err(format!("truncated: {} bytes, shorter than the {HEADER_LEN}-byte header", bytes.len()));
        }
        let mut r = Reader::new(bytes);
        let magic = r.take(8, "magic")?;
        if magic != MAGIC {
            return Err(format!(
                "not a serialized vehicle-fmu state: magic {magic:02x?}, expected {:02x?} (\"VFMUSTAT\")",
                MAGIC
            ));
        }
        let version = r.u32("format version")?;
        if version != FORMAT_VERSION {
            return Err(format!("format version {version}; this FMU reads version {FORMAT_VERSION}"));
        }
        let len = r.u64("length")?;
        if len != bytes.len() as u64 {
            return Err(if len > bytes.len() as u64 {
                format!("truncated: the header declares {len} bytes, {} were given", bytes.len())
            } else {
                format!("the header declares {len} bytes, but {} were given", bytes.len())
            });
        }
        let sum = r.u64("checksum")?;
        let actual = fnv1a64(&bytes[HEADER_LEN..]);
        if sum != actual {
            return Err(format!("corrupted: checksum {actual:#018x} of the data differs from the stored {sum:#018x}"));
        }
        let id = r.str("model identifier")?;
        let guid = r.str("GUID")?;
        if id != info.model_identifier || guid != info.guid {
            return Err(format!(
                "the state is of model {id} (GUID {guid}); this instance is {} (GUID {})",
                info.model_identifier, info.guid
            ));
        }
        let ty = match r.u8("fmuType")? {
            0 => FmuType::ModelExchange,
            1 => FmuType::CoSimulation,
            t => return Err(format!("fmuType {t} is neither 0 (ModelExchange) nor 1 (CoSimulation)")),
        };
        if ty != fmu_type {
            return Err(format!("the state is of a {ty:?} instance; this instance is {fmu_type:?}"));
        }
        let code = r.u16("state")?;
        let state = State::ALL
            .iter()
            .copied()
            .find(|s| *s as u16 == code)
            .ok_or_else(|| format!("instance state code {code} is unknown"))?;
        if matches!(state, State::StartAndEnd | State::Fatal) {
            return Err(format!("instance state {} cannot be restored", state.name()));
        }
        let time = r.finite("time")?;
        let stop_time = r.opt_f64("stopTime")?;
        let tolerance = r.opt_f64("tolerance")?;
        let outputs_stale = r.bool("outputs-stale flag")?;
        let mut values = vec![0.0; info.variables.len()];
        r.f64s_into(&mut values, "values")?;
        let mut model = (info.new)();
        let n = model.input_indices().len();
        let count = r.u32("number of input-derivative flags")? as usize;
        if count != n {
            return Err(format!("{count} input-derivative flags for {n} inputs"));
        }
        let derivative_fresh = (0..n).map(|_| r.bool("input-derivative flag")).collect::<Result<Vec<_>, _>>()?;
        model.read(&mut r)?;
        if r.remaining() != 0 {
            return Err(format!("{} unread bytes after the model's data at offset {}", r.remaining(), r.position()));
        }
        Ok(FmuState {
            info,
            fmu_type,
            state,
            time,
            stop_time,
            tolerance,
            outputs_stale,
            values,
            derivative_fresh,
            model,
        })
    }
}
