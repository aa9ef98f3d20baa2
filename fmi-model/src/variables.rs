//! One declaration per variable: [`variables!`](crate::variables!) turns a list of entries — type,
//! value-reference constant and number, name, binding to the model, and the table attributes —
//! into the three things that were written apart before: the `vr` constants, the
//! `ScalarVariable` slice of the [`ModelInfo`](model_description::ModelInfo) table, and the
//! get/set dispatch ([`Bindings`]). [`bound_accessors!`](crate::bound_accessors!) then gives the
//! slice-wise getters and setters of [`Model`](crate::Model) from those bindings.
//!
//! ```
//! use fmi_model::{Bindings, ModelResult};
//! use fmi_model::model_description::ScalarVariable;
//!
//! #[derive(Default)]
//! struct Tank { area: f64, level: f64, inflow: f64, cells: i32, heated: bool, label: String }
//!
//! impl Tank {
//!     fn outflow(&self) -> ModelResult<f64> { Ok(0.5 * self.level) }
//! }
//!
//! fmi_model::variables! {
//!     model: Tank;
//!     /// Value references.
//!     pub mod vr;
//!     /// Every variable of the tank.
//!     pub const VARIABLES;
//!
//!     real INFLOW = 1, "inflow", set(inflow), |v| v.input().start(0.0).unit("m3/s");
//!     real OUTFLOW = 2, "outflow", get(outflow), |v| v.output().unit("m3/s");
//!     real AREA = 3, "area", set(area), |v| v.parameter().start(1.0).min(0.0);
//!     integer CELLS = 4, "cells", set(cells), |v| v.parameter().start_int(2).range_int(1, 9);
//!     boolean HEATED = 5, "heated", set(heated), |v| v.parameter().start_bool(false);
//!     string LABEL = 6, "label", set(label), |v| v.parameter().start_str("tank");
//! }
//!
//! let mut tank = Tank { level: 4.0, ..Tank::default() };
//! assert_eq!(VARIABLES[1].name, "outflow");
//! assert_eq!(VARIABLES[1].value_reference, vr::OUTFLOW);
//! *tank.float64_mut(vr::AREA).unwrap() = 2.5;
//! assert_eq!(tank.area, 2.5);
//! assert_eq!(tank.float64(vr::OUTFLOW).unwrap().unwrap(), 2.0);
//! assert!(tank.float64_mut(vr::OUTFLOW).is_none(), "an output has no place to write");
//! assert!(tank.int32(vr::AREA).is_none(), "area is no Int32");
//! ```
//!
//! An entry is `TYPE CONST = VR, "name", BINDING, |v| TABLE;` where
//! - `TYPE` is `real` (Float64), `integer` (Int32), `boolean` or `string`;
//! - `CONST = VR` becomes `pub const CONST: u32 = VR;` in the named module (doc comments on the
//!   entry go to the constant);
//! - `BINDING` is `set(path)`, a place of the model (`self.path`, e.g. `params.nominal.j` or
//!   `lambda[0]`) that is read and written, or `get(method rest)`, a value read from
//!   `self.method()` (a `ModelResult` of something) through `rest` (e.g. `get(outputs.theta)`
//!   reads `self.outputs()?.theta`, `get(state_derivatives[2])` the third of them);
//!   a `get` variable has no place: it cannot be set;
//! - `|v| TABLE` gives the table entry from `v`, the `ScalarVariable` of that type, name and
//!   value reference (`v.output().unit("rad")`, or a helper `|v| param(v, 1.0, "s", "…")`).
//!
//! The table keeps the order of the entries. Two entries with the same value reference are a
//! compile error (a `const` assertion the macro emits).

/// The get/set dispatch [`variables!`](crate::variables!) generates for a model: per base type,
/// the value of a variable (`None`: no variable of that type has this value reference) and the
/// place a settable one is written to (`None` also for a read-only variable, e.g. an output).
pub trait Bindings {
    fn float64(&self, vr: u32) -> Option<crate::ModelResult<f64>>;
    fn float64_mut(&mut self, vr: u32) -> Option<&mut f64>;
    fn int32(&self, vr: u32) -> Option<crate::ModelResult<i32>>;
    fn int32_mut(&mut self, vr: u32) -> Option<&mut i32>;
    fn boolean(&self, vr: u32) -> Option<crate::ModelResult<bool>>;
    fn boolean_mut(&mut self, vr: u32) -> Option<&mut bool>;
    fn string(&self, vr: u32) -> Option<crate::ModelResult<String>>;
    fn string_mut(&mut self, vr: u32) -> Option<&mut String>;
}

