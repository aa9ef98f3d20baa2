//! Value reference → table entry, per base type, in O(1). Built once per instance from the table.

use model_description::{BaseType, ModelInfo, ScalarVariable};

const NONE: u16 = u16::MAX;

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
    pub fn new(info: &'static ModelInfo) -> Self {
        let mut by_type: [Vec<u16>; 4] = Default::default();
        for (index, var) in info.variables.iter().enumerate() {
            let vr = var.value_reference;
            if vr >= DENSE_LIMIT || index >= NONE as usize {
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
