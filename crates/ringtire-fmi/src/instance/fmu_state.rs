//! FMU state: in-memory snapshots (fmi2GetFMUstate/SetFMUstate) and their serialisation
//! (fmi2SerializeFMUstate/DeSerializeFMUstate) in the engine's sealed format
//! (`ringtire_sim::write_sealed`: magic `RTFMUST\0`, version, payload length, FNV-1a, then the
//! serde [`SavedState`]). The engine's own state is embedded as its `ringtire_sim::EngineState`.

use super::{CallResult, Data, FmiState, GUID, Instance, err};
use crate::setup::Setup;
use ringtire_sim::{EngineState, SlaveInputs, read_sealed, write_sealed};
use serde::{Deserialize, Serialize};

const SER_MAGIC: &[u8; 8] = b"RTFMUST\0";
/// 2: the serde [`SavedState`] in the sealed format, the engine state embedded as a value.
const SER_VERSION: u32 = 2;

/// What a serialised FMU state holds: [`Data`] without what is rebuilt from it (the engine's
/// matrices, the resolved road file, the outputs).
#[derive(Serialize, Deserialize)]
struct SavedState {
    /// The GUID of the FMU that wrote it (a state is only valid for the same variable table).
    guid: String,
    state: FmiState,
    time: f64,
    start_time: f64,
    last_successful_time: f64,
    stop_time: Option<f64>,
    wants_terminate: bool,
    inputs: SlaveInputs,
    input_der: SlaveInputs,
    setup: Setup,
    tire_file: String,
    road_profile_file: String,
    overrides: Vec<(String, f64)>,
    /// The engine's state when it is built for the current setup.
    engine: Option<EngineState>,
}

impl Instance {
    pub fn snapshot(&self) -> Data {
        self.data.clone()
    }

    pub fn restore(&mut self, s: &Data) {
        self.data = s.clone();
    }

    /// Versioned, checksummed byte image of `data`.
    pub fn serialize(data: &Data) -> CallResult<Vec<u8>> {
        let saved = SavedState {
            guid: GUID.to_string(),
            state: data.state,
            time: data.time,
            start_time: data.start_time,
            last_successful_time: data.last_successful_time,
            stop_time: data.stop_time,
            wants_terminate: data.wants_terminate,
            inputs: data.inputs,
            input_der: data.input_der,
            setup: data.setup.clone(),
            tire_file: data.tire_file.clone(),
            road_profile_file: data.road_profile_file.clone(),
            overrides: data
                .overrides
                .iter()
                .map(|(s, x)| (s.to_string(), *x))
                .collect(),
            engine: match &data.engine {
                Some(e) if !data.dirty => Some(e.snapshot_state()),
                _ => None,
            },
        };
        let mut w = Vec::with_capacity(4096);
        write_sealed(SER_MAGIC, SER_VERSION, &saved, &mut w)
            .map_err(|m| err(format!("serialize FMU state: {m}")))?;
        Ok(w)
    }

    /// Parse a byte image made by [`Self::serialize`]; rejects foreign, truncated, corrupted,
    /// other-version or other-GUID buffers.
    pub fn deserialize(&self, bytes: &[u8]) -> CallResult<Data> {
        let s: SavedState = read_sealed(SER_MAGIC, SER_VERSION, bytes)
            .map_err(|m| err(format!("serialized FMU state: {m}")))?;
        if s.guid != GUID {
            return Err(err(format!(
                "serialized FMU state: from an FMU with GUID {}, this is {GUID}",
                s.guid
            )));
        }
        let mut overrides = Vec::with_capacity(s.overrides.len());
        for (sym, x) in &s.overrides {
            let known = crate::variables::TIRE_PARAMS.iter().map(|&(k, _)| k);
            let Some(known) = known.into_iter().find(|k| k == sym) else {
                return Err(err(format!(
                    "serialized FMU state: unknown parameter \"{sym}\""
                )));
            };
            overrides.push((known, *x));
        }
        let mut data = Data::fresh(s.setup.params.clone());
        data.state = s.state;
        data.time = s.time;
        data.start_time = s.start_time;
        data.last_successful_time = s.last_successful_time;
        data.stop_time = s.stop_time;
        data.wants_terminate = s.wants_terminate;
        data.inputs = s.inputs;
        data.input_der = s.input_der;
        data.setup = s.setup;
        data.tire_file = s.tire_file;
        data.road_profile_file = s.road_profile_file;
        data.overrides = overrides;
        let Some(engine_state) = s.engine else {
            return Ok(data);
        };
        // rebuild the engine for the saved setup (this resolves the road file), then continue
        // from the saved engine state
        let mut tmp = Instance {
            name: self.name.clone(),
            data,
            resources: self.resources.clone(),
            log_fn: Box::new(|_, _, _| {}),
            debug_logging: false,
            categories: Vec::new(),
        };
        tmp.ensure_engine()?;
        let e = tmp
            .data
            .engine
            .as_mut()
            .ok_or_else(|| err("engine missing"))?;
        e.restore_state(&engine_state)
            .map_err(|m| err(format!("serialized FMU state: engine: {m}")))?;
        tmp.data.out = *e.outputs();
        tmp.data.out_complete = true;
        Ok(tmp.data)
    }
}
