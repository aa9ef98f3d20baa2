//! What every FMI adapter does with the variable table, whatever its version: find a variable by
//! value reference and type in O(1) ([`VrLookup`]), make a fresh model with the table's start
//! values ([`fresh_model`]), check parameters and inputs against their declared ranges before
//! initialisation ends ([`check_ranges`]), and frame a serialised FMU state ([`frame`],
//! [`unframe`]). `fmi2` and `fmi3` both use these, so the two versions cannot drift apart.

use model_description::{
    BaseType, Causality, Initial, ModelInfo, ScalarVariable, VarType, Variability, checks,
};

use crate::Model;

const NONE: u16 = u16::MAX;

/// Value reference → table entry, per base type, in O(1). Built once per instance from the table.
#[derive(Debug, Clone)]
pub struct VrLookup {
    info: &'static ModelInfo,
    /// One dense vector per base type, indexed by value reference, holding the table index.
    by_type: [Vec<u16>; 4],
}

const fn slot(base: BaseType) -> usize {
    match base {
        BaseType::Real => 0,
        BaseType::Integer => 1,
        BaseType::Boolean => 2,
        BaseType::String => 3,
    }
}

/// Value references above this are not indexed densely (tables here are small); they are
/// looked up by a linear search instead, which stays correct for any table.
const DENSE_LIMIT: u32 = 65_536;

impl VrLookup {
    /// Every variable of the table that `keep` accepts (an FMI 2.0 adapter leaves out the
    /// FMI 3.0-only event-indicator variables).
    pub fn new(info: &'static ModelInfo, keep: impl Fn(&ScalarVariable) -> bool) -> Self {
        let mut by_type: [Vec<u16>; 4] = Default::default();
        for (index, var) in info.variables.iter().enumerate() {
            let vr = var.value_reference;
            if vr >= DENSE_LIMIT || index >= NONE as usize || !keep(var) {
                continue;
            }
            let table = &mut by_type[slot(var.base_type())];
            if table.len() <= vr as usize {
                table.resize(vr as usize + 1, NONE);
            }
            table[vr as usize] = index as u16;
        }
        Self { info, by_type }
    }

    /// The variable with this value reference and base type.
    #[inline]
    pub fn find(&self, vr: u32, base: BaseType) -> Option<&'static ScalarVariable> {
        let info: &'static ModelInfo = self.info;
        match self.by_type[slot(base)].get(vr as usize) {
            Some(&i) if i != NONE => Some(&info.variables[i as usize]),
            _ if vr >= DENSE_LIMIT => info.variable(vr, base),
            _ => None,
        }
    }
}

/// A new model with every parameter and input at the table's start value.
pub fn fresh_model<M: Model>() -> Result<M, String> {
    let mut model = M::new();
    for var in M::info().variables {
        if !matches!(var.causality, Causality::Parameter | Causality::Input)
            || var.variability == Variability::Constant
        {
            continue;
        }
        let vr = [var.value_reference];
        let result = match var.var_type {
            VarType::Real { start: Some(v), .. } => model.set_float64(&vr, &[v]),
            VarType::Integer { start: Some(v), .. } | VarType::Enumeration { start: Some(v), .. } => {
                model.set_int32(&vr, &[v])
            }
            VarType::Boolean { start: Some(v) } => model.set_boolean(&vr, &[v]),
            VarType::String { start: Some(v) } => model.set_string(&vr, &[v]),
            _ => Ok(()),
        };
        result.map_err(|e| {
            format!(
                "start value of '{}' rejected by the model: {}",
                var.name, e.message
            )
        })?;
    }
    Ok(model)
}

/// Every parameter and input that declares a `min`/`max` in the table, within it.
pub fn check_ranges<M: Model>(model: &M) -> Result<(), String> {
    for var in M::info().variables {
        if !matches!(var.causality, Causality::Parameter | Causality::Input) || !checks::has_range(var) {
            continue;
        }
        let vr = [var.value_reference];
        match var.var_type {
            VarType::Real { .. } => {
                let mut v = [0.0];
                model.get_float64(&vr, &mut v).map_err(|e| e.message)?;
                checks::check_range_f64(var, v[0])?;
            }
            VarType::Integer { .. } => {
                let mut v = [0];
                model.get_int32(&vr, &mut v).map_err(|e| e.message)?;
                checks::check_range_i32(var, v[0])?;
            }
            _ => {}
        }
    }
    Ok(())
}