/// `values[i]` = the bound value of `vrs[i]`; the first value reference without a binding of
/// this type (`kind`) is an error that names it.
pub fn get_bound<M, T>(
    model: &M,
    kind: &str,
    vrs: &[u32],
    values: &mut [T],
    value: fn(&M, u32) -> Option<crate::ModelResult<T>>,
) -> crate::ModelResult {
    crate::get_each(vrs, values, |vr| {
        value(model, vr).unwrap_or_else(|| Err(no_variable(kind, "", vr)))
    })
}

/// Writes `values[i]` to the place of `vrs[i]`, in order; the first value reference without a
/// settable binding of this type is an error that names it (the values before it are set).
pub fn set_bound<M, T, V: Clone + Into<T>>(
    model: &mut M,
    kind: &str,
    vrs: &[u32],
    values: &[V],
    place: for<'a> fn(&'a mut M, u32) -> Option<&'a mut T>,
) -> crate::ModelResult {
    for (&vr, v) in vrs.iter().zip(values) {
        let slot = place(model, vr).ok_or_else(|| no_variable(kind, "settable ", vr))?;
        *slot = v.clone().into();
    }
    Ok(())
}

fn no_variable(kind: &str, what: &str, vr: u32) -> crate::ModelError {
    crate::ModelError::error(format!("no {what}{kind} variable with value reference {vr}"))
}

/// One value at a time, through a model's slice-wise getters and setters: for in-process use
/// and tests (`m.get_real(vr::THETA)?`), for every [`Model`](crate::Model).
pub trait OneValue: crate::Model {
    fn get_real(&self, vr: u32) -> crate::ModelResult<f64> {
        let mut v = [0.0];
        self.get_float64(&[vr], &mut v).map(|()| v[0])
    }
    fn set_real(&mut self, vr: u32, value: f64) -> crate::ModelResult {
        self.set_float64(&[vr], &[value])
    }
    fn get_integer(&self, vr: u32) -> crate::ModelResult<i32> {
        let mut v = [0];
        self.get_int32(&[vr], &mut v).map(|()| v[0])
    }
    fn set_integer(&mut self, vr: u32, value: i32) -> crate::ModelResult {
        self.set_int32(&[vr], &[value])
    }
    fn get_bool(&self, vr: u32) -> crate::ModelResult<bool> {
        let mut v = [false];
        self.get_boolean(&[vr], &mut v).map(|()| v[0])
    }
    fn set_bool(&mut self, vr: u32, value: bool) -> crate::ModelResult {
        self.set_boolean(&[vr], &[value])
    }
}

impl<M: crate::Model> OneValue for M {}

