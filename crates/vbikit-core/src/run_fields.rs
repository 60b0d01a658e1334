//! The fields every vehicle run shares, declared once: how a vehicle (or a train of wagons)
//! moves along the carrier — speed, entry time, direction, approach length, lateral position
//! — and which profile lies under each of its wheels. [`crate::simulation::VehicleRunSpec`]
//! and [`crate::train::TrainSpec`] are both declared through [`with_run_fields`].
//!
//! Why a macro and not a shared inner struct: serde's `flatten` does not work with
//! `deny_unknown_fields` (the train refuses unknown fields so that a misspelt optional field
//! is not silently defaulted), and a shared struct with a hand-written `Deserialize` would
//! re-implement what the derive does (defaults, unknown-field and type errors at the field's
//! own place in the JSON, which is how the binding names the dotted field). Declaring the
//! fields in each struct keeps the derived deserializers, the flat schema users write, and
//! the field access (`run.speed`) every solver uses.

/// Declares a struct with the fields given, then the run fields (in this order: `speed`,
/// `entry_time`, `direction`, `approach_length`, `lateral_position`, `wheel_profiles`). The
/// speed's type is the caller's `Speed` (`simulation::Speed` in scope), so that this layer
/// names no module above it.
macro_rules! with_run_fields {
    ($(#[$attr:meta])* pub struct $name:ident { $($(#[$fattr:meta])* pub $field:ident: $ty:ty,)* }) => {
        $(#[$attr])*
        pub struct $name {
            $($(#[$fattr])* pub $field: $ty,)*
            /// Speed [m/s] along the direction of travel.
            pub speed: Speed,
            /// Time [s] at which the vehicle starts moving; before it, it stands still.
            #[serde(default)]
            pub entry_time: f64,
            /// +1: travels toward +x, entering at x = 0; -1: toward -x, entering at x = L.
            #[serde(default = "crate::run_fields::default_direction")]
            pub direction: i32,
            /// Distance [m] from the (train's) front wheel to the deck entry at the start of
            /// the run.
            #[serde(default)]
            pub approach_length: f64,
            /// Lateral position [m] of the vehicle's centre line on the deck, positive to the
            /// left of +x (the eccentricity of its path); wheels add their own lateral offsets.
            #[serde(default)]
            pub lateral_position: f64,
            /// Profile index (into `SimulationSpec::profiles`) under each wheel (of a train:
            /// under each of a wagon's wheels, the same for every wagon); default all 0.
            #[serde(default)]
            pub wheel_profiles: Option<Vec<usize>>,
        }
    };
}
pub(crate) use with_run_fields;

/// The default direction of travel: toward +x.
pub(crate) fn default_direction() -> i32 {
    1
}