/// Where an instance stands, as far as setting a variable goes: what both adapters map their
/// state to before asking [`why_not_settable`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SetPhase {
    /// After instantiation, before initialisation.
    Instantiated,
    /// Initialization Mode.
    Initialization,
    /// Model Exchange's continuous-time mode.
    ContinuousTime,
    /// Any other state after initialisation (step mode, event mode, …).
    Initialised,
}

/// Why `var` may not be set in `phase` (FMI 2.0 §2.2.7, §3.2.3, §4.2.4; FMI 3.0 §2.4.7.4 and
/// its state tables), or `None` if it may. Both adapters word a refusal as
/// `{function}: cannot set '{name}' now: {reason}` with this reason.
pub fn why_not_settable(var: &ScalarVariable, phase: SetPhase) -> Option<&'static str> {
    match (var.causality, var.variability) {
        (_, Variability::Constant) => Some("it is a constant"),
        (Causality::Output, _) => Some("it is an output"),
        (Causality::CalculatedParameter, _) => Some("it is a calculated parameter"),
        (Causality::Local, _) => Some("it is a local variable"),
        (Causality::Independent, _) => Some("it is the independent variable"),
        (Causality::Input, variability) => (phase == SetPhase::ContinuousTime
            && variability != Variability::Continuous)
            .then_some("in continuous-time mode only continuous inputs may be set"),
        (Causality::Parameter, variability) => match phase {
            SetPhase::Instantiated => (!matches!(var.initial, Some(Initial::Exact | Initial::Approx) | None))
                .then_some("its initial value is calculated"),
            SetPhase::Initialization => {
                (!matches!(var.initial, Some(Initial::Exact) | None)).then_some("its initial is not exact")
            }
            _ if variability != Variability::Tunable => {
                Some("it is a non-tunable parameter and initialisation is over")
            }
            SetPhase::ContinuousTime => {
                Some("a tunable parameter may be set in event mode only, not in continuous-time mode")
            }
            SetPhase::Initialised => None,
        },
    }
}

/// `Err("{function}: cannot set '{name}' now: {reason}")` when [`why_not_settable`] gives a
/// reason: the message of both adapters.
pub fn check_settable(function: &str, var: &ScalarVariable, phase: SetPhase) -> Result<(), String> {
    match why_not_settable(var, phase) {
        None => Ok(()),
        Some(reason) => Err(format!("{function}: cannot set '{}' now: {reason}", var.name)),
    }
}

/// The check the table makes of a value before it is set, the same in every adapter
/// (`model_description::checks`): a Float64 input must be finite; once initialisation is over, a
/// value (an input, a tunable parameter) must lie within the table's `min`/`max`. Before that,
/// the ranges of all parameters and inputs are checked together when initialisation ends
/// ([`check_ranges`]), so that parameters may pass through other values while they are set.
pub trait CheckedValue: std::fmt::Debug {
    fn check(&self, _var: &ScalarVariable, _phase: SetPhase) -> Result<(), String> {
        Ok(())
    }
}
const fn initialised(phase: SetPhase) -> bool {
    matches!(phase, SetPhase::ContinuousTime | SetPhase::Initialised)
}
impl CheckedValue for f64 {
    fn check(&self, var: &ScalarVariable, phase: SetPhase) -> Result<(), String> {
        checks::check_input_f64(var, *self)?;
        if initialised(phase) {
            checks::check_range_f64(var, *self)?;
        }
        Ok(())
    }
}
impl CheckedValue for i32 {
    fn check(&self, var: &ScalarVariable, phase: SetPhase) -> Result<(), String> {
        if initialised(phase) {
            checks::check_range_i32(var, *self)?;
        }
        Ok(())
    }
}
impl CheckedValue for bool {}
impl CheckedValue for &str {}

fn fnv1a64(bytes: &[u8]) -> u64 {
    let mut hash: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        hash ^= u64::from(b);
        hash = hash.wrapping_mul(0x0000_0100_0000_01b3);
    }
    hash
}