/// The value-reference constants, the `ScalarVariable` table and the [`Bindings`] of a model from
/// one entry per variable; see [the module](mod@crate::variables) for the syntax.
#[macro_export]
macro_rules! variables {
    (
        model: $model:ty;
        $(#[$mod_attr:meta])* $mod_vis:vis mod $vr_mod:ident;
        $(#[$table_attr:meta])* $table_vis:vis const $table:ident;
        $(
            $(#[$attr:meta])*
            $kind:ident $konst:ident = $vr:literal, $name:literal, $bind:ident ( $($path:tt)* ),
            |$v:ident| $entry:expr;
        )*
    ) => {
        $(#[$mod_attr])*
        $mod_vis mod $vr_mod {
            $( $(#[$attr])* pub const $konst: u32 = $vr; )*
        }

        $(#[$table_attr])*
        $table_vis const $table: &[$crate::model_description::ScalarVariable] = &[
            $({
                let $v = $crate::variables!(@new $kind, $name, $vr_mod::$konst);
                $entry
            },)*
        ];

        // Two entries with one value reference would shadow each other in the dispatch.
        const _: () = {
            let vrs: &[u32] = &[$($vr_mod::$konst),*];
            let mut i = 0;
            while i < vrs.len() {
                let mut j = i + 1;
                while j < vrs.len() {
                    assert!(vrs[i] != vrs[j], "two variables of the table share a value reference");
                    j += 1;
                }
                i += 1;
            }
        };

        impl $crate::variables::Bindings for $model {
            $crate::variables!(@pair $vr_mod [$($konst $kind $bind($($path)*))*] real, float64, float64_mut, f64);
            $crate::variables!(@pair $vr_mod [$($konst $kind $bind($($path)*))*] integer, int32, int32_mut, i32);
            $crate::variables!(@pair $vr_mod [$($konst $kind $bind($($path)*))*] boolean, boolean, boolean_mut, bool);
            $crate::variables!(@pair $vr_mod [$($konst $kind $bind($($path)*))*] string, string, string_mut, String);
        }
    };

    // The two methods of one type: every entry has an arm, those of other types give `None`.
    (@pair $vr_mod:ident [$($konst:ident $kind:ident $bind:ident($($path:tt)*))*]
        $want:ident, $get:ident, $place:ident, $t:ty) => {
        fn $get(&self, vr: u32) -> Option<$crate::ModelResult<$t>> {
            match vr {
                $( $vr_mod::$konst => $crate::variables!(@get $want, $kind, self, $bind($($path)*)), )*
                _ => None,
            }
        }
        fn $place(&mut self, vr: u32) -> Option<&mut $t> {
            match vr {
                $( $vr_mod::$konst => $crate::variables!(@place $want, $kind, self, $bind($($path)*)), )*
                _ => None,
            }
        }
    };

    // The table entry's constructor of each type.
    (@new real, $name:literal, $vr:expr) => { $crate::model_description::ScalarVariable::real($name, $vr) };
    (@new integer, $name:literal, $vr:expr) => { $crate::model_description::ScalarVariable::integer($name, $vr) };
    (@new boolean, $name:literal, $vr:expr) => { $crate::model_description::ScalarVariable::boolean($name, $vr) };
    (@new string, $name:literal, $vr:expr) => { $crate::model_description::ScalarVariable::string($name, $vr) };
    (@new $other:ident, $name:literal, $vr:expr) => {
        compile_error!(concat!(
            "variable ", $name, ": type `", stringify!($other),
            "` is not one of real, integer, boolean, string"
        ))
    };

    // Reading: the dispatch of type `want` serves the entries of type `want` only.
    (@get string, string, $m:ident, set($($path:tt)*)) => { Some(Ok($m.$($path)*.clone())) };
    (@get real, real, $m:ident, set($($path:tt)*)) => { Some(Ok($m.$($path)*)) };
    (@get integer, integer, $m:ident, set($($path:tt)*)) => { Some(Ok($m.$($path)*)) };
    (@get boolean, boolean, $m:ident, set($($path:tt)*)) => { Some(Ok($m.$($path)*)) };
    (@get real, real, $m:ident, get($view:ident $($rest:tt)*)) => {
        Some($m.$view().map(|view| view $($rest)*))
    };
    (@get integer, integer, $m:ident, get($view:ident $($rest:tt)*)) => {
        Some($m.$view().map(|view| view $($rest)*))
    };
    (@get boolean, boolean, $m:ident, get($view:ident $($rest:tt)*)) => {
        Some($m.$view().map(|view| view $($rest)*))
    };
    (@get string, string, $m:ident, get($view:ident $($rest:tt)*)) => {
        Some($m.$view().map(|view| view $($rest)*.clone()))
    };
    (@get $want:ident, $kind:ident, $m:ident, set($($path:tt)*)) => { None };
    (@get $want:ident, $kind:ident, $m:ident, get($($path:tt)*)) => { None };
    (@get $want:ident, $kind:ident, $m:ident, $bind:ident($($path:tt)*)) => {
        compile_error!(concat!(
            "binding `", stringify!($bind), "(…)`: a variable is bound by set(path) or get(method…)"
        ))
    };

    // Writing: only `set` bindings have a place.
    (@place real, real, $m:ident, set($($path:tt)*)) => { Some(&mut $m.$($path)*) };
    (@place integer, integer, $m:ident, set($($path:tt)*)) => { Some(&mut $m.$($path)*) };
    (@place boolean, boolean, $m:ident, set($($path:tt)*)) => { Some(&mut $m.$($path)*) };
    (@place string, string, $m:ident, set($($path:tt)*)) => { Some(&mut $m.$($path)*) };
    (@place $want:ident, $kind:ident, $m:ident, $($bind:tt)*) => { None };
}

/// The slice-wise getters and setters of [`Model`](crate::Model) from the model's
/// [`Bindings`] (the ones [`variables!`](crate::variables!) generates), inside `impl Model`:
/// ```text
/// fmi_model::bound_accessors!(after_set = changed);   // fn changed(&mut self), after every set
/// ```
/// `after_set` runs after each setter call, also when one of its value references was refused,
/// so that whatever the model derives from its variables (caches, a copy of an input) is brought
/// up to date with what was written.
#[macro_export]
macro_rules! bound_accessors {
    (after_set = $after:ident) => {
        $crate::bound_accessors!(@pair $after, get_float64, set_float64, f64, f64, "Float64", float64, float64_mut);
        $crate::bound_accessors!(@pair $after, get_int32, set_int32, i32, i32, "Int32", int32, int32_mut);
        $crate::bound_accessors!(@pair $after, get_boolean, set_boolean, bool, bool, "Boolean", boolean, boolean_mut);
        $crate::bound_accessors!(@pair $after, get_string, set_string, String, &str, "String", string, string_mut);
    };
    (@pair $after:ident, $get:ident, $set:ident, $out:ty, $in:ty, $kind:literal, $value:ident, $place:ident) => {
        fn $get(&self, vrs: &[u32], values: &mut [$out]) -> $crate::ModelResult {
            $crate::variables::get_bound(self, $kind, vrs, values, <Self as $crate::variables::Bindings>::$value)
        }
        fn $set(&mut self, vrs: &[u32], values: &[$in]) -> $crate::ModelResult {
            let result =
                $crate::variables::set_bound(self, $kind, vrs, values, <Self as $crate::variables::Bindings>::$place);
            self.$after();
            result
        }
    };
}

#[cfg(test)]
pub(crate) mod tests {
    use crate::{Bindings, Log, Model, ModelResult, StepOutcome};
    use model_description::ModelInfo;
    use serde::{Deserialize, Serialize};

    #[derive(Debug, Clone, Default, Serialize, Deserialize)]
    pub(crate) struct Toy {
        gains: [f64; 2],
        input: f64,
        count: i32,
        on: bool,
        label: String,
        /// How often `after_set` ran.
        changes: u32,
    }

    impl Toy {
        fn doubled(&self) -> ModelResult<[f64; 2]> {
            if self.input.is_nan() {
                return Err(crate::ModelError::error("input is NaN"));
            }
            Ok([2.0 * self.input, 2.0 * self.gains[1]])
        }
        fn parity(&self) -> ModelResult<i32> {
            Ok(self.count % 2)
        }
        fn changed(&mut self) {
            self.changes += 1;
        }
    }

    crate::variables! {
        model: Toy;
        pub mod vr;
        const VARIABLES;

        /// The first gain.
        real GAIN0 = 100, "gain0", set(gains[0]), |v| v.parameter().start(1.5).min(0.0);
        real GAIN1 = 101, "gain1", set(gains[1]), |v| v.parameter().start(2.5);
        real U = 1, "u", set(input), |v| v.input().start(0.0);
        real Y = 10, "y", get(doubled[0]), |v| v.output().describe("2*u");
        real Y1 = 11, "y1", get(doubled[1]), |v| v.output();
        integer COUNT = 102, "count", set(count), |v| v.parameter().start_int(3).range_int(0, 9);
        integer PARITY = 12, "parity", get(parity), |v| v.output();
        boolean ON = 103, "on", set(on), |v| v.parameter().start_bool(true);
        string LABEL = 104, "label", set(label), |v| v.parameter().start_str("toy");
    }

    static INFO: ModelInfo = ModelInfo {
        model_name: "toy",
        model_identifier: "toy",
        description: "",
        author: "",
        version: "0",
        generation_tool: "",
        variables: VARIABLES,
        enumeration_types: &[],
        real_types: &[],
        log_categories: &[],
        default_experiment: model_description::DefaultExperiment {
            start_time: 0.0,
            stop_time: 1.0,
            tolerance: None,
            step_size: 0.1,
        },
        capabilities: model_description::ModelCapabilities::DEFAULT,
        model_exchange: None,
    };

    impl Model for Toy {
        fn info() -> &'static ModelInfo {
            &INFO
        }
        fn new() -> Self {
            Toy::default()
        }
        crate::bound_accessors!(after_set = changed);
        fn exit_initialization(&mut self, _log: &mut Log) -> ModelResult {
            Ok(())
        }
        fn do_step(&mut self, t: f64, h: f64, _log: &mut Log) -> ModelResult<StepOutcome> {
            Ok(StepOutcome::completed(t + h))
        }
    }

    /// Seen to fail with the `@get real, real, …, get(…)` rule removed (`y` then has no
    /// Float64 binding) and, in the next test, with `after_set` left out of `set_float64`.
    #[test]
    fn one_entry_gives_the_constant_the_table_row_and_the_binding() {
        assert_eq!((vr::GAIN0, vr::Y, vr::LABEL), (100, 10, 104));
        let names: Vec<_> = VARIABLES.iter().map(|v| (v.name, v.value_reference)).collect();
        assert_eq!(
            names,
            [
                ("gain0", 100),
                ("gain1", 101),
                ("u", 1),
                ("y", 10),
                ("y1", 11),
                ("count", 102),
                ("parity", 12),
                ("on", 103),
                ("label", 104)
            ]
        );
        let gain0 = ScalarVariable::real("gain0", 100).parameter().start(1.5).min(0.0);
        assert_eq!(VARIABLES[0], gain0);
        assert_eq!(
            VARIABLES[5],
            ScalarVariable::integer("count", 102)
                .parameter()
                .start_int(3)
                .range_int(0, 9)
        );
        assert_eq!(VARIABLES[7].base_type(), model_description::BaseType::Boolean);
        assert_eq!(VARIABLES[8].base_type(), model_description::BaseType::String);

        // Every start value through the generated setters (what the adapters do first).
        let mut toy: Toy = crate::table::fresh_model().unwrap();
        assert_eq!(toy.gains, [1.5, 2.5]);
        assert_eq!((toy.count, toy.on, toy.label.as_str()), (3, true, "toy"));
        assert!(toy.changes >= 6, "after_set ran after each set ({})", toy.changes);

        toy.set_float64(&[vr::U, vr::GAIN1], &[4.0, 0.5]).unwrap();
        let mut y = [0.0; 4];
        toy.get_float64(&[vr::Y, vr::Y1, vr::U, vr::GAIN0], &mut y)
            .unwrap();
        assert_eq!(y, [8.0, 1.0, 4.0, 1.5]);
        let mut n = [0; 2];
        toy.get_int32(&[vr::COUNT, vr::PARITY], &mut n).unwrap();
        assert_eq!(n, [3, 1]);
        toy.set_boolean(&[vr::ON], &[false]).unwrap();
        toy.set_string(&[vr::LABEL], &["other"]).unwrap();
        let mut b = [true];
        toy.get_boolean(&[vr::ON], &mut b).unwrap();
        let mut s = [String::new()];
        toy.get_string(&[vr::LABEL], &mut s).unwrap();
        assert_eq!((b[0], s[0].as_str()), (false, "other"));
    }

    /// Seen to fail with `after_set` left out of `set_float64` (`changes` stayed 0).
    #[test]
    fn a_value_reference_of_another_type_or_a_read_only_variable_is_refused_by_name() {
        let mut toy = Toy::new();
        assert!(toy.float64_mut(vr::Y).is_none());
        assert!(toy.int32_mut(vr::PARITY).is_none());
        assert!(toy.float64(vr::COUNT).is_none());
        assert!(toy.int32(vr::GAIN0).is_none());
        assert!(toy.boolean(vr::LABEL).is_none() && toy.string(vr::ON).is_none());
        let err = toy.set_float64(&[vr::U, vr::Y], &[1.0, 2.0]).unwrap_err();
        assert_eq!(
            err.message,
            "no settable Float64 variable with value reference 10"
        );
        assert_eq!(toy.input, 1.0, "the values before the refused one are set");
        assert_eq!(toy.changes, 1, "after_set runs also when a set is refused");
        let err = toy.get_int32(&[vr::GAIN0], &mut [0]).unwrap_err();
        assert_eq!(err.message, "no Int32 variable with value reference 100");
        // A failing view is the model's error, passed on.
        toy.input = f64::NAN;
        let err = toy.get_float64(&[vr::Y], &mut [0.0]).unwrap_err();
        assert_eq!(err.message, "input is NaN");
    }

    use model_description::ScalarVariable;
}
