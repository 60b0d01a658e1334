//! Validation that spans a whole run: the memory budget of every allocation that scales with
//! user input, and what a validated run will do ([`Summary`], from [`crate::simulate::validate`]).
//!
//! **Memory budget.** Every buffer whose size follows from the input (synthesised profile
//! samples, harmonics, the recorder's histories, FE model size) is estimated *before* it is
//! allocated and claimed against a limit with [`claim`]; over the limit, the configuration
//! is refused with a `ConfigError` naming the field, the estimated bytes and the limit, before
//! anything is computed. The limit is the run's `memory_limit` [bytes] if given, else
//! [`default_memory_limit`]: half of the smallest of the machine's memory
//! (`/proc/meminfo` MemTotal), the cgroup limit (`/sys/fs/cgroup/memory.max`) and the
//! address-space limit (`/proc/self/limits`), or 8 GiB where none can be read.
//!
//! Decisions:
//! - Claims add up within one budget scope ([`with_budget`]: one `simulate`/`validate` call),
//!   so ten profiles of 40 % of the limit each are refused at the third one. Outside a scope
//!   each claim is compared alone with the default limit (a Rust user calling a builder
//!   directly still gets the refusal, not an abort).
//! - Estimates count the buffers of the core (with their spline coefficients), not
//!   allocator overhead; they are meant to refuse absurd inputs (a 1e-9 m spacing, 10^12
//!   harmonics, a 2 day recording), not to predict the peak to the byte.
//! - The budget is a refusal rule, not an allocator. A claim the limit allows (a limit
//!   raised by the user) is probed with one reservation of its size (`try_reserve`, pages
//!   never touched), and where the recorder and the contact patch allocate their user-sized
//!   buffers they use `try_reserve`: an allocation the machine cannot satisfy becomes
//!   `OutOfMemory` (Python `MemoryError`), not an abort. (With memory overcommit, a
//!   reservation can succeed and the pages fail later; the limit is the guard for that.)

use std::cell::RefCell;

use crate::error::{CoreError, Result};

/// Bytes of the FE model per beam element (assembled banded M and K, the factor, the state
/// vectors of the stepper and the per-element influence basis), an upper estimate.
pub const BEAM_BYTES_PER_ELEMENT: f64 = 2048.0;

/// Fallback limit when no memory size can be read [bytes].
const FALLBACK_LIMIT: f64 = 8.0 * 1024.0 * 1024.0 * 1024.0;

/// What a validated run will do.
#[derive(Debug, Clone, PartialEq)]
pub struct Summary {
    /// Number of time steps.
    pub n_steps: usize,
    /// Run length [s] (`n_steps * time_step`).
    pub duration: f64,
    /// Bytes claimed by the run's input-sized buffers (estimate).
    pub estimated_bytes: f64,
    /// The limit they were checked against [bytes].
    pub memory_limit: f64,
}

struct Budget {
    limit: f64,
    used: f64,
}

thread_local! {
    static BUDGET: RefCell<Option<Budget>> = const { RefCell::new(None) };
}

fn read_number_after(text: &str, key: &str) -> Option<f64> {
    let line = text.lines().find(|l| l.starts_with(key))?;
    line[key.len()..].split_whitespace().next()?.parse::<f64>().ok()
}

/// The default limit is read again when the kept value is older than this: reading the three
/// files costs a dozen system calls, and a `simulate` call asked for it three times (its
/// scope, the run's rule check, the run's own scope), while the machine's memory, the cgroup
/// limit and the address-space limit change rarely, if ever, within a second.
const LIMIT_REFRESH: std::time::Duration = std::time::Duration::from_secs(1);

static LIMIT_KEPT: std::sync::Mutex<Option<(std::time::Instant, f64)>> = std::sync::Mutex::new(None);

/// Half of the smallest memory size this process may use [bytes] (see the module doc).
pub fn default_memory_limit() -> f64 {
    let mut kept = LIMIT_KEPT.lock().unwrap_or_else(|p| p.into_inner());
    if let Some((at, limit)) = *kept {
        if at.elapsed() < LIMIT_REFRESH {
            return limit;
        }
    }
    let limit = read_memory_limit();
    *kept = Some((std::time::Instant::now(), limit));
    limit
}

fn read_memory_limit() -> f64 {
    let mut sizes = Vec::new();
    if let Ok(t) = std::fs::read_to_string("/proc/meminfo") {
        if let Some(kb) = read_number_after(&t, "MemTotal:") {
            sizes.push(kb * 1024.0);
        }
    }
    if let Ok(t) = std::fs::read_to_string("/sys/fs/cgroup/memory.max") {
        if let Ok(b) = t.trim().parse::<f64>() {
            sizes.push(b);
        }
    }
    if let Ok(t) = std::fs::read_to_string("/proc/self/limits") {
        if let Some(b) = read_number_after(&t, "Max address space") {
            sizes.push(b);
        }
    }
    let smallest = sizes.into_iter().filter(|b| b.is_finite() && *b > 0.0).fold(f64::INFINITY, f64::min);
    if smallest.is_finite() {
        0.5 * smallest
    } else {
        FALLBACK_LIMIT
    }
}