/// The frame of a serialised FMU state (all integers little-endian):
/// `magic` (8) · format version u16 · GUID length u16 · GUID bytes · payload length u32 ·
/// payload · FNV-1a 64 checksum of everything before it (8).
pub fn frame(magic: &[u8; 8], version: u16, guid: &str, payload: &[u8]) -> Result<Vec<u8>, String> {
    let guid_len = u16::try_from(guid.len()).map_err(|_| "GUID too long".to_string())?;
    let payload_len = u32::try_from(payload.len()).map_err(|_| "FMU state too large".to_string())?;
    let mut out = Vec::with_capacity(8 + 2 + 2 + guid.len() + 4 + payload.len() + 8);
    out.extend_from_slice(magic);
    out.extend_from_slice(&version.to_le_bytes());
    out.extend_from_slice(&guid_len.to_le_bytes());
    out.extend_from_slice(guid.as_bytes());
    out.extend_from_slice(&payload_len.to_le_bytes());
    out.extend_from_slice(payload);
    let checksum = fnv1a64(&out);
    out.extend_from_slice(&checksum.to_le_bytes());
    Ok(out)
}

/// A little cursor that turns "ran out of bytes" into a message.
struct Reader<'a> {
    bytes: &'a [u8],
    at: usize,
}

impl<'a> Reader<'a> {
    fn take(&mut self, n: usize, what: &str) -> Result<&'a [u8], String> {
        let end = self
            .at
            .checked_add(n)
            .filter(|&e| e <= self.bytes.len())
            .ok_or_else(|| {
                format!(
                    "serialized FMU state is truncated: {} bytes, cut off in the {what}",
                    self.bytes.len()
                )
            })?;
        let slice = &self.bytes[self.at..end];
        self.at = end;
        Ok(slice)
    }
    fn u16(&mut self, what: &str) -> Result<u16, String> {
        let b = self.take(2, what)?;
        Ok(u16::from_le_bytes([b[0], b[1]]))
    }
    fn u32(&mut self, what: &str) -> Result<u32, String> {
        let b = self.take(4, what)?;
        Ok(u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
    }
}

/// The payload of a frame written by [`frame`] with the same `magic`, `version` and `guid`; a
/// buffer of another FMU (GUID), of another format version, cut short or altered is refused with
/// a message saying which.
pub fn unframe<'a>(bytes: &'a [u8], magic: &[u8; 8], version: u16, guid: &str) -> Result<&'a [u8], String> {
    let mut r = Reader { bytes, at: 0 };
    if r.take(magic.len(), "magic")? != magic {
        return Err("these bytes are not a serialized FMU state of this toolkit (bad magic)".into());
    }
    let theirs = r.u16("format version")?;
    if theirs != version {
        return Err(format!(
            "serialized FMU state has format version {theirs}, this FMU reads {version}"
        ));
    }
    let guid_len = r.u16("GUID length")? as usize;
    let their_guid = r.take(guid_len, "GUID")?;
    if their_guid != guid.as_bytes() {
        return Err(format!(
            "serialized FMU state belongs to another FMU (GUID {}), this FMU's GUID is {guid}",
            String::from_utf8_lossy(their_guid)
        ));
    }
    let payload_len = r.u32("payload length")? as usize;
    let payload = r.take(payload_len, "payload")?;
    let body_end = r.at;
    let c = r.take(8, "checksum")?;
    let checksum = u64::from_le_bytes([c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7]]);
    if r.at != bytes.len() {
        return Err(format!(
            "serialized FMU state has {} unexpected trailing bytes",
            bytes.len() - r.at
        ));
    }
    if fnv1a64(&bytes[..body_end]) != checksum {
        return Err("serialized FMU state is corrupted (checksum mismatch)".into());
    }
    Ok(payload)
}

/// `value` (an FMU state's snapshot) encoded with postcard into a [`frame`].
pub fn encode_state<T: serde::Serialize>(
    magic: &[u8; 8],
    version: u16,
    guid: &str,
    value: &T,
) -> Result<Vec<u8>, String> {
    let payload = postcard::to_allocvec(value).map_err(|e| format!("cannot encode the FMU state: {e}"))?;
    frame(magic, version, guid, &payload)
}

