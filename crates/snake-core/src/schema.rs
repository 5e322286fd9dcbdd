//! JSON Schema pieces for the spellings of [`crate::spelling`] (feature `schemars`, with std).

extern crate std;

use schemars::{JsonSchema, Schema, SchemaGenerator, json_schema};
use std::vec::Vec;

/// A list of numbers whose length depends on `N` (the description says which).
pub(crate) type Values = Vec<f64>;

/// The variants of an enum that a document may write as a bare name (every parameter has a
/// default).
pub(crate) trait BareNames {
    /// The bare names, as the document spells them.
    const BARE_NAMES: &'static [&'static str];
}

impl BareNames for crate::Switching {
    const BARE_NAMES: &'static [&'static str] = &["sign", "saturation", "tanh"];
}

impl BareNames for crate::Adaptation {
    const BARE_NAMES: &'static [&'static str] = &["none", "friction"];
}

impl BareNames for crate::ControlLaw {
    const BARE_NAMES: &'static [&'static str] = &["sliding_mode", "linear", "pd"];
}

impl BareNames for crate::Integrator {
    const BARE_NAMES: &'static [&'static str] = &["rk4", "dormand_prince"];
}

impl BareNames for crate::ControlMode {
    const BARE_NAMES: &'static [&'static str] = &["continuous", "sampled"];
}

/// `T`'s own schema, or one of its bare variant names.
pub(crate) fn bare_or_tagged<T: JsonSchema + BareNames>(generator: &mut SchemaGenerator) -> Schema {
    let tagged = generator.subschema_for::<T>();
    json_schema!({
        "anyOf": [
            tagged,
            {
                "type": "string",
                "enum": T::BARE_NAMES,
                "description": "A variant by name alone: its parameters take their defaults."
            }
        ]
    })
}

/// A list of waypoints `[x, y]` (the description says how many).
pub(crate) type Points = Vec<[f64; 2]>;
