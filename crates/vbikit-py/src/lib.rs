//! pyo3 bindings of vbikit-core as `vbikit._core`. This crate only converts and forwards:
//! JSON configuration in, numpy arrays out, core errors to `vbikit.ConfigError` /
//! `vbikit.SolverError`, the GIL released during every solve, panics caught.

mod error;
mod excitation;
mod integrate;
mod lumped;
mod observe;
mod rail;
mod run_many;
mod simulation;
mod stream;
mod structure;
mod train;
mod validate;
mod vehicle;
mod vibration;

use pyo3::prelude::*;

#[pymodule]
mod _core {
    #[pymodule_export]
    use super::excitation::{evaluate_profile, iso_class_bounds, iso_class_gd, iso_class_of, profile_samples};
    #[pymodule_export]
    use super::integrate::newmark_beta;
    #[pymodule_export]
    use super::lumped::{
        comfort, lumped_frequency_response, lumped_static_response, lumped_system, lumped_time_response, lumped_transfer_polynomials, lumped_vehicle,
        ride_frequency, ride_time,
    };
    #[pymodule_export]
    use super::rail::{rail_wagon_preset, rail_wagon_presets};
    #[pymodule_export]
    use super::simulation::{prepare, simulate, PreparedModel};
    #[pymodule_export]
    use super::structure::{deck_shape, modal_analysis, static_deflection};
    #[pymodule_export]
    use super::train::train_runs;
    #[pymodule_export]
    use super::validate::{check_beam_size, check_part, default_memory_limit, target_psd, validate, validate_ride};
    #[pymodule_export]
    use super::vehicle::builtin_vehicle;
    #[pymodule_export]
    use super::vehicle::vehicle_model;
    #[pymodule_export]
    use super::vibration::{amplitude_spectrum, running_rms, third_octave_levels};

    use pyo3::prelude::*;

    #[pymodule_init]
    fn init(m: &Bound<'_, PyModule>) -> PyResult<()> {
        m.add("__version__", env!("CARGO_PKG_VERSION"))
    }
}