/// Check a user-given limit: finite and > 0 [bytes]; `None` gives the default.
pub fn resolve_limit(limit: Option<f64>, field: &str) -> Result<f64> {
    match limit {
        None => Ok(default_memory_limit()),
        Some(l) if l.is_finite() && l > 0.0 => Ok(l),
        Some(l) => Err(CoreError::config(field, l, "must be finite and > 0 (bytes)")),
    }
}

/// Run `f` in a budget of `limit` bytes: the claims made inside add up.
pub fn with_budget<R>(limit: f64, f: impl FnOnce() -> R) -> R {
    let previous = BUDGET.with(|b| b.borrow_mut().replace(Budget { limit, used: 0.0 }));
    struct Restore(Option<Option<Budget>>);
    impl Drop for Restore {
        fn drop(&mut self) {
            let prev = self.0.take().unwrap_or(None);
            BUDGET.with(|b| *b.borrow_mut() = prev);
        }
    }
    let _restore = Restore(Some(previous));
    f()
}

/// Run `f` checking rules only: the claims made inside are neither counted nor refused.
/// For a part checked on its own (a configuration object when it is made): memory is the
/// run's, checked against the run's own limit when the run is validated.
pub fn rules_only<R>(f: impl FnOnce() -> R) -> R {
    with_budget(f64::INFINITY, f)
}

/// The bytes claimed so far in the current scope (0 outside one).
pub fn used() -> f64 {
    BUDGET.with(|b| b.borrow().as_ref().map_or(0.0, |b| b.used))
}

/// The limit of the current scope (the default outside one).
pub fn limit() -> f64 {
    BUDGET.with(|b| b.borrow().as_ref().map(|b| b.limit)).unwrap_or_else(default_memory_limit)
}

fn human(bytes: f64) -> String {
    const UNITS: [&str; 6] = ["B", "KiB", "MiB", "GiB", "TiB", "PiB"];
    let mut v = bytes;
    let mut u = 0;
    while v >= 1024.0 && u + 1 < UNITS.len() {
        v /= 1024.0;
        u += 1;
    }
    if v >= 1024.0 {
        return format!("{v:.3e} {}", UNITS[u]);
    }
    format!("{v:.3} {}", UNITS[u])
}

/// Claim `bytes` for `what` (the field that sets the size, printed with `value`); refused
/// with a `ConfigError` on `field` when the scope's total would exceed its limit.
pub fn claim(field: &str, value: impl std::fmt::Display, what: &str, bytes: f64) -> Result<()> {
    let bytes = if bytes.is_nan() { f64::INFINITY } else { bytes.max(0.0) };
    let (limit, used) = BUDGET.with(|b| b.borrow().as_ref().map(|b| (b.limit, b.used))).unwrap_or_else(|| (default_memory_limit(), 0.0));
    if limit == f64::INFINITY {
        return Ok(()); // `rules_only`
    }
    if used + bytes > limit {
        let already = if used > 0.0 { format!(" on top of {} already claimed by the run", human(used)) } else { String::new() };
        return Err(CoreError::config(
            field,
            value,
            format!(
                "{what} needs about {bytes:.4e} bytes ({}){already}, above the memory limit of {limit:.4e} bytes ({}); reduce it, or raise the limit (memory_limit)",
                human(bytes),
                human(limit)
            ),
        ));
    }
    // Within the limit, but can the machine provide it at all? A limit raised above what
    // the allocator can reserve would otherwise end in an abort inside a builder: reserve
    // (without touching) a block of that size once and release it.
    let mut probe: Vec<u8> = Vec::new();
    if bytes >= PROBE_FROM && probe.try_reserve_exact(bytes as usize).is_err() {
        return Err(CoreError::OutOfMemory { field: field.to_string(), bytes: bytes as usize });
    }
    drop(probe);
    BUDGET.with(|b| {
        if let Some(b) = b.borrow_mut().as_mut() {
            b.used += bytes;
        }
    });
    Ok(())
}

/// Claims from this size [bytes] on are probed with a reservation (smaller ones cannot fail
/// in a way that matters before the first step).
const PROBE_FROM: f64 = 64.0 * 1024.0 * 1024.0;

/// Claim the FE model of a beam of `n_elements` elements.
pub fn claim_beam(field: &str, n_elements: f64) -> Result<()> {
    claim(field, n_elements, &format!("a beam of {n_elements} elements"), n_elements * BEAM_BYTES_PER_ELEMENT)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_default_limit_is_positive_and_finite() {
        let l = default_memory_limit();
        assert!(l.is_finite() && l > 0.0);
    }

    #[test]
    fn claims_add_up_within_a_scope_and_name_the_field() {
        with_budget(1000.0, || {
            assert!(claim("a", 1, "x", 600.0).is_ok());
            match claim("profiles[1].spacing", 0.1, "the samples", 600.0) {
                Err(CoreError::Config { field, rule, .. }) => {
                    assert_eq!(field, "profiles[1].spacing");
                    assert!(rule.contains("6.0000e2 bytes") && rule.contains("memory_limit"), "{rule}");
                }
                other => panic!("expected a ConfigError, got {other:?}"),
            }
            assert_eq!(used(), 600.0);
        });
        assert_eq!(used(), 0.0);
    }

    #[test]
    fn an_infinite_or_nan_estimate_is_refused() {
        assert!(claim("n", 1, "x", f64::INFINITY).is_err());
        assert!(claim("n", 1, "x", f64::NAN).is_err());
    }
}