/// The value [`encode_state`] framed with the same `magic`, `version` and `guid` (see [`unframe`]).
pub fn decode_state<T: serde::de::DeserializeOwned>(
    bytes: &[u8],
    magic: &[u8; 8],
    version: u16,
    guid: &str,
) -> Result<T, String> {
    let payload = unframe(bytes, magic, version, guid)?;
    postcard::from_bytes(payload).map_err(|e| format!("serialized FMU state cannot be decoded: {e}"))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Seen to fail with the `Tunable` guard of the parameters' arm removed (a fixed parameter
    /// was settable after initialisation), and with `initialised` always false (e = 1.5 was
    /// accepted in step mode).
    #[test]
    fn who_may_be_set_when_is_one_rule_for_every_adapter() {
        use SetPhase::*;
        let fixed = ScalarVariable::real("k", 1).parameter().start(1.0);
        let tunable = ScalarVariable::real("g", 2).tunable_parameter().start(1.0);
        let input = ScalarVariable::real("u", 3).input().start(0.0);
        let discrete_input = ScalarVariable::integer("n", 4).input().start_int(0);
        let output = ScalarVariable::real("y", 5).output();
        let reason = |v: &ScalarVariable, p| why_not_settable(v, p).unwrap_or("settable");
        assert_eq!(reason(&fixed, Instantiated), "settable");
        assert_eq!(reason(&fixed, Initialization), "settable");
        assert_eq!(
            reason(&fixed, Initialised),
            "it is a non-tunable parameter and initialisation is over"
        );
        assert_eq!(reason(&tunable, Initialised), "settable");
        assert!(reason(&tunable, ContinuousTime).contains("event mode only"));
        assert_eq!(reason(&input, ContinuousTime), "settable");
        assert!(reason(&discrete_input, ContinuousTime).contains("only continuous inputs"));
        for phase in [Instantiated, Initialization, ContinuousTime, Initialised] {
            assert_eq!(reason(&output, phase), "it is an output");
        }
        assert_eq!(
            1.0f64
                .check(&input, Instantiated)
                .and(f64::NAN.check(&input, Instantiated))
                .unwrap_err(),
            "u = NaN: must be finite (an input)"
        );
        f64::NAN.check(&fixed, Instantiated).unwrap();
        // Ranges: at the end of initialisation for what is set before, at the set after it.
        let bounded = ScalarVariable::real("e", 6)
            .tunable_parameter()
            .start(0.5)
            .min(0.0)
            .max(1.0);
        let count = ScalarVariable::integer("m", 7)
            .input()
            .start_int(1)
            .range_int(1, 3);
        1.5f64.check(&bounded, Initialization).unwrap();
        assert_eq!(
            1.5f64.check(&bounded, Initialised).unwrap_err(),
            "e = 1.5: must be <= 1 (its max)"
        );
        0.0f64.check(&bounded, Initialised).unwrap();
        0i32.check(&count, Instantiated).unwrap();
        assert_eq!(
            0i32.check(&count, ContinuousTime).unwrap_err(),
            "m = 0: must be >= 1 (its min)"
        );
        assert_eq!(
            check_settable("fmi2SetReal", &output, Initialised).unwrap_err(),
            "fmi2SetReal: cannot set 'y' now: it is an output"
        );
    }

    /// Seen to fail with the checksum left out of `unframe`'s checks (the flipped byte passed).
    #[test]
    fn a_frame_round_trips_and_every_alteration_is_named() {
        let magic = b"TESTFMU\x01";
        let bytes = frame(magic, 7, "{g}", b"payload").unwrap();
        assert_eq!(unframe(&bytes, magic, 7, "{g}").unwrap(), b"payload");
        assert!(
            unframe(&bytes, magic, 8, "{g}")
                .unwrap_err()
                .contains("format version 7")
        );
        assert!(
            unframe(&bytes, magic, 7, "{h}")
                .unwrap_err()
                .contains("another FMU")
        );
        assert!(
            unframe(&bytes, b"OTHERFMU", 7, "{g}")
                .unwrap_err()
                .contains("bad magic")
        );
        assert!(
            unframe(&bytes[..bytes.len() - 1], magic, 7, "{g}")
                .unwrap_err()
                .contains("truncated")
        );
        let mut flipped = bytes.clone();
        flipped[20] ^= 1;
        assert!(
            unframe(&flipped, magic, 7, "{g}")
                .unwrap_err()
                .contains("checksum")
        );
        let mut longer = bytes;
        longer.push(0);
        assert!(
            unframe(&longer, magic, 7, "{g}")
                .unwrap_err()
                .contains("trailing")
        );
    }
}
